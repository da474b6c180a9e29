// Frame reconstruction: per part, the seed paper's Equation 1 followed by
// the part's inverse alignment,
//   p_i = A_k (mean_i + sum_j c_kj e_ij) + t_k ,
// and the parts' blend at shared vertices, out_v = sum_p w_pv p_pv.
// A fractional time blends the positions of its two frames (not their
// coefficients, which would bend under the affine map).
#include <cstring>

#include "codec/dec/dec_model.h"

namespace mpca::dec {
namespace {
// Vertices per block: the block's 3 * kBlock floats stay in L1 while every
// basis is added, and the scratch lives on the stack (no allocation).
constexpr uint32_t kBlock = 256;

// Mean plus weighted bases of part vertices [begin, begin + count) at
// `frame`, in aligned space, into block.
void PartBlock(const Part& part, uint32_t frame, uint32_t begin, uint32_t count, float* block) {
  const uint32_t n = part.vertex_count, k = part.component_count;
  const float* c = part.coefficients + uint64_t(frame) * k;
  const uint32_t len = 3 * count;
  std::memcpy(block, part.mean + 3 * uint64_t(begin), len * sizeof(float));
  for (uint32_t j = 0; j < k; ++j) {
    const float w = c[j];
    const float* e = part.bases + uint64_t(j) * 3 * n + 3 * uint64_t(begin);
    for (uint32_t i = 0; i < len; ++i) block[i] += w * e[i];
  }
}

const float* MapOf(const Model& m, const Part& part, uint32_t frame) {
  if (part.alignment) return part.alignment + uint64_t(frame) * 12;
  return m.aligned ? m.alignment + uint64_t(frame) * 12 : nullptr;
}

// Frame space from aligned space: the 3x4 map, or none.
inline void Apply(const float* map, const float* q, float* x) {
  if (!map) { x[0] = q[0]; x[1] = q[1]; x[2] = q[2]; return; }
  x[0] = map[0] * q[0] + map[1] * q[1] + map[2] * q[2] + map[3];
  x[1] = map[4] * q[0] + map[5] * q[1] + map[6] * q[2] + map[7];
  x[2] = map[8] * q[0] + map[9] * q[1] + map[10] * q[2] + map[11];
}

// Reconstructs `part` at (1 - alpha) * frame0 + alpha * frame1 (frame1 is
// not read when alpha == 0); with `blend`, adds weight * position into out
// (which the caller zeroed), scaled by `scale`, otherwise stores positions.
// The map and the store share one pass over the block, as the single-frame
// path is the hot one.
void ReconstructPart(const Model& m, const Part& part, uint32_t frame0, uint32_t frame1,
                     float alpha, bool blend, float scale, float* out, size_t stride) {
  float block[3 * kBlock], second[3 * kBlock];
  const float* map0 = MapOf(m, part, frame0);
  const float* map1 = MapOf(m, part, frame1);
  for (uint32_t begin = 0; begin < part.vertex_count; begin += kBlock) {
    const uint32_t count = part.vertex_count - begin < kBlock ? part.vertex_count - begin : kBlock;
    PartBlock(part, frame0, begin, count, block);
    if (alpha != 0.0f) PartBlock(part, frame1, begin, count, second);
    for (uint32_t i = 0; i < count; ++i) {
      float x[3];
      Apply(map0, block + 3 * i, x);
      if (alpha != 0.0f) {
        float y[3];
        Apply(map1, second + 3 * i, y);
        for (int c = 0; c < 3; ++c) x[c] += alpha * (y[c] - x[c]);
      }
      const uint32_t v = part.vertices ? part.vertices[begin + i] : begin + i;
      float* p = out + uint64_t(v) * stride;
      if (blend) {
        const float w = (part.weights ? part.weights[begin + i] : 1.0f) * scale;
        p[0] += w * x[0]; p[1] += w * x[1]; p[2] += w * x[2];
      } else {
        p[0] = x[0]; p[1] = x[1]; p[2] = x[2];
      }
    }
  }
}

// One version 1 or 2 model (a whole file, or a version 3 window).
void ReconstructModel(const Model& m, uint32_t frame0, uint32_t frame1, float alpha, float* out, size_t stride) {
  const bool blend = !(m.part_count == 1 && m.parts[0].vertices == nullptr);
  if (blend)
    for (uint32_t v = 0; v < m.vertex_count; ++v) {
      float* p = out + uint64_t(v) * stride;
      p[0] = p[1] = p[2] = 0.0f;
    }
  for (uint32_t p = 0; p < m.part_count; ++p)
    ReconstructPart(m, m.parts[p], frame0, frame1, alpha, blend, 1.0f, out, stride);
}

}  // namespace

void ReconstructBetween(const Model& m, uint32_t frame0, uint32_t frame1, float alpha, float* out,
                        size_t stride) {
  uint32_t local0, local1;
  const Model& window0 = ModelOfFrame(m, frame0, &local0);
  const Model& window1 = ModelOfFrame(m, frame1, &local1);
  if (&window0 == &window1) return ReconstructModel(window0, local0, local1, alpha, out, stride);
  // Across a window boundary each window reconstructs its own frame:
  // out = (1 - alpha) x0 + alpha x1, without scratch (spec 5, version 3).
  ReconstructModel(window0, local0, local0, 0.0f, out, stride);
  const float keep = 1.0f - alpha;
  for (uint32_t v = 0; v < m.vertex_count; ++v) {
    float* p = out + uint64_t(v) * stride;
    p[0] *= keep; p[1] *= keep; p[2] *= keep;
  }
  for (uint32_t p = 0; p < window1.part_count; ++p)
    ReconstructPart(window1, window1.parts[p], local1, local1, 0.0f, true, alpha, out, stride);
}

void ReconstructFrame(const Model& m, uint32_t frame, float* out, size_t stride) {
  ReconstructBetween(m, frame, frame, 0.0f, out, stride);
}

}  // namespace mpca::dec
