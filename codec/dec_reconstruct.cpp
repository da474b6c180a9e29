// Frame reconstruction: per part, the seed paper's Equation 1 followed by
// the part's inverse alignment,
//   p_i = L_k (mean_i + sum_j c_kj e_ij) + t_k ,
// and the parts' blend at shared vertices, out_v = sum_p w_pv p_pv.
#include <cstring>

#include "codec/dec_model.h"

namespace mpca::dec {
namespace {
// Vertices per block: the block's 3 * kBlock floats stay in L1 while every
// basis is added, and the scratch lives on the stack (no allocation).
constexpr uint32_t kBlock = 256;

// Reconstructs `part`; with `blend`, adds weight * position into out
// (which the caller zeroed), otherwise stores positions.
void ReconstructPart(const Part& part, const float* map, uint32_t frame, bool blend, float* out,
                     size_t stride) {
  const uint32_t n = part.vertex_count, k = part.component_count;
  const float* c = part.coefficients + uint64_t(frame) * k;
  float block[3 * kBlock];
  for (uint32_t begin = 0; begin < n; begin += kBlock) {
    const uint32_t count = n - begin < kBlock ? n - begin : kBlock;
    const uint32_t len = 3 * count;
    std::memcpy(block, part.mean + 3 * uint64_t(begin), len * sizeof(float));
    for (uint32_t j = 0; j < k; ++j) {
      const float w = c[j];
      const float* e = part.bases + uint64_t(j) * 3 * n + 3 * uint64_t(begin);
      for (uint32_t i = 0; i < len; ++i) block[i] += w * e[i];
    }
    for (uint32_t i = 0; i < count; ++i) {
      float x = block[3 * i], y = block[3 * i + 1], z = block[3 * i + 2];
      if (map) {
        const float px = map[0] * x + map[1] * y + map[2] * z + map[3];
        const float py = map[4] * x + map[5] * y + map[6] * z + map[7];
        const float pz = map[8] * x + map[9] * y + map[10] * z + map[11];
        x = px; y = py; z = pz;
      }
      const uint32_t v = part.vertices ? part.vertices[begin + i] : begin + i;
      float* p = out + uint64_t(v) * stride;
      if (blend) {
        const float w = part.weights ? part.weights[begin + i] : 1.0f;
        p[0] += w * x; p[1] += w * y; p[2] += w * z;
      } else {
        p[0] = x; p[1] = y; p[2] = z;
      }
    }
  }
}

}  // namespace

void ReconstructFrame(const Model& m, uint32_t frame, float* out, size_t stride) {
  const float* global = m.aligned ? m.alignment + uint64_t(frame) * 12 : nullptr;
  const bool blend = !(m.part_count == 1 && m.parts[0].vertices == nullptr);
  if (blend)
    for (uint32_t v = 0; v < m.vertex_count; ++v) {
      float* p = out + uint64_t(v) * stride;
      p[0] = p[1] = p[2] = 0.0f;
    }
  for (uint32_t p = 0; p < m.part_count; ++p) {
    const Part& part = m.parts[p];
    const float* map = part.alignment ? part.alignment + uint64_t(frame) * 12 : global;
    ReconstructPart(part, map, frame, blend, out, stride);
  }
}

}  // namespace mpca::dec
