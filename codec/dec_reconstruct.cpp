// Frame reconstruction: per part, the seed paper's Equation 1 followed by
// the part's inverse alignment,
//   p_i = L_k (mean_i + sum_j c_kj e_ij) + t_k ,
// and the parts' blend at shared vertices, out_v = sum_p w_pv p_pv.
// A fractional time blends the positions of its two frames (not their
// coefficients, which would bend under the affine map).
#include <cstring>

#include "codec/dec_model.h"

namespace mpca::dec {
namespace {
// Vertices per block: the block's 3 * kBlock floats stay in L1 while every
// basis is added, and the scratch lives on the stack (no allocation).
constexpr uint32_t kBlock = 256;

struct FrameRef {
  uint32_t frame;
  const float* map;  // 3x4 row-major, or nullptr
};

// Positions of part vertices [begin, begin + count) at `ref` into block.
void PartBlock(const Part& part, FrameRef ref, uint32_t begin, uint32_t count, float* block) {
  const uint32_t n = part.vertex_count, k = part.component_count;
  const float* c = part.coefficients + uint64_t(ref.frame) * k;
  const uint32_t len = 3 * count;
  std::memcpy(block, part.mean + 3 * uint64_t(begin), len * sizeof(float));
  for (uint32_t j = 0; j < k; ++j) {
    const float w = c[j];
    const float* e = part.bases + uint64_t(j) * 3 * n + 3 * uint64_t(begin);
    for (uint32_t i = 0; i < len; ++i) block[i] += w * e[i];
  }
  if (const float* m = ref.map)
    for (uint32_t i = 0; i < count; ++i) {
      float* p = block + 3 * i;
      const float x = p[0], y = p[1], z = p[2];
      p[0] = m[0] * x + m[1] * y + m[2] * z + m[3];
      p[1] = m[4] * x + m[5] * y + m[6] * z + m[7];
      p[2] = m[8] * x + m[9] * y + m[10] * z + m[11];
    }
}

const float* MapOf(const Model& m, const Part& part, uint32_t frame) {
  if (part.alignment) return part.alignment + uint64_t(frame) * 12;
  return m.aligned ? m.alignment + uint64_t(frame) * 12 : nullptr;
}

// Reconstructs `part` at (1 - alpha) * frame0 + alpha * frame1 (frame1 is
// not read when alpha == 0); with `blend`, adds weight * position into out
// (which the caller zeroed), otherwise stores positions.
void ReconstructPart(const Model& m, const Part& part, uint32_t frame0, uint32_t frame1,
                     float alpha, bool blend, float* out, size_t stride) {
  float block[3 * kBlock], second[3 * kBlock];
  const FrameRef a{frame0, MapOf(m, part, frame0)}, b{frame1, MapOf(m, part, frame1)};
  for (uint32_t begin = 0; begin < part.vertex_count; begin += kBlock) {
    const uint32_t count = part.vertex_count - begin < kBlock ? part.vertex_count - begin : kBlock;
    PartBlock(part, a, begin, count, block);
    if (alpha != 0.0f) {
      PartBlock(part, b, begin, count, second);
      for (uint32_t i = 0; i < 3 * count; ++i) block[i] += alpha * (second[i] - block[i]);
    }
    for (uint32_t i = 0; i < count; ++i) {
      const float* q = block + 3 * i;
      const uint32_t v = part.vertices ? part.vertices[begin + i] : begin + i;
      float* p = out + uint64_t(v) * stride;
      if (blend) {
        const float w = part.weights ? part.weights[begin + i] : 1.0f;
        p[0] += w * q[0]; p[1] += w * q[1]; p[2] += w * q[2];
      } else {
        p[0] = q[0]; p[1] = q[1]; p[2] = q[2];
      }
    }
  }
}

}  // namespace

void ReconstructBetween(const Model& m, uint32_t frame0, uint32_t frame1, float alpha, float* out,
                        size_t stride) {
  const bool blend = !(m.part_count == 1 && m.parts[0].vertices == nullptr);
  if (blend)
    for (uint32_t v = 0; v < m.vertex_count; ++v) {
      float* p = out + uint64_t(v) * stride;
      p[0] = p[1] = p[2] = 0.0f;
    }
  for (uint32_t p = 0; p < m.part_count; ++p)
    ReconstructPart(m, m.parts[p], frame0, frame1, alpha, blend, out, stride);
}

void ReconstructFrame(const Model& m, uint32_t frame, float* out, size_t stride) {
  ReconstructBetween(m, frame, frame, 0.0f, out, stride);
}

}  // namespace mpca::dec
