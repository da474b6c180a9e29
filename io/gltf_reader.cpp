#include "io/gltf_reader.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "io/tinygltf_config.h"

namespace fs = std::filesystem;

namespace mpca::io {
namespace {

using Mat4 = Eigen::Matrix4d;
using Vec3 = Eigen::Vector3d;

struct Context {
  const tinygltf::Model& model;
  const std::string& path;
  [[noreturn]] void Fail(const std::string& what) const { throw Error(path + ": " + what); }
};

// ------------------------------------------------------------ accessors

double ReadComponent(const uint8_t* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); return f; }
    case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t v; std::memcpy(&v, p, 1); return normalized ? std::max(v / 127.0, -1.0) : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t v; std::memcpy(&v, p, 2); return normalized ? std::max(v / 32767.0, -1.0) : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t v; std::memcpy(&v, p, 2); return normalized ? v / 65535.0 : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t v; std::memcpy(&v, p, 4); return v; }
  }
  return 0;
}

// A value read as an index (an index buffer, sparse indices, joints),
// refused unless it is an integer in [0, limit): a FLOAT -1.0 must not
// reach a cast to an unsigned type (undefined behaviour).
size_t ToIndex(const Context& cx, double v, size_t limit, const char* what) {
  if (!(v >= 0) || v != std::floor(v) || !(v < double(limit)))
    cx.Fail(std::string(what) + " " + std::to_string(v) + " is not an integer in [0, " + std::to_string(limit) + ")");
  return size_t(v);
}

// Checks accessor `index`'s type and its count against the bytes that back
// it, before anything is allocated: "count": 1000000000 over a 16-byte
// buffer is refused here, not after asking for 8 GB. Returns the count.
size_t CheckAccessor(const Context& cx, int index, int want_components = 0) {
  const auto& m = cx.model;
  if (index < 0 || size_t(index) >= m.accessors.size()) cx.Fail("accessor index out of range");
  const tinygltf::Accessor& acc = m.accessors[size_t(index)];
  const int comps = tinygltf::GetNumComponentsInType(uint32_t(acc.type));
  const int csize = tinygltf::GetComponentSizeInBytes(uint32_t(acc.componentType));
  if (comps <= 0 || csize <= 0) cx.Fail("accessor " + std::to_string(index) + " has an invalid type");
  if (want_components && comps != want_components)
    cx.Fail("accessor " + std::to_string(index) + " has " + std::to_string(comps) +
            " components, expected " + std::to_string(want_components));
  const size_t count = acc.count;
  const size_t elem_bytes = size_t(comps * csize);
  if (acc.bufferView >= 0 && count > 0) {
    if (size_t(acc.bufferView) >= m.bufferViews.size()) cx.Fail("bufferView index out of range");
    const tinygltf::BufferView& view = m.bufferViews[size_t(acc.bufferView)];
    // tinygltf does not check a view against its buffer: do it here, first.
    if (view.buffer < 0 || size_t(view.buffer) >= m.buffers.size()) cx.Fail("buffer index out of range");
    const size_t buffer_bytes = m.buffers[size_t(view.buffer)].data.size();
    if (view.byteOffset > buffer_bytes || view.byteLength > buffer_bytes - view.byteOffset)
      cx.Fail("bufferView " + std::to_string(acc.bufferView) + " reaches past the end of its buffer");
    const size_t stride = view.byteStride ? view.byteStride : elem_bytes;
    const size_t avail = acc.byteOffset <= view.byteLength ? view.byteLength - acc.byteOffset : 0;
    if (avail < elem_bytes || count - 1 > (avail - elem_bytes) / stride)
      cx.Fail("accessor " + std::to_string(index) + " has " + std::to_string(count) +
              " elements, more than its bufferView holds");
  }
  // An accessor without a view is zeros (plus sparse values): nothing backs
  // its count, so it may not claim more elements than the buffers hold
  // bytes (a real model's accessors never do).
  if (acc.bufferView < 0) {
    size_t total = 0;
    for (const auto& b : m.buffers) total += b.data.size();
    if (count > std::max<size_t>(total, 1024))
      cx.Fail("accessor " + std::to_string(index) + " has " + std::to_string(count) +
              " elements and no bufferView, more than the file's buffers hold bytes");
  }
  if (acc.sparse.isSparse && (acc.sparse.count < 0 || size_t(acc.sparse.count) > count))
    cx.Fail("accessor " + std::to_string(index) + " has more sparse entries than elements");
  if (count > SIZE_MAX / 8 / size_t(comps)) cx.Fail("accessor " + std::to_string(index) + " is too large");
  return count;
}

// Reads `accessor` into count * components doubles, with bounds checks on
// every view (tinygltf does not check them), sparse substitution included.
std::vector<double> ReadAccessor(const Context& cx, int index, int want_components = 0) {
  const auto& m = cx.model;
  const size_t count = CheckAccessor(cx, index, want_components);
  const tinygltf::Accessor& acc = m.accessors[size_t(index)];
  const int comps = tinygltf::GetNumComponentsInType(uint32_t(acc.type));
  const int csize = tinygltf::GetComponentSizeInBytes(uint32_t(acc.componentType));
  std::vector<double> out(count * size_t(comps), 0.0);

  auto read_view = [&](int view_index, size_t byte_offset, size_t n, int ctype, int nc,
                       size_t elem_size, auto&& sink) {
    if (view_index < 0 || size_t(view_index) >= m.bufferViews.size()) cx.Fail("bufferView index out of range");
    const tinygltf::BufferView& view = m.bufferViews[size_t(view_index)];
    if (view.buffer < 0 || size_t(view.buffer) >= m.buffers.size()) cx.Fail("buffer index out of range");
    const auto& data = m.buffers[size_t(view.buffer)].data;
    const size_t stride = view.byteStride ? view.byteStride : elem_size;
    if (n == 0) return;
    const size_t begin = view.byteOffset + byte_offset;
    const size_t span = (n - 1) * stride + elem_size;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset ||
        byte_offset > view.byteLength || span > view.byteLength - byte_offset)
      cx.Fail("accessor " + std::to_string(index) + " reads past the end of its buffer");
    const int cs = tinygltf::GetComponentSizeInBytes(uint32_t(ctype));
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < nc; ++c) sink(i, c, data.data() + begin + i * stride + size_t(c * cs));
  };
  const size_t elem = size_t(comps * csize);
  if (acc.bufferView >= 0)
    read_view(acc.bufferView, acc.byteOffset, count, acc.componentType, comps, elem,
              [&](size_t i, int c, const uint8_t* p) {
                out[i * size_t(comps) + size_t(c)] = ReadComponent(p, acc.componentType, acc.normalized);
              });
  if (acc.sparse.isSparse) {
    const size_t n = size_t(acc.sparse.count);
    std::vector<size_t> idx(n);
    const int itype = acc.sparse.indices.componentType;
    read_view(acc.sparse.indices.bufferView, size_t(acc.sparse.indices.byteOffset), n, itype, 1,
              size_t(tinygltf::GetComponentSizeInBytes(uint32_t(itype))),
              [&](size_t i, int, const uint8_t* p) { idx[i] = ToIndex(cx, ReadComponent(p, itype, false), count, "sparse accessor index"); });
    read_view(acc.sparse.values.bufferView, size_t(acc.sparse.values.byteOffset), n,
              acc.componentType, comps, elem, [&](size_t i, int c, const uint8_t* p) {
                if (idx[i] >= count) cx.Fail("sparse accessor index out of range");
                out[idx[i] * size_t(comps) + size_t(c)] = ReadComponent(p, acc.componentType, acc.normalized);
              });
  }
  return out;
}

// ------------------------------------------------------------ animation

struct Sampler {
  std::vector<double> times;
  std::vector<double> values;  // CUBICSPLINE: in-tangent, value, out-tangent per key
  int width = 0;               // values per key (per element of the triple)
  enum { kLinear, kStep, kCubic } mode = kLinear;
};

// Three.js's Quaternion.slerpFlat, so results agree with its reference bakes.
void Slerp(const double* a, const double* b, double t, double* out) {
  double x0 = a[0], y0 = a[1], z0 = a[2], w0 = a[3];
  const double x1 = b[0], y1 = b[1], z1 = b[2], w1 = b[3];
  if (t == 1) { std::copy(b, b + 4, out); return; }
  if (t != 0 && (w0 != w1 || x0 != x1 || y0 != y1 || z0 != z1)) {
    double s = 1 - t;
    const double cosv = x0 * x1 + y0 * y1 + z0 * z1 + w0 * w1;
    const double dir = cosv >= 0 ? 1 : -1;
    const double sqr_sin = 1 - cosv * cosv;
    if (sqr_sin > 2.220446049250313e-16) {
      const double sinv = std::sqrt(sqr_sin), len = std::atan2(sinv, cosv * dir);
      s = std::sin(s * len) / sinv;
      t = std::sin(t * len) / sinv;
    }
    const double tdir = t * dir;
    x0 = x0 * s + x1 * tdir; y0 = y0 * s + y1 * tdir; z0 = z0 * s + z1 * tdir; w0 = w0 * s + w1 * tdir;
    if (s == 1 - t) {
      const double f = 1 / std::sqrt(x0 * x0 + y0 * y0 + z0 * z0 + w0 * w0);
      x0 *= f; y0 *= f; z0 *= f; w0 *= f;
    }
  }
  out[0] = x0; out[1] = y0; out[2] = z0; out[3] = w0;
}

void Sample(const Sampler& s, double t, bool quaternion, double* out) {
  const int w = s.width;
  const size_t keys = s.times.size();
  const int stride = s.mode == Sampler::kCubic ? 3 * w : w;
  const int value_at = s.mode == Sampler::kCubic ? w : 0;
  auto value = [&](size_t key) { return s.values.data() + key * size_t(stride) + size_t(value_at); };
  if (t <= s.times.front() || keys == 1) { std::copy(value(0), value(0) + w, out); return; }
  if (t >= s.times.back()) { std::copy(value(keys - 1), value(keys - 1) + w, out); return; }
  const size_t i1 = size_t(std::upper_bound(s.times.begin(), s.times.end(), t) - s.times.begin());
  const size_t i0 = i1 - 1;
  const double t0 = s.times[i0], t1 = s.times[i1], dt = t1 - t0;
  const double u = dt > 0 ? (t - t0) / dt : 0;
  if (s.mode == Sampler::kStep) { std::copy(value(i0), value(i0) + w, out); return; }
  if (s.mode == Sampler::kLinear) {
    if (quaternion) { Slerp(value(i0), value(i1), u, out); return; }
    for (int c = 0; c < w; ++c) out[c] = value(i0)[c] * (1 - u) + value(i1)[c] * u;
    return;
  }
  // Cubic Hermite spline, tangents scaled by the key interval (glTF spec,
  // three.js GLTFCubicSplineInterpolant).
  const double uu = u * u, uuu = uu * u;
  const double s2 = -2 * uuu + 3 * uu, s3 = uuu - uu, s0 = 1 - s2, s1 = s3 - uu + u;
  const double* k0 = s.values.data() + i0 * size_t(stride);
  const double* k1 = s.values.data() + i1 * size_t(stride);
  for (int c = 0; c < w; ++c)
    out[c] = s0 * k0[w + c] + s1 * k0[2 * w + c] * dt + s2 * k1[w + c] + s3 * k1[c] * dt;
  if (quaternion) {
    double n = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3]);
    if (n > 0) for (int c = 0; c < 4; ++c) out[c] /= n;
  }
}

enum class Path { kTranslation, kRotation, kScale, kWeights };
struct Channel {
  int node;
  Path path;
  Sampler sampler;
};

struct NodeState {
  double t[3] = {0, 0, 0}, r[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
  bool has_matrix = false;
  Mat4 matrix = Mat4::Identity();
  std::vector<double> weights;
  Mat4 world = Mat4::Identity();
};

Mat4 LocalMatrix(const NodeState& n) {
  if (n.has_matrix) return n.matrix;
  Eigen::Quaterniond q(n.r[3], n.r[0], n.r[1], n.r[2]);
  Eigen::Affine3d a = Eigen::Translation3d(n.t[0], n.t[1], n.t[2]) * q *
                      Eigen::Scaling(n.s[0], n.s[1], n.s[2]);
  return a.matrix();
}

const tinygltf::Animation* FindClip(const Context& cx, const std::string& clip) {
  const auto& anims = cx.model.animations;
  if (anims.empty()) cx.Fail("has no animation clips");
  for (const auto& a : anims) if (a.name == clip) return &a;
  char* end = nullptr;
  long index = std::strtol(clip.c_str(), &end, 10);
  if (!clip.empty() && *end == 0 && index >= 0 && size_t(index) < anims.size()) return &anims[size_t(index)];
  std::string names;
  for (size_t i = 0; i < anims.size(); ++i)
    names += (i ? ", " : "") + std::to_string(i) + (anims[i].name.empty() ? "" : " \"" + anims[i].name + "\"");
  cx.Fail("no animation clip \"" + clip + "\" (clips: " + names + ")");
}

std::vector<Channel> LoadChannels(const Context& cx, const tinygltf::Animation& anim) {
  std::vector<Channel> channels;
  for (const auto& ch : anim.channels) {
    Channel c;
    c.node = ch.target_node;
    if (c.node < 0 || size_t(c.node) >= cx.model.nodes.size()) continue;  // glTF allows untargeted channels
    if (ch.target_path == "translation") c.path = Path::kTranslation;
    else if (ch.target_path == "rotation") c.path = Path::kRotation;
    else if (ch.target_path == "scale") c.path = Path::kScale;
    else if (ch.target_path == "weights") c.path = Path::kWeights;
    else continue;  // e.g. KHR_animation_pointer: not evaluated
    if (ch.sampler < 0 || size_t(ch.sampler) >= anim.samplers.size()) cx.Fail("animation sampler index out of range");
    const auto& smp = anim.samplers[size_t(ch.sampler)];
    Sampler& s = c.sampler;
    s.times = ReadAccessor(cx, smp.input, 1);
    s.values = ReadAccessor(cx, smp.output);
    if (s.times.empty()) cx.Fail("animation sampler with no keyframes");
    for (size_t i = 0; i < s.times.size(); ++i)
      if (!std::isfinite(s.times[i]) || (i && s.times[i] < s.times[i - 1]))
        cx.Fail("animation keyframe times are not increasing");
    if (smp.interpolation == "STEP") s.mode = Sampler::kStep;
    else if (smp.interpolation == "CUBICSPLINE") s.mode = Sampler::kCubic;
    const size_t per_key = s.values.size() / s.times.size() / (s.mode == Sampler::kCubic ? 3 : 1);
    s.width = int(per_key);
    const int expect = c.path == Path::kRotation ? 4 : c.path == Path::kWeights ? 0 : 3;
    if (per_key == 0 || (expect && s.width != expect) ||
        s.values.size() != per_key * s.times.size() * (s.mode == Sampler::kCubic ? 3 : 1))
      cx.Fail("animation sampler output does not match its keyframes");
    channels.push_back(std::move(c));
  }
  return channels;
}

// ------------------------------------------------------------ meshes

struct Primitive {
  int node, mesh, skin;
  std::vector<double> base;                 // 3 per vertex
  std::vector<std::vector<double>> targets; // POSITION deltas per morph target
  std::vector<double> joints, weights;      // 4 per vertex
  size_t first_vertex;
};

std::vector<uint32_t> Triangulate(const Context& cx, const tinygltf::Primitive& p, size_t vertices) {
  std::vector<uint32_t> idx;
  if (p.indices >= 0) {
    for (double v : ReadAccessor(cx, p.indices, 1)) idx.push_back(uint32_t(ToIndex(cx, v, vertices, "primitive index")));
  } else {
    for (size_t i = 0; i < vertices; ++i) idx.push_back(uint32_t(i));
  }
  for (uint32_t v : idx) if (v >= vertices) cx.Fail("primitive index out of range");
  std::vector<uint32_t> tri;
  if (p.mode == TINYGLTF_MODE_TRIANGLES || p.mode == -1) {
    tri.assign(idx.begin(), idx.end() - std::ptrdiff_t(idx.size() % 3));
  } else if (p.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 2; i < idx.size(); ++i) {
      if (i % 2 == 0) tri.insert(tri.end(), {idx[i - 2], idx[i - 1], idx[i]});
      else tri.insert(tri.end(), {idx[i - 1], idx[i - 2], idx[i]});
    }
  } else if (p.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (size_t i = 2; i < idx.size(); ++i) tri.insert(tri.end(), {idx[0], idx[i - 1], idx[i]});
  }
  return tri;
}

bool IsTriangleMode(int mode) {
  return mode == -1 || mode == TINYGLTF_MODE_TRIANGLES || mode == TINYGLTF_MODE_TRIANGLE_STRIP ||
         mode == TINYGLTF_MODE_TRIANGLE_FAN;
}

bool ReadFileInsideFolder(std::vector<unsigned char>* out, std::string* err, const std::string& file,
                          void* folder) {
  // Buffer and image URIs may not leave the folder of the glTF file.
  std::error_code ec;
  const fs::path base = fs::weakly_canonical(*static_cast<const fs::path*>(folder), ec);
  const fs::path target = fs::weakly_canonical(fs::path(file), ec);
  auto mismatch = std::mismatch(base.begin(), base.end(), target.begin(), target.end());
  if (mismatch.first != base.end()) {
    if (err) *err += "URI " + file + " points outside the glTF file's folder";
    return false;
  }
  return tinygltf::ReadWholeFile(out, err, file, nullptr);
}

bool SkipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
  return true;  // positions only: textures are never decoded
}

}  // namespace

double Duration(const std::vector<Channel>& channels) {
  double duration = 0;
  for (const Channel& c : channels) duration = std::max(duration, c.sampler.times.back());
  return duration;
}

// Frames of the bake at options.fps, or an error naming the limit when
// frames x vertices x 3 would exceed options.max_coordinates.
uint32_t CheckBakeSize(const Context& cx, double duration, size_t vertices, const GltfOptions& options) {
  // In double first: a hostile duration must not wrap the frame count.
  const double frame_count = std::round(std::max(duration, 0.0) * options.fps) + 1;
  if (!(frame_count * double(vertices) * 3 <= options.max_coordinates) || frame_count > UINT32_MAX) {
    char limit[32];
    std::snprintf(limit, sizeof limit, "%.3g", options.max_coordinates);
    cx.Fail(std::string("the baked animation would exceed ") + limit + " coordinates");
  }
  return uint32_t(frame_count);
}

// Everything sampling needs, read once: the loaded model, the clip's
// channels, the node order and rest state, the primitives and the skins.
struct GltfClip::State {
  std::string path;
  tinygltf::Model model;
  double fps = 30, duration = 0;
  uint32_t frames = 0;
  size_t vertex_total = 0;
  std::vector<uint32_t> triangles;
  std::vector<Channel> channels;
  std::vector<std::pair<int, int>> order;  // (node, parent), depth-first pre-order
  std::vector<NodeState> rest;
  std::vector<Primitive> prims;
  std::vector<std::vector<Mat4>> ibm;  // inverse bind matrices per skin
};

GltfClip::~GltfClip() = default;
uint32_t GltfClip::vertex_count() const { return uint32_t(state_->vertex_total); }
uint32_t GltfClip::frame_count() const { return state_->frames; }
const std::vector<uint32_t>& GltfClip::triangles() const { return state_->triangles; }

GltfClip::GltfClip(const std::string& path, const GltfOptions& options) : state_(std::make_unique<State>()) {
  if (!(std::isfinite(options.fps) && options.fps > 0 && options.fps <= 10000))
    throw Error(path + ": --fps must be in (0, 10000]");
  State& st = *state_;
  st.path = path;
  st.fps = options.fps;
  tinygltf::Model& model = st.model;
  tinygltf::TinyGLTF loader;
  fs::path folder = fs::absolute(fs::path(path)).parent_path();
  tinygltf::FsCallbacks fs_callbacks{&tinygltf::FileExists, &tinygltf::ExpandFilePath,
                                     &ReadFileInsideFolder, &tinygltf::WriteWholeFile, &folder};
  loader.SetFsCallbacks(fs_callbacks);
  loader.SetImageLoader(&SkipImage, nullptr);
  std::string err, warn;
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  bool ok = ext == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                          : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  if (!ok) {
    std::string first = err.substr(0, err.find('\n'));
    throw Error(path + ": cannot load glTF" + (first.empty() ? "" : ": " + first));
  }
  Context cx{model, st.path};
  const tinygltf::Animation* clip = FindClip(cx, options.clip);
  st.channels = LoadChannels(cx, *clip);
  const std::vector<Channel>& channels = st.channels;

  // Scene roots and the pre-order node list.
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    int scene = model.defaultScene >= 0 && size_t(model.defaultScene) < model.scenes.size() ? model.defaultScene : 0;
    roots = model.scenes[size_t(scene)].nodes;
  } else {
    std::vector<bool> is_child(model.nodes.size());
    for (const auto& n : model.nodes) for (int c : n.children) if (c >= 0 && size_t(c) < is_child.size()) is_child[size_t(c)] = true;
    for (size_t i = 0; i < model.nodes.size(); ++i) if (!is_child[i]) roots.push_back(int(i));
  }
  // (node, parent) in depth-first pre-order; a visited set stops cycles.
  std::vector<std::pair<int, int>>& order = st.order;
  std::vector<bool> visited(model.nodes.size());
  std::vector<std::pair<int, int>> stack;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, -1});
  while (!stack.empty()) {
    auto [node, parent] = stack.back();
    stack.pop_back();
    if (node < 0 || size_t(node) >= model.nodes.size()) cx.Fail("node index out of range");
    if (visited[size_t(node)]) cx.Fail("the node hierarchy is not a tree");
    visited[size_t(node)] = true;
    order.push_back({node, parent});
    const auto& children = model.nodes[size_t(node)].children;
    for (auto it = children.rbegin(); it != children.rend(); ++it) stack.push_back({*it, node});
  }

  // Rest state of every node.
  std::vector<NodeState>& rest = st.rest;
  rest.resize(model.nodes.size());
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    const auto& n = model.nodes[i];
    NodeState& s = rest[i];
    if (n.matrix.size() == 16) {
      s.has_matrix = true;
      for (int k = 0; k < 16; ++k) s.matrix(k % 4, k / 4) = n.matrix[size_t(k)];
    }
    if (n.translation.size() == 3) std::copy(n.translation.begin(), n.translation.end(), s.t);
    if (n.rotation.size() == 4) std::copy(n.rotation.begin(), n.rotation.end(), s.r);
    if (n.scale.size() == 3) std::copy(n.scale.begin(), n.scale.end(), s.s);
    if (n.mesh >= 0 && size_t(n.mesh) < model.meshes.size()) {
      const auto& mesh = model.meshes[size_t(n.mesh)];
      size_t targets = mesh.primitives.empty() ? 0 : mesh.primitives[0].targets.size();
      s.weights.assign(targets, 0.0);
      const auto& w = !n.weights.empty() ? n.weights : mesh.weights;
      for (size_t k = 0; k < std::min(targets, w.size()); ++k) s.weights[k] = w[k];
    }
  }
  for (const Channel& c : channels)  // animated nodes follow TRS, never a matrix
    if (c.path != Path::kWeights) rest[size_t(c.node)].has_matrix = false;

  // The size of the bake, from the accessors' declared counts and the
  // keyframe times, is checked before any mesh accessor is read: a file
  // over the limit is refused without holding its vertex data as doubles.
  {
    size_t declared = 0;
    for (auto [node, parent] : order) {
      const auto& n = model.nodes[size_t(node)];
      if (n.mesh < 0 || size_t(n.mesh) >= model.meshes.size()) continue;  // the full pass names it
      for (const auto& p : model.meshes[size_t(n.mesh)].primitives) {
        auto pos = p.attributes.find("POSITION");
        if (!IsTriangleMode(p.mode) || pos == p.attributes.end()) continue;
        declared += CheckAccessor(cx, pos->second, 3);
      }
    }
    CheckBakeSize(cx, Duration(channels), declared, options);
  }

  // Triangle primitives of the scene, in the corpus vertex order.
  std::vector<Primitive>& prims = st.prims;
  size_t& vertex_total = st.vertex_total;
  for (auto [node, parent] : order) {
    const auto& n = model.nodes[size_t(node)];
    if (n.mesh < 0) continue;
    if (size_t(n.mesh) >= model.meshes.size()) cx.Fail("mesh index out of range");
    for (const auto& p : model.meshes[size_t(n.mesh)].primitives) {
      if (!IsTriangleMode(p.mode)) continue;  // points and lines carry no surface
      auto pos = p.attributes.find("POSITION");
      if (pos == p.attributes.end()) continue;
      Primitive prim;
      prim.node = node;
      prim.mesh = n.mesh;
      prim.skin = n.skin;
      prim.base = ReadAccessor(cx, pos->second, 3);
      const size_t count = prim.base.size() / 3;
      for (const auto& t : p.targets) {
        auto tp = t.find("POSITION");
        prim.targets.push_back(tp == t.end() ? std::vector<double>(count * 3, 0.0) : ReadAccessor(cx, tp->second, 3));
        if (prim.targets.back().size() != count * 3) cx.Fail("morph target size differs from POSITION");
      }
      if (prim.skin >= 0) {
        if (size_t(prim.skin) >= model.skins.size()) cx.Fail("skin index out of range");
        auto j = p.attributes.find("JOINTS_0"), w = p.attributes.find("WEIGHTS_0");
        if (j == p.attributes.end() || w == p.attributes.end()) cx.Fail("skinned primitive without JOINTS_0/WEIGHTS_0");
        prim.joints = ReadAccessor(cx, j->second, 4);
        prim.weights = ReadAccessor(cx, w->second, 4);
        if (prim.joints.size() != count * 4 || prim.weights.size() != count * 4)
          cx.Fail("skin attributes differ in count from POSITION");
        // Float weights are normalised to sum 1, as three.js does for
        // assets that do not quite sum to one.
        if (!model.accessors[size_t(w->second)].normalized) {
          for (size_t v = 0; v < count; ++v) {
            double* wv = &prim.weights[4 * v];
            double sum = std::abs(wv[0]) + std::abs(wv[1]) + std::abs(wv[2]) + std::abs(wv[3]);
            if (sum > 0 && std::isfinite(1 / sum)) for (int k = 0; k < 4; ++k) wv[k] /= sum;
            else { wv[0] = 1; wv[1] = wv[2] = wv[3] = 0; }
          }
        }
      }
      std::vector<uint32_t> tri = Triangulate(cx, p, count);
      for (uint32_t v : tri) st.triangles.push_back(uint32_t(vertex_total + v));
      prim.first_vertex = vertex_total;
      vertex_total += count;
      prims.push_back(std::move(prim));
    }
  }
  if (prims.empty()) cx.Fail("the default scene has no triangle meshes");
  if (vertex_total > UINT32_MAX / 4) cx.Fail("too many vertices");

  // Inverse bind matrices per skin.
  std::vector<std::vector<Mat4>>& ibm = st.ibm;
  ibm.resize(model.skins.size());
  for (size_t s = 0; s < model.skins.size(); ++s) {
    const auto& skin = model.skins[s];
    ibm[s].assign(skin.joints.size(), Mat4::Identity());
    if (skin.inverseBindMatrices >= 0) {
      std::vector<double> m = ReadAccessor(cx, skin.inverseBindMatrices, 16);
      if (m.size() < skin.joints.size() * 16) cx.Fail("skin has fewer inverse bind matrices than joints");
      for (size_t j = 0; j < skin.joints.size(); ++j)
        for (int k = 0; k < 16; ++k) ibm[s][j](k % 4, k / 4) = m[j * 16 + size_t(k)];
    }
    for (int joint : skin.joints) if (joint < 0 || size_t(joint) >= model.nodes.size()) cx.Fail("skin joint index out of range");
  }

  st.duration = Duration(channels);
  st.frames = CheckBakeSize(cx, st.duration, vertex_total, options);
}

void GltfClip::Bake(uint32_t first, uint32_t count, float* positions) const {
  const State& st = *state_;
  if (uint64_t(first) + count > st.frames) throw Error(st.path + ": frames past the clip's end requested");
  const tinygltf::Model& model = st.model;
  const Context cx{model, st.path};
  const std::vector<Primitive>& prims = st.prims;
  std::vector<NodeState> state;
  std::vector<Mat4> joint_matrix;
  std::vector<double> value;
  for (uint32_t f = first; f < first + count; ++f) {
    const double t = std::min(f / st.fps, st.duration);
    state = st.rest;
    for (const Channel& c : st.channels) {
      NodeState& s = state[size_t(c.node)];
      value.resize(size_t(c.sampler.width));
      Sample(c.sampler, t, c.path == Path::kRotation, value.data());
      switch (c.path) {
        case Path::kTranslation: std::copy(value.begin(), value.end(), s.t); break;
        case Path::kRotation: std::copy(value.begin(), value.end(), s.r); break;
        case Path::kScale: std::copy(value.begin(), value.end(), s.s); break;
        case Path::kWeights:
          for (size_t k = 0; k < std::min(value.size(), s.weights.size()); ++k) s.weights[k] = value[k];
          break;
      }
    }
    for (auto [node, parent] : st.order)
      state[size_t(node)].world = (parent >= 0 ? state[size_t(parent)].world : Mat4::Identity()) *
                                  LocalMatrix(state[size_t(node)]);
    float* out = positions + size_t(f - first) * st.vertex_total * 3;
    for (const Primitive& p : prims) {
      const NodeState& ns = state[size_t(p.node)];
      const size_t count = p.base.size() / 3;
      if (p.skin >= 0) {
        const auto& skin = model.skins[size_t(p.skin)];
        joint_matrix.resize(skin.joints.size());
        for (size_t j = 0; j < skin.joints.size(); ++j)
          joint_matrix[j] = state[size_t(skin.joints[j])].world * st.ibm[size_t(p.skin)][j];
      }
      for (size_t v = 0; v < count; ++v) {
        Vec3 pos(p.base[3 * v], p.base[3 * v + 1], p.base[3 * v + 2]);
        for (size_t k = 0; k < p.targets.size() && k < ns.weights.size(); ++k)
          if (ns.weights[k] != 0) pos += ns.weights[k] * Vec3(p.targets[k][3 * v], p.targets[k][3 * v + 1], p.targets[k][3 * v + 2]);
        Eigen::Vector4d h(pos.x(), pos.y(), pos.z(), 1.0), r;
        if (p.skin >= 0) {
          r.setZero();
          for (int k = 0; k < 4; ++k) {
            const double w = p.weights[4 * v + size_t(k)];
            if (w == 0) continue;
            const size_t joint = ToIndex(cx, p.joints[4 * v + size_t(k)], joint_matrix.size(), "vertex joint index");
            r += w * (joint_matrix[joint] * h);
          }
        } else {
          r = ns.world * h;
        }
        float* o = out + 3 * (p.first_vertex + v);
        o[0] = float(r.x()); o[1] = float(r.y()); o[2] = float(r.z());
      }
    }
  }
}

Animation ReadGltf(const std::string& path, const GltfOptions& options) {
  const GltfClip clip(path, options);
  Animation a;
  a.source = path;
  a.fps = options.fps;
  a.vertex_count = clip.vertex_count();
  a.frame_count = clip.frame_count();
  a.triangles = clip.triangles();
  a.positions.resize(size_t(a.frame_count) * a.vertex_count * 3);
  clip.Bake(0, a.frame_count, a.positions.data());
  return a;
}

}  // namespace mpca::io
