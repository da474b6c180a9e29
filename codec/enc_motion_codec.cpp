// Per-part PCA encoder (the seed paper's second and third passes): the
// mesh is decomposed by motion, border vertices are shared between parts
// and blended by the decoder, and the parts' component counts are chosen
// jointly for the least rate at the target error.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "codec/decode_animation.h"
#include "codec/enc_allocation.h"
#include "codec/enc_mesh_graph.h"
#include "codec/enc_parts.h"
#include "codec/enc_quantize.h"
#include "codec/enc_self_check.h"
#include "codec/enc_segment.h"
#include "codec/enc_stream.h"
#include "codec/enc_topology.h"
#include "codec/encoder.h"

namespace mpca {
namespace {

using namespace enc;

constexpr double kAim = 0.95;
constexpr int kMaxAttempts = 8;
constexpr int kMaxPartComponents = 96;

struct PartData {
  PartMembership membership;
  Eigen::MatrixXd y;  // aligned, part-mean-removed, 3n x M
  QuantizedArray mean;
  GramPca pca;
  Eigen::MatrixXd bases;  // unit, 3n x kmax
  bool own_alignment = false;
  bool similarity = false;   // own maps are similarities (7 parameters)
  QuantizedArray alignment;  // the part's own maps
  double amplification = 1;  // of its maps: aligned-space error -> frame-space error
};

// KG error over each part's own vertices, for the part table report.
std::vector<PartReport> ReportParts(const Animation& a, const Animation& d, const std::vector<PartData>& parts,
                                    const std::vector<int>& k) {
  std::vector<PartReport> out(parts.size());
  for (size_t p = 0; p < parts.size(); ++p) {
    const auto& vs = parts[p].membership.vertices;
    double err = 0, spread = 0;
    for (uint32_t f = 0; f < a.frame_count; ++f) {
      double c[3] = {0, 0, 0};
      for (uint32_t v : vs)
        for (int i = 0; i < 3; ++i) c[i] += a.Frame(f)[3 * v + uint32_t(i)];
      for (double& x : c) x /= double(vs.size());
      for (uint32_t v : vs)
        for (int i = 0; i < 3; ++i) {
          const double x = a.Frame(f)[3 * v + uint32_t(i)];
          err += (x - d.Frame(f)[3 * v + uint32_t(i)]) * (x - d.Frame(f)[3 * v + uint32_t(i)]);
          spread += (x - c[i]) * (x - c[i]);
        }
    }
    out[p].vertices = uint32_t(vs.size());
    out[p].shared = uint32_t(parts[p].membership.shared);
    out[p].components = uint32_t(k[p]);
    out[p].kg_percent = spread > 0 ? 100 * std::sqrt(err / spread) : 0;
  }
  return out;
}

// Fills `d` (whose membership is set) for PCA: the part's frames, aligned
// by the global maps or by its own, less its quantized mean; its PCA and
// bases. Steps come from budget shares, or from noise_step when > 0.
PartCandidate BuildPart(const Animation& a, const Prepared& global, bool own_alignment, bool similarity,
                        double budget, double noise_step, PartData* d) {
  const uint32_t n = a.vertex_count, m = a.frame_count;
  const uint32_t np = uint32_t(d->membership.vertices.size());
  const double share = budget * np / n;
  d->own_alignment = own_alignment;
  d->similarity = own_alignment && similarity;
  if (own_alignment) {
    const Animation sub = SubAnimation(a, d->membership.vertices);
    Prepared prepared = Prepare(sub, true, share, /*remove_mean=*/false, noise_step, similarity);
    d->y = std::move(prepared.y);
    d->alignment = std::move(prepared.alignment);
    d->amplification = prepared.amplification;
  } else {
    d->y.resize(3 * Eigen::Index(np), m);
    for (uint32_t i = 0; i < np; ++i) d->y.middleRows(3 * i, 3) = global.y.middleRows(3 * d->membership.vertices[i], 3);
    d->alignment = QuantizedArray();
    d->amplification = global.amplification;
  }
  d->mean = RemoveMean(d->y, share, noise_step);
  d->pca = ComputeGramPca(d->y);
  const int kmax = std::min(d->pca.rank, kMaxPartComponents);
  d->bases = SpatialBases(d->y, d->pca, kmax);
  PartCandidate c{np, &d->pca, &d->bases, kmax, EstimateBits(d->mean) + (own_alignment ? EstimateBits(d->alignment) : 0),
                  d->amplification};
  // Noise of the maps and mean at equal slope: one noise_step^2 / 12 per value.
  const double map_values = own_alignment ? double(d->alignment.runs) * m : 0;
  if (noise_step > 0) c.fixed_distortion = (3.0 * np + map_values) * noise_step * noise_step / 12;
  return c;
}

}  // namespace

EncodeResult EncodeMotion(const Animation& a, const EncodeOptions& o) {
  Validate(a);
  if (!(o.target_error > 0 && o.target_error < 100)) throw Error("target error must be in (0, 100) percent");
  auto say = [&](const std::string& s) { if (o.progress) o.progress(s); };
  const uint32_t n = a.vertex_count, m = a.frame_count;
  double denominator = KgDenominator(a);
  if (!(denominator > 0)) denominator = 1e-12 * n * m;
  const double budget = (o.target_error / 100) * (o.target_error / 100) * denominator;

  say("analysing motion");
  const MeshGraph graph = BuildWeldedGraph(a);
  const Segmentation seg = Segment(a, graph, o.motion, o.passes);
  if (seg.part_count <= 1) {
    say("one part: single-pass PCA");
    return EncodePca(a, o);
  }
  say("coding connectivity (" + std::to_string(a.triangle_count()) + " triangles)");
  TopologyChoice topology = EncodeTopology(a.triangles, n);

  const bool aligned = o.align && m > 1;
  // Global alignment; each part then removes its own mean.
  Prepared global = Prepare(a, aligned, budget, /*remove_mean=*/false);
  std::vector<PartMembership> memberships = BuildMemberships(graph, seg.part_of_group, seg.part_count, o.overlap);
  say(std::to_string(seg.part_count) + " parts: PCA per part");
  std::vector<PartData> parts(seg.part_count);
  std::vector<PartCandidate> candidates(seg.part_count);
  for (uint32_t p = 0; p < seg.part_count; ++p) {
    parts[p].membership = std::move(memberships[p]);
    candidates[p] = BuildPart(a, global, false, false, budget, 0, &parts[p]);
  }
  double pca_budget = kAim * budget * (1 - kAlignShare - kMeanShare);
  say("allocating components");
  Allocation alloc = AllocateComponents(candidates, m, pca_budget);

  // A part's own alignment can make a rigid part nearly static; it is kept
  // where its estimated rate, maps included, beats the global alignment at
  // the error the part was given.
  if (aligned && o.part_alignment) {
    say("trying per-part alignment");
    int switched = 0;
    // The global maps are paid once by the parts that use them: each such
    // part is charged its share, so the last users of the global maps see
    // their whole cost. Passes repeat while parts switch.
    const double global_bits = EstimateBits(global.alignment);
    for (int pass = 0; pass < 4; ++pass) {
      int users = 0;
      for (const PartData& d : parts) users += d.own_alignment ? 0 : 1;
      if (users == 0) break;
      int switched_now = 0;
      for (uint32_t p = 0; p < seg.part_count; ++p) {
        if (parts[p].own_alignment) continue;
        const int k = alloc.k[p];
        const double np = double(parts[p].membership.vertices.size());
        const double noise = double(k) * (3.0 * np + m) * alloc.delta * alloc.delta / 12;
        const double given = (parts[p].pca.Residual(k) + noise) * parts[p].amplification;
        double best_bits = AllocateAtStep({candidates[p]}, m, given, alloc.delta).bits + global_bits / users;
        // Own maps, affine (12 values a frame) or similarity (7): a rigid
        // part needs no more than a similarity.
        for (bool similarity : {false, true}) {
          PartData own;
          own.membership = parts[p].membership;
          PartCandidate own_candidate = BuildPart(a, global, true, similarity, budget, 0, &own);
          Allocation theirs = AllocateAtStep({own_candidate}, m, given, alloc.delta);
          if (theirs.feasible && theirs.bits < best_bits) {
            best_bits = theirs.bits;
            parts[p] = std::move(own);
            candidates[p] = own_candidate;
            candidates[p].pca = &parts[p].pca;
            candidates[p].bases = &parts[p].bases;
            ++switched_now;
          }
        }
      }
      switched += switched_now;
      if (switched_now == 0) break;
    }
    if (switched) alloc = AllocateComponents(candidates, m, pca_budget);
  }

  // Now that the bases' step is known, maps and means are quantized again
  // by the equal-slope rule instead of fixed shares: a rigid part (k = 0)
  // spends its error on its maps rather than on nothing.
  double noise_step = 0;
  int requantized = 0;
  auto requantize = [&](double step) {
    say("requantizing maps and means");
    noise_step = step;
    ++requantized;
    if (aligned) global = Prepare(a, aligned, budget, /*remove_mean=*/false, noise_step);
    for (uint32_t p = 0; p < seg.part_count; ++p)
      candidates[p] = BuildPart(a, global, parts[p].own_alignment, parts[p].similarity, budget, noise_step, &parts[p]);
  };
  requantize(alloc.delta);
  pca_budget = kAim * budget - (aligned ? double(m) * noise_step * noise_step : 0);
  alloc = AllocateComponents(candidates, m, pca_budget);

  bool any_global = false;
  for (const PartData& d : parts) any_global |= !d.own_alignment;

  StreamContents contents;
  contents.vertex_count = n;
  contents.frame_count = m;
  contents.triangle_count = uint32_t(a.triangle_count());
  contents.fps = float(a.fps);
  contents.aligned = aligned && any_global;
  contents.topology = topology.payload;
  contents.alignment = global.alignment;
  contents.multipart = true;
  contents.zstd_level = std::min(o.zstd_level, 3);
  contents.parts.resize(seg.part_count);
  for (uint32_t p = 0; p < seg.part_count; ++p) {
    contents.parts[p].vertices = parts[p].membership.vertices;
    contents.parts[p].weights = parts[p].membership.weights;
    contents.parts[p].own_alignment = parts[p].own_alignment;
    contents.parts[p].similarity = parts[p].similarity;
  }
  contents.metadata = EncoderMetadata(o.source_name, o.target_error);

  EncodeResult best, last;
  StreamContents best_contents;
  double delta = alloc.delta;
  for (int attempt = 1; attempt <= kMaxAttempts; ++attempt) {
    say("quantizing " + std::to_string(seg.part_count) + " parts (attempt " + std::to_string(attempt) + ")");
    uint32_t total_k = 0;
    contents.alignment = global.alignment;
    for (uint32_t p = 0; p < seg.part_count; ++p) {
      contents.parts[p].mean = parts[p].mean;
      contents.parts[p].alignment = parts[p].alignment;
      const int k = alloc.k[p];
      Eigen::MatrixXd uq;
      contents.parts[p].component_count = uint32_t(k);
      contents.parts[p].bases = QuantizeBases(parts[p].bases.leftCols(k), parts[p].pca, k, delta, &uq);
      contents.parts[p].coefficients = QuantizeCoefficients(FitCoefficients(uq, parts[p].y), delta);
      total_k += uint32_t(k);
    }
    last = EncodeResult();
    last.method = Method::kMotion;
    last.bytes = WriteStream(contents);
    last.components = total_k;
    last.aligned = aligned;
    last.attempts = attempt;
    last.topology_bytes = topology.payload.size();
    last.topology_coder = topology.coder;
    const Animation decoded = SelfCheck(a, o.target_error, &last);
    if (last.target_met && (best.bytes.empty() || last.bytes.size() < best.bytes.size())) {
      best = last;
      best_contents = contents;
      best.parts = ReportParts(a, decoded, parts, alloc.k);
    }
    if (last.target_met && last.error.kg_percent >= 0.9 * o.target_error) break;
    // Truncation and quantization noise were both planned against the
    // allocation budget, so the error scales with it: rescale and re-allocate.
    const double ratio = o.target_error / std::max(last.error.kg_percent, 1e-12);
    pca_budget *= std::clamp(kAim * ratio * ratio, 0.25, 4.0);
    alloc = AllocateComponents(candidates, m, pca_budget);
    // Maps and means follow the bases' step when it has moved far (they
    // carry all the error of rigid parts); each rebuild redoes the PCAs.
    if (requantized < 3 && std::abs(alloc.delta / noise_step - 1) > 0.3) {
      requantize(alloc.delta);
      alloc = AllocateComponents(candidates, m, pca_budget);
    }
    delta = alloc.delta;
  }
  if (best.bytes.empty()) {
    best = last;
    best_contents = contents;
  }
  best.attempts = last.attempts;
  std::string errors;
  char text[32];
  for (const auto& part : best.parts) {
    std::snprintf(text, sizeof text, "%s%.4f", errors.empty() ? "" : ",", part.kg_percent);
    errors += text;
  }
  if (!errors.empty()) best_contents.metadata.push_back({"part_kg_percent", errors});
  say("compressing at zstd level " + std::to_string(o.zstd_level));
  best_contents.zstd_level = o.zstd_level;
  best.bytes = WriteStream(best_contents);
  return best;
}

EncodeResult Encode(const Animation& a, const EncodeOptions& o) {
  if (o.method == Method::kPca) return EncodePca(a, o);
  EncodeResult motion = EncodeMotion(a, o);
  if (motion.method == Method::kPca) return motion;  // one part: already single-pass
  // Where the decomposition does not pay, the single-pass file is kept.
  EncodeResult single = EncodePca(a, o);
  const bool motion_ok = motion.target_met || !single.target_met;
  return motion_ok && motion.bytes.size() <= single.bytes.size() ? motion : single;
}

}  // namespace mpca
