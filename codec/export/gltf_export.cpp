// glTF export. Per frame f, mpca reconstructs a vertex as
//   x = sum_p w_p (L_pf (mean_p + B_p c_pf) + t_pf)
// (one map for all parts unless a part has its own). glTF offers
// morph targets (x_local = base + sum_t weight_t delta_t), node TRS
// animation and linear skinning, so:
//   - each basis vector becomes a sparse morph target over its part's
//     vertices with the blend weight folded in, and the coefficients its
//     animated weights: exact wherever every part at a vertex uses one map;
//     every target is rescaled so its weight spans [0, 1] (the offset goes
//     into the base positions), which Blender's importer needs;
//   - an affine map L = R P (polar), P = Q diag(s) Q^T, becomes two nested
//     nodes: outer T, rotation R Q, scale s; inner rotation Q^T. Exact at
//     every frame; a similarity needs only the outer node;
//   - parts with their own maps make a skin, one joint per map, each vertex
//     weighted by its parts' blend weights. Linear blend skinning mixes the
//     maps, not the parts' positions, so at a vertex blended across joints
//     it misses; the miss becomes correction targets over those vertices (a
//     truncated SVD of it over all frames), kept until the export is exact
//     to 1e-5 of the bounding-box diagonal.
#include "codec/export/gltf_export.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "codec/common/animation.h"
#include "codec/dec/dec_model.h"
#include "codec/common/metrics.h"
#include "codec/common/version.h"
#include "io/file_util.h"
#include "codec/export/glb_builder.h"

namespace mpca::tools {
namespace {

using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using nlohmann::json;

constexpr uint32_t kFloat = 5126, kShort = 5122, kUnsignedByte = 5121, kUnsignedShort = 5123,
                   kUnsignedInt = 5125;
constexpr double kCorrectionTolerance = 1e-5;  // of the bbox diagonal

// The file opened by the decoder's own parser, released on scope exit.
struct OpenedModel {
  explicit OpenedModel(const std::vector<uint8_t>& bytes) {
    const mpca_status s = dec::OpenModel(bytes.data(), bytes.size(), {}, memory, &model);
    if (s != MPCA_OK) {
      dec::FreeModel(memory, &model);
      throw Error(std::string("not a decodable mpca file: ") + mpca_status_string(s));
    }
  }
  ~OpenedModel() { dec::FreeModel(memory, &model); }
  dec::Memory memory{nullptr, uint64_t(1) << 40};
  dec::Model model;
};

// One alignment map per frame as glTF nodes (values exactly as written).
struct NodeTrack {
  std::vector<float> translation, rotation, scale, inner;  // per frame: 3, 4, 3, 4
  bool shear = false;                                       // inner is not constant identity
};

void AppendQuaternion(const Matrix3d& rotation, std::vector<float>& out) {
  Quaterniond q(rotation);
  q.normalize();
  const size_t n = out.size();
  if (n >= 4 && q.x() * out[n - 4] + q.y() * out[n - 3] + q.z() * out[n - 2] + q.w() * out[n - 1] < 0)
    q.coeffs() *= -1.0;  // same rotation, no detour when interpolated
  for (double c : {q.x(), q.y(), q.z(), q.w()}) out.push_back(float(c));
}

// The permutation and signs of Q's columns (a rotation) closest to `previous`:
// the eigenvectors are only defined up to these, and choosing them
// continuously keeps the inner rotation from jumping between frames.
void ClosestFrame(const Matrix3d& previous, Matrix3d& q, Vector3d& s) {
  static const std::array<std::array<int, 3>, 6> kPermutations = {
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  double best = -1e300;
  Matrix3d best_q = q;
  Vector3d best_s = s;
  for (const auto& perm : kPermutations)
    for (int signs = 0; signs < 8; ++signs) {
      Matrix3d c;
      Vector3d cs;
      for (int k = 0; k < 3; ++k) {
        c.col(k) = q.col(perm[k]) * ((signs >> k) & 1 ? -1.0 : 1.0);
        cs[k] = s[perm[k]];
      }
      if (c.determinant() < 0) continue;
      const double score = (previous.transpose() * c).trace();
      if (score > best) best = score, best_q = c, best_s = cs;
    }
  q = best_q;
  s = best_s;
}

NodeTrack DecomposeMaps(const float* maps, uint32_t frames) {
  NodeTrack track;
  Matrix3d previous_q = Matrix3d::Identity();
  for (uint32_t f = 0; f < frames; ++f) {
    const float* m = maps + 12 * uint64_t(f);
    Matrix3d l;
    l << m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10];
    Eigen::JacobiSVD<Matrix3d> svd(l, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Matrix3d u = svd.matrixU(), v = svd.matrixV();
    Vector3d sigma = svd.singularValues();
    const double d = (u * v.transpose()).determinant() < 0 ? -1.0 : 1.0;
    Matrix3d dm = Matrix3d::Identity();
    dm(2, 2) = d;
    const Matrix3d r = u * dm * v.transpose();  // proper rotation
    Vector3d s(sigma[0], sigma[1], d * sigma[2]);
    Matrix3d q = v;
    if (q.determinant() < 0) q.col(2) *= -1.0;  // eigenvector sign is free
    const double spread = s.maxCoeff() - s.minCoeff(), size = s.cwiseAbs().maxCoeff();
    if (spread <= 1e-5 * size && s.minCoeff() > 0) {
      // A similarity: P = s I, any Q will do; keep the previous one.
      q = previous_q;
      s.setConstant(s.mean());
    } else {
      ClosestFrame(previous_q, q, s);
    }
    previous_q = q;
    for (int k = 0; k < 3; ++k) track.translation.push_back(m[4 * k + 3]);
    AppendQuaternion(r * q, track.rotation);
    for (int k = 0; k < 3; ++k) track.scale.push_back(float(s[k]));
    AppendQuaternion(q.transpose(), track.inner);
  }
  for (size_t i = 0; i < track.inner.size() && !track.shear; i += 4)
    track.shear = std::abs(track.inner[i + 3]) < 1.0f - 1e-7f;
  return track;
}

Quaterniond QuaternionAt(const std::vector<float>& q, uint32_t f) {
  return Quaterniond(q[4 * f + 3], q[4 * f], q[4 * f + 1], q[4 * f + 2]);
}

// World matrix of a track at frame f + alpha (alpha in [0, 1)), evaluated
// the way glTF players do: lerp translation and scale, slerp rotations.
Matrix4d TrackMatrix(const NodeTrack& t, uint32_t f, double alpha) {
  const uint32_t g = alpha > 0 ? f + 1 : f;
  Vector3d tr, sc;
  for (int k = 0; k < 3; ++k) {
    tr[k] = (1 - alpha) * t.translation[3 * f + k] + alpha * t.translation[3 * g + k];
    sc[k] = (1 - alpha) * t.scale[3 * f + k] + alpha * t.scale[3 * g + k];
  }
  const Quaterniond outer = QuaternionAt(t.rotation, f).slerp(alpha, QuaternionAt(t.rotation, g));
  const Quaterniond inner = QuaternionAt(t.inner, f).slerp(alpha, QuaternionAt(t.inner, g));
  Matrix4d m = Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = outer.normalized().toRotationMatrix() * sc.asDiagonal() *
                            (t.shear ? inner.normalized().toRotationMatrix() : Matrix3d::Identity());
  m.topRightCorner<3, 1>() = tr;
  return m;
}

// Up to four joints and weights (summing to 1) per vertex.
struct Influence {
  std::array<uint32_t, 4> joint{0, 0, 0, 0};
  std::array<float, 4> weight{0, 0, 0, 0};
};

// The matrix linear blend skinning applies to a vertex.
Matrix4d SkinMatrix(const std::vector<Matrix4d>& world, const Influence& in) {
  Matrix4d m = Matrix4d::Zero();
  for (int k = 0; k < 4; ++k)
    if (in.weight[k] != 0) m += double(in.weight[k]) * world[in.joint[k]];
  return m;
}

// A morph target: sparse over `vertices` (sorted) unless it covers all.
struct Target {
  std::vector<uint32_t> vertices;
  std::vector<float> deltas;   // 3 per vertex
  std::vector<float> weights;  // one per frame
  std::string name;
};

// Rewrites a target so that its animated weight stays in [0, 1]:
//   w delta = a delta + ((w - a) / (b - a)) ((b - a) delta),  a, b = min, max of w
// with a delta folded into the base positions. The sum is the same at every
// frame (to float rounding), for any player; Blender's importer needs it:
// it turns each target into a shape key whose value is clamped to the
// slider range, which it sets from the first keyframe only (never wider than
// [min(0, w_0), max(1, w_0)], and Blender caps it at [-10, 10]), so the PCA
// coefficients, signed and up to tens, were clamped.
void NormalizeWeights(Target& t, std::vector<double>& base) {
  if (t.weights.empty()) return;
  const auto [lo, hi] = std::minmax_element(t.weights.begin(), t.weights.end());
  const double a = *lo, range = double(*hi) - a;
  if (a >= 0 && *hi <= 1) return;  // already in range: left as is
  for (size_t i = 0; i < t.vertices.size(); ++i)
    for (int c = 0; c < 3; ++c) base[3 * size_t(t.vertices[i]) + c] += a * t.deltas[3 * i + c];
  if (!(range > 0)) {  // constant weight: all in the base
    std::fill(t.weights.begin(), t.weights.end(), 0.0f);
    return;
  }
  for (float& d : t.deltas) d = float(d * range);
  for (float& w : t.weights) w = float(std::clamp((w - a) / range, 0.0, 1.0));
}

// Writes a target's POSITION accessor and returns its index; with
// `quantize`, deltas are int16 (not normalized: KHR_mesh_quantization allows
// SHORT morph targets) in units of `scale`, the largest delta / 32767, which
// multiplies the weights. The weights so stay in [0, 1] (normalized int16
// would need weights up to the largest delta: Blender clamps them at 1).
uint32_t WriteTarget(GlbBuilder& glb, const Target& t, uint32_t vertex_count, bool quantize,
                     float* scale, std::vector<float>& effective) {
  const size_t n = t.vertices.size();
  effective.assign(t.deltas.begin(), t.deltas.end());
  json accessor = {{"count", vertex_count}, {"type", "VEC3"}};
  const bool dense = n == vertex_count;
  // Bounds over what the accessor holds: the implicit zeros of a sparse one too.
  std::array<double, 3> lo{0, 0, 0}, hi{0, 0, 0};
  auto bound = [&](auto const& values) {
    if (dense && !values.empty()) for (int c = 0; c < 3; ++c) lo[c] = hi[c] = values[c];
    for (size_t i = 0; i < values.size(); ++i)
      lo[i % 3] = std::min<double>(lo[i % 3], values[i]), hi[i % 3] = std::max<double>(hi[i % 3], values[i]);
  };
  uint32_t values_view;
  *scale = 1.0f;
  if (quantize) {
    float largest = 0;
    for (float d : t.deltas) largest = std::max(largest, std::abs(d));
    *scale = largest > 0 ? largest / 32767.0f : 1.0f;
    std::vector<int16_t> q(t.deltas.size());
    for (size_t i = 0; i < q.size(); ++i) {
      q[i] = int16_t(std::clamp<long>(std::lround(t.deltas[i] / *scale), -32767, 32767));
      effective[i] = q[i];  // the value a player reads
    }
    bound(q);
    if (dense) {
      // Vertex attributes start on 4-byte boundaries: pad x y z to 8 bytes.
      std::vector<int16_t> padded(size_t(vertex_count) * 4, 0);
      for (size_t v = 0; v < vertex_count; ++v)
        for (int c = 0; c < 3; ++c) padded[4 * v + c] = q[3 * v + c];
      values_view = glb.AddView(padded, 34962, 8);
    } else {
      values_view = glb.AddView(q);
    }
    accessor["componentType"] = kShort;
  } else {
    bound(t.deltas);
    values_view = glb.AddView(t.deltas, dense ? 34962 : 0);
    accessor["componentType"] = kFloat;
  }
  accessor["min"] = lo;
  accessor["max"] = hi;
  if (dense) {
    accessor["bufferView"] = values_view;
  } else {
    accessor["sparse"] = {{"count", n},
                          {"indices", {{"bufferView", glb.AddView(t.vertices)}, {"componentType", kUnsignedInt}}},
                          {"values", {{"bufferView", values_view}}}};
  }
  return glb.AddAccessor(accessor);
}

}  // namespace

GltfExportReport ExportGltf(const std::vector<uint8_t>& bytes, const std::string& path,
                            const GltfExportOptions& options) {
  OpenedModel opened(bytes);
  const dec::Model& m = opened.model;
  // Each window would need its own targets, maps and joints switched on for
  // its frames only; not mapped yet, so refused by name rather than guessed.
  if (m.window_count > 0)
    throw Error(path + ": glTF export of a time-windowed (version 3) file is not supported yet; "
                "re-encode with --window 0, or decode to .pc2");
  const uint32_t n = m.vertex_count, frames = m.frame_count;
  GltfExportReport report;

  // Decoded frames: the reference every glTF value is checked against.
  Animation reference;
  reference.vertex_count = n;
  reference.frame_count = frames;
  reference.positions.resize(size_t(n) * 3 * frames);
  for (uint32_t f = 0; f < frames; ++f) dec::ReconstructFrame(m, f, reference.Frame(f), 3);
  const std::vector<float>& decoded = reference.positions;
  const double diagonal = std::max(BoundingDiagonal(reference), 1e-30);

  // Map sources: 0 is the global map (or none); then each part's own.
  std::vector<const float*> sources;
  std::vector<uint32_t> part_source(m.part_count);
  for (uint32_t p = 0; p < m.part_count; ++p) {
    const float* maps = m.parts[p].alignment ? m.parts[p].alignment : (m.aligned ? m.alignment : nullptr);
    auto it = std::find(sources.begin(), sources.end(), maps);
    part_source[p] = uint32_t(it - sources.begin());
    if (it == sources.end()) sources.push_back(maps);
  }
  std::vector<NodeTrack> tracks(sources.size());
  for (size_t s = 0; s < sources.size(); ++s)
    if (sources[s]) tracks[s] = DecomposeMaps(sources[s], frames);
  const bool skinned = sources.size() > 1;

  // Base positions and each vertex's heaviest source.
  std::vector<double> base(size_t(n) * 3, 0.0);
  std::vector<std::vector<std::pair<uint32_t, float>>> joint_weights(n);
  for (uint32_t p = 0; p < m.part_count; ++p) {
    const dec::Part& part = m.parts[p];
    for (uint32_t i = 0; i < part.vertex_count; ++i) {
      const uint32_t v = part.vertices ? part.vertices[i] : i;
      const float w = part.weights ? part.weights[i] : 1.0f;
      for (int c = 0; c < 3; ++c) base[3 * v + c] += double(w) * part.mean[3 * i + c];
      auto& jw = joint_weights[v];
      auto it = std::find_if(jw.begin(), jw.end(), [&](auto& e) { return e.first == part_source[p]; });
      if (it == jw.end()) jw.push_back({part_source[p], w}); else it->second += w;
    }
  }
  // Skin influences: the vertex's blend weight per map, the four largest.
  std::vector<Influence> influence(n);
  std::vector<uint32_t> mixed;
  for (uint32_t v = 0; v < n; ++v) {
    auto& jw = joint_weights[v];
    std::sort(jw.begin(), jw.end(), [](auto& a, auto& b) { return a.second > b.second; });
    float total = 0;
    for (size_t k = 0; k < jw.size() && k < 4; ++k) total += jw[k].second;
    if (jw.empty() || !(total > 0)) { influence[v].weight[0] = 1; continue; }
    for (size_t k = 0; k < jw.size() && k < 4; ++k)
      influence[v].joint[k] = jw[k].first, influence[v].weight[k] = jw[k].second / total;
    if (jw.size() > 1 && jw[1].second > 0) mixed.push_back(v);
  }

  // Basis targets, blend weights folded in.
  std::vector<Target> targets;
  for (uint32_t p = 0; p < m.part_count; ++p) {
    const dec::Part& part = m.parts[p];
    std::vector<uint32_t> order(part.vertex_count);
    std::iota(order.begin(), order.end(), 0u);
    auto id = [&](uint32_t i) { return part.vertices ? part.vertices[i] : i; };
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return id(a) < id(b); });
    for (uint32_t j = 0; j < part.component_count; ++j) {
      Target t;
      t.name = "part" + std::to_string(p) + "_pc" + std::to_string(j);
      for (uint32_t i : order) {
        t.vertices.push_back(id(i));
        const float w = part.weights ? part.weights[i] : 1.0f;
        for (uint32_t c = 0; c < 3; ++c)
          t.deltas.push_back(
              w * part.bases[dec::BasisIndex(part.vertex_count, part.component_count, j, 3 * uint64_t(i) + c)]);
      }
      for (uint32_t f = 0; f < frames; ++f) t.weights.push_back(part.coefficients[uint64_t(f) * part.component_count + j]);
      targets.push_back(std::move(t));
    }
  }

  for (Target& t : targets) NormalizeWeights(t, base);

  // Correction targets for vertices blended across joints.
  if (!mixed.empty()) {
    const size_t rows = 3 * mixed.size();
    Eigen::MatrixXd residual(rows, frames);
    for (uint32_t f = 0; f < frames; ++f) {
      std::vector<Matrix4d> world(sources.size(), Matrix4d::Identity());
      for (size_t j = 0; j < sources.size(); ++j)
        if (sources[j]) world[j] = TrackMatrix(tracks[j], f, 0);
      std::vector<double> local(rows);
      for (size_t i = 0; i < mixed.size(); ++i)
        for (int c = 0; c < 3; ++c) local[3 * i + c] = float(base[3 * mixed[i] + c]);
      for (const Target& t : targets)
        for (size_t i = 0, k = 0; i < t.vertices.size(); ++i) {
          while (k < mixed.size() && mixed[k] < t.vertices[i]) ++k;
          if (k < mixed.size() && mixed[k] == t.vertices[i])
            for (int c = 0; c < 3; ++c) local[3 * k + c] += double(t.weights[f]) * t.deltas[3 * i + c];
        }
      for (size_t i = 0; i < mixed.size(); ++i) {
        const uint32_t v = mixed[i];
        const Matrix4d w = SkinMatrix(world, influence[v]);
        const float* x = decoded.data() + size_t(f) * 3 * n + 3 * size_t(v);
        const Vector3d wanted = w.topLeftCorner<3, 3>().inverse() * (Vector3d(x[0], x[1], x[2]) - w.topRightCorner<3, 1>());
        for (int c = 0; c < 3; ++c) residual(3 * i + c, f) = wanted[c] - local[3 * i + c];
      }
    }
    Eigen::BDCSVD<Eigen::MatrixXd> svd(residual, Eigen::ComputeThinU | Eigen::ComputeThinV);
    Eigen::MatrixXd approx = Eigen::MatrixXd::Zero(rows, frames);
    const Eigen::Index rank_max = svd.singularValues().size();
    for (Eigen::Index k = 0; k < rank_max; ++k) {
      if ((residual - approx).cwiseAbs().maxCoeff() <= kCorrectionTolerance * diagonal ||
          report.correction_targets >= options.max_correction_targets)
        break;
      const double sigma = svd.singularValues()[k];
      approx += sigma * svd.matrixU().col(k) * svd.matrixV().col(k).transpose();
      Target t;
      t.name = "correction" + std::to_string(k);
      t.vertices = mixed;
      for (size_t r = 0; r < rows; ++r) t.deltas.push_back(float(sigma * svd.matrixU()(r, k)));
      for (uint32_t f = 0; f < frames; ++f) t.weights.push_back(float(svd.matrixV()(f, k)));
      targets.push_back(std::move(t));
      ++report.correction_targets;
    }
    for (size_t t = targets.size() - report.correction_targets; t < targets.size(); ++t)
      NormalizeWeights(targets[t], base);
  }

  // ---- the glTF document
  GlbBuilder glb;
  json& doc = glb.json();
  doc["asset"] = {{"version", "2.0"}, {"generator", std::string("mpca-dec ") + kVersionString}};
  if (options.quantize) {
    doc["extensionsUsed"] = {"KHR_mesh_quantization"};
    doc["extensionsRequired"] = {"KHR_mesh_quantization"};
  }
  std::vector<float> base_f(base.begin(), base.end());
  std::array<float, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < base_f.size(); ++i) lo[i % 3] = std::min(lo[i % 3], base_f[i]), hi[i % 3] = std::max(hi[i % 3], base_f[i]);
  json attributes = {{"POSITION", glb.AddAccessor({{"bufferView", glb.AddView(base_f, 34962)}, {"componentType", kFloat},
                                                   {"count", n}, {"type", "VEC3"}, {"min", lo}, {"max", hi}})}};
  if (skinned) {
    const bool wide = sources.size() > 256;
    std::vector<uint8_t> j8;
    std::vector<uint16_t> j16;
    std::vector<float> weights(size_t(n) * 4, 0.0f);
    for (uint32_t v = 0; v < n; ++v) {
      for (int k = 0; k < 4; ++k) {
        const uint32_t id = influence[v].joint[k];  // zero-weight slots hold 0
        if (wide) j16.push_back(uint16_t(id)); else j8.push_back(uint8_t(id));
        weights[4 * size_t(v) + k] = influence[v].weight[k];
      }
    }
    attributes["JOINTS_0"] = glb.AddAccessor({{"bufferView", wide ? glb.AddView(j16, 34962) : glb.AddView(j8, 34962)},
                                              {"componentType", wide ? kUnsignedShort : kUnsignedByte},
                                              {"count", n}, {"type", "VEC4"}});
    attributes["WEIGHTS_0"] = glb.AddAccessor({{"bufferView", glb.AddView(weights, 34962)}, {"componentType", kFloat},
                                               {"count", n}, {"type", "VEC4"}});
  }
  std::vector<uint32_t> triangles(m.triangles, m.triangles + 3 * size_t(m.triangle_count));
  json primitive = {{"attributes", attributes}, {"mode", 4}};
  if (!triangles.empty())
    primitive["indices"] = glb.AddAccessor({{"bufferView", glb.AddView(triangles, 34963)}, {"componentType", kUnsignedInt},
                                            {"count", triangles.size()}, {"type", "SCALAR"}});
  else
    primitive["mode"] = 0;  // points

  // Targets, and the weights a player reads (deltas as dequantized).
  std::vector<std::vector<float>> effective(targets.size());
  std::vector<float> scales(targets.size(), 1.0f);
  json target_list = json::array(), names = json::array();
  for (size_t t = 0; t < targets.size(); ++t) {
    target_list.push_back({{"POSITION", WriteTarget(glb, targets[t], n, options.quantize, &scales[t], effective[t])}});
    names.push_back(targets[t].name);
  }
  if (!targets.empty()) primitive["targets"] = target_list;
  std::vector<float> weight_track(size_t(frames) * targets.size());
  for (uint32_t f = 0; f < frames; ++f)
    for (size_t t = 0; t < targets.size(); ++t) weight_track[f * targets.size() + t] = targets[t].weights[f] * scales[t];
  json mesh = {{"primitives", json::array({primitive})}};
  if (!targets.empty()) {
    mesh["weights"] = std::vector<float>(weight_track.begin(), weight_track.begin() + long(targets.size()));
    mesh["extras"] = {{"targetNames", names}};
  }
  doc["meshes"] = json::array({mesh});

  // Nodes: the mesh, and per map an outer node (TRS) with an inner one
  // (rotation) where the map shears.
  json nodes = json::array(), joints = json::array();
  json channels = json::array(), samplers = json::array();
  std::vector<float> times(frames);
  for (uint32_t f = 0; f < frames; ++f) times[f] = float(f / double(m.fps));
  const uint32_t time_accessor = glb.AddAccessor({{"bufferView", glb.AddView(times)}, {"componentType", kFloat}, {"count", frames},
                                                  {"type", "SCALAR"}, {"min", {times.front()}}, {"max", {times.back()}}});
  auto add_node = [&](json node) { nodes.push_back(std::move(node)); return uint32_t(nodes.size() - 1); };
  // Adds the nodes of map source s, the top one to `parent`'s children;
  // map_nodes[s] carries the full map, outer_nodes[s] its TRS animation.
  std::vector<uint32_t> map_nodes(sources.size()), outer_nodes(sources.size());
  auto add_map_nodes = [&](size_t s, json leaf, std::vector<uint32_t>& parent) {
    if (!sources[s] || !tracks[s].shear) {
      map_nodes[s] = outer_nodes[s] = add_node(std::move(leaf));
    } else {
      map_nodes[s] = add_node(std::move(leaf));
      outer_nodes[s] = add_node({{"name", "alignment" + std::to_string(s)}, {"children", {map_nodes[s]}}});
    }
    parent.push_back(outer_nodes[s]);
  };
  uint32_t mesh_node;
  std::vector<uint32_t> roots;
  if (!skinned) {
    add_map_nodes(0, {{"name", "mpca"}, {"mesh", 0}}, roots);
    mesh_node = map_nodes[0];
  } else {
    mesh_node = add_node({{"name", "mpca"}, {"mesh", 0}, {"skin", 0}});
    // Joints need a common root (glTF 2.0, 3.7.3.1): a static one.
    const uint32_t skeleton = add_node({{"name", "skeleton"}});
    roots = {mesh_node, skeleton};
    std::vector<uint32_t> children;
    for (size_t s = 0; s < sources.size(); ++s) {
      add_map_nodes(s, {{"name", "joint" + std::to_string(s)}}, children);
      joints.push_back(map_nodes[s]);
    }
    nodes[skeleton]["children"] = children;
    doc["skins"] = json::array({{{"joints", joints}, {"skeleton", skeleton}}});
    report.joints = uint32_t(sources.size());
  }
  for (size_t s = 0; s < sources.size(); ++s) report.shear = report.shear || (sources[s] && tracks[s].shear);
  auto sampler = [&](const std::vector<float>& values, const char* type) {
    const size_t width = std::string(type) == "VEC4" ? 4 : std::string(type) == "VEC3" ? 3 : 1;
    samplers.push_back({{"input", time_accessor}, {"interpolation", "LINEAR"},
                        {"output", glb.AddAccessor({{"bufferView", glb.AddView(values)}, {"componentType", kFloat},
                                                    {"count", values.size() / width}, {"type", type}})}});
    return samplers.size() - 1;
  };
  auto channel = [&](size_t s, uint32_t node, const char* path) {
    channels.push_back({{"sampler", s}, {"target", {{"node", node}, {"path", path}}}});
  };
  if (!targets.empty()) channel(sampler(weight_track, "SCALAR"), mesh_node, "weights");
  for (size_t s = 0; s < sources.size(); ++s) {
    if (!sources[s]) continue;
    const NodeTrack& t = tracks[s];
    channel(sampler(t.translation, "VEC3"), outer_nodes[s], "translation");
    channel(sampler(t.rotation, "VEC4"), outer_nodes[s], "rotation");
    channel(sampler(t.scale, "VEC3"), outer_nodes[s], "scale");
    if (t.shear) channel(sampler(t.inner, "VEC4"), map_nodes[s], "rotation");
  }
  doc["nodes"] = nodes;
  doc["scene"] = 0;
  doc["scenes"] = json::array({{{"nodes", roots}}});
  if (!channels.empty())
    doc["animations"] = json::array({{{"name", "mpca"}, {"channels", channels}, {"samplers", samplers}}});
  report.morph_targets = uint32_t(targets.size());

  // ---- the error a glTF player will show, at frames and half-way
  auto evaluate = [&](uint32_t f, double alpha, std::vector<float>& out) {
    const uint32_t g = alpha > 0 ? f + 1 : f;
    std::vector<double> local(base_f.begin(), base_f.end());
    for (size_t t = 0; t < targets.size(); ++t) {
      const double w = (1 - alpha) * weight_track[f * targets.size() + t] + alpha * weight_track[g * targets.size() + t];
      for (size_t i = 0; i < targets[t].vertices.size(); ++i)
        for (int c = 0; c < 3; ++c) local[3 * targets[t].vertices[i] + c] += w * effective[t][3 * i + c];
    }
    std::vector<Matrix4d> world(sources.size(), Matrix4d::Identity());
    for (size_t s = 0; s < sources.size(); ++s)
      if (sources[s]) world[s] = TrackMatrix(tracks[s], f, alpha);
    out.resize(size_t(n) * 3);
    for (uint32_t v = 0; v < n; ++v) {
      const Matrix4d w = skinned ? SkinMatrix(world, influence[v]) : world[0];
      const Vector3d x = w.topLeftCorner<3, 3>() * Vector3d(local[3 * v], local[3 * v + 1], local[3 * v + 2]) +
                         w.topRightCorner<3, 1>();
      for (int c = 0; c < 3; ++c) out[3 * v + c] = float(x[c]);
    }
  };
  std::vector<float> got, want(size_t(n) * 3);
  for (uint32_t f = 0; f < frames; ++f) {
    evaluate(f, 0, got);
    for (size_t i = 0; i < got.size(); ++i)
      report.keyframe_error = std::max(report.keyframe_error, std::abs(double(got[i]) - decoded[size_t(f) * 3 * n + i]));
    if (f + 1 < frames) {
      evaluate(f, 0.5, got);
      dec::ReconstructBetween(m, f, f + 1, 0.5f, want.data(), 3);
      for (size_t i = 0; i < got.size(); ++i)
        report.between_error = std::max(report.between_error, std::abs(double(got[i]) - want[i]));
    }
  }
  report.keyframe_error /= diagonal;
  report.between_error /= diagonal;

  const std::vector<uint8_t> file = glb.Finish();
  report.bytes = file.size();
  io::WriteFileAtomically(path, file);
  return report;
}

}  // namespace mpca::tools
