#include "codec/enc/baselines/baselines.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <zstd.h>
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

namespace mpca::baselines {
namespace {

std::vector<uint8_t> Compress(const void* data, size_t size) {
  std::vector<uint8_t> out(ZSTD_compressBound(size));
  size_t n = ZSTD_compress(out.data(), out.size(), data, size, 19);
  if (ZSTD_isError(n)) throw std::runtime_error("zstd failed");
  out.resize(n);
  return out;
}

std::vector<uint8_t> Decompress(const std::vector<uint8_t>& packed, size_t size) {
  std::vector<uint8_t> out(size);
  size_t n = ZSTD_decompress(out.data(), size, packed.data(), packed.size());
  if (ZSTD_isError(n) || n != size) throw std::runtime_error("zstd failed");
  return out;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

Animation Shell(const Animation& a) {
  Animation d;
  d.vertex_count = a.vertex_count;
  d.frame_count = a.frame_count;
  d.triangles = a.triangles;
  d.fps = a.fps;
  d.positions.resize(a.positions.size());
  return d;
}

}  // namespace

BaselineResult Float32Zstd(const Animation& a) {
  BaselineResult r;
  const auto positions = Compress(a.positions.data(), a.positions.size() * 4);
  const auto faces = Compress(a.triangles.data(), a.triangles.size() * 4);
  r.bytes = positions.size() + faces.size();
  r.connectivity_bytes = faces.size();
  const auto start = std::chrono::steady_clock::now();
  r.decoded = Shell(a);
  auto raw = Decompress(positions, a.positions.size() * 4);
  std::memcpy(r.decoded.positions.data(), raw.data(), raw.size());
  r.decode_seconds = Seconds(start);
  return r;
}

BaselineResult QuantizedDeltaFrames(const Animation& a, int bits, uint32_t iframe_interval) {
  if (bits < 2 || bits > 16) throw std::invalid_argument("bits must be in [2, 16]");
  BaselineResult r;
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < a.positions.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], a.positions[i]);
    hi[i % 3] = std::max(hi[i % 3], a.positions[i]);
  }
  const double levels = double((1u << bits) - 1);
  double scale[3];
  for (int c = 0; c < 3; ++c) scale[c] = hi[c] > lo[c] ? (hi[c] - lo[c]) / levels : 1.0;
  // Planar per frame (x, y, z), frame-to-frame differences as 16 bits.
  const size_t per_frame = size_t(a.vertex_count) * 3;
  std::vector<uint16_t> q(a.positions.size()), deltas(a.positions.size());
  for (uint32_t f = 0; f < a.frame_count; ++f)
    for (uint32_t v = 0; v < a.vertex_count; ++v)
      for (int c = 0; c < 3; ++c) {
        const size_t src = size_t(f) * per_frame + 3 * v + size_t(c);
        const size_t dst = size_t(f) * per_frame + size_t(c) * a.vertex_count + v;
        q[dst] = uint16_t(std::lround((a.positions[src] - lo[c]) / scale[c]));
        const bool iframe = f == 0 || (iframe_interval && f % iframe_interval == 0);
        deltas[dst] = uint16_t(q[dst] - (iframe ? 0 : q[dst - per_frame]));
      }
  const auto packed = Compress(deltas.data(), deltas.size() * 2);
  const auto faces = Compress(a.triangles.data(), a.triangles.size() * 4);
  r.bytes = packed.size() + faces.size() + 24;  // + the box
  r.connectivity_bytes = faces.size();
  const auto start = std::chrono::steady_clock::now();
  r.decoded = Shell(a);
  auto raw = Decompress(packed, deltas.size() * 2);
  std::vector<uint16_t> d(deltas.size());
  std::memcpy(d.data(), raw.data(), raw.size());
  for (uint32_t f = 1; f < a.frame_count; ++f) {
    if (iframe_interval && f % iframe_interval == 0) continue;
    for (size_t i = size_t(f) * per_frame; i < size_t(f + 1) * per_frame; ++i) d[i] = uint16_t(d[i] + d[i - per_frame]);
  }
  for (uint32_t f = 0; f < a.frame_count; ++f)
    for (uint32_t v = 0; v < a.vertex_count; ++v)
      for (int c = 0; c < 3; ++c)
        r.decoded.positions[size_t(f) * per_frame + 3 * v + size_t(c)] =
            float(lo[c] + scale[c] * d[size_t(f) * per_frame + size_t(c) * a.vertex_count + v]);
  r.decode_seconds = Seconds(start);
  return r;
}

namespace {

std::unique_ptr<draco::Mesh> DracoMesh(const Animation& a, const float* positions) {
  auto mesh = std::make_unique<draco::Mesh>();
  mesh->set_num_points(a.vertex_count);
  draco::GeometryAttribute pos;
  pos.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
  const int att = mesh->AddAttribute(pos, true, a.vertex_count);
  for (uint32_t i = 0; i < a.vertex_count; ++i)
    mesh->attribute(att)->SetAttributeValue(draco::AttributeValueIndex(i), positions + 3 * i);
  for (size_t t = 0; t + 2 < a.triangles.size(); t += 3)
    mesh->AddFace({draco::PointIndex(a.triangles[t]), draco::PointIndex(a.triangles[t + 1]),
                   draco::PointIndex(a.triangles[t + 2])});
  return mesh;
}

size_t DracoSize(const draco::Mesh& mesh, int bits, int method, draco::EncoderBuffer* out) {
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, bits);
  encoder.SetEncodingMethod(method);
  if (!encoder.EncodeMeshToBuffer(mesh, out).ok()) throw std::runtime_error("Draco could not encode a frame");
  return out->size();
}

}  // namespace

BaselineResult DracoPerFrame(const Animation& a, int bits) {
  BaselineResult r;
  r.decoded = Shell(a);
  // Connectivity: the first frame's mesh with every position equal.
  std::vector<float> flat(size_t(a.vertex_count) * 3, 0.0f);
  draco::EncoderBuffer scratch;
  r.connectivity_bytes = DracoSize(*DracoMesh(a, flat.data()), bits, draco::MESH_EDGEBREAKER_ENCODING, &scratch);
  for (uint32_t f = 0; f < a.frame_count; ++f) {
    auto mesh = DracoMesh(a, a.Frame(f));
    draco::EncoderBuffer edgebreaker, sequential;
    const size_t size = DracoSize(*mesh, bits, draco::MESH_EDGEBREAKER_ENCODING, &edgebreaker);
    r.bytes += f == 0 ? size : size - std::min(size, r.connectivity_bytes);
    // Quantized positions do not depend on the connectivity coder, and the
    // sequential coder keeps vertex order: decode that to measure.
    DracoSize(*mesh, bits, draco::MESH_SEQUENTIAL_ENCODING, &sequential);
    const auto start = std::chrono::steady_clock::now();
    draco::DecoderBuffer in;
    in.Init(sequential.data(), sequential.size());
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&in);
    if (!decoded.ok()) throw std::runtime_error("Draco could not decode a frame");
    const draco::PointAttribute* p = decoded.value()->GetNamedAttribute(draco::GeometryAttribute::POSITION);
    for (uint32_t i = 0; i < a.vertex_count; ++i)
      p->GetMappedValue(draco::PointIndex(i), r.decoded.Frame(f) + 3 * i);
    r.decode_seconds += Seconds(start);
  }
  return r;
}

}  // namespace mpca::baselines
