// Frame reconstruction (the seed paper's Equation 1 followed by the inverse
// alignment): p_i = L_k (mean_i + sum_j c_kj e_ij) + t_k.
#include <cstring>

#include "codec/dec_model.h"

namespace mpca::dec {
namespace {
// Vertices per block: the block's 3 * kBlock floats stay in L1 while every
// basis is added, and the scratch lives on the stack (no allocation).
constexpr uint32_t kBlock = 256;
}  // namespace

void ReconstructFrame(const Model& m, uint32_t frame, float* out, size_t stride) {
  const uint32_t n = m.vertex_count, k = m.component_count;
  const float* c = m.coefficients + uint64_t(frame) * k;
  const float* a = m.aligned ? m.alignment + uint64_t(frame) * 12 : nullptr;
  float block[3 * kBlock];
  for (uint32_t begin = 0; begin < n; begin += kBlock) {
    const uint32_t count = n - begin < kBlock ? n - begin : kBlock;
    const uint32_t len = 3 * count;
    std::memcpy(block, m.mean + 3 * uint64_t(begin), len * sizeof(float));
    for (uint32_t j = 0; j < k; ++j) {
      const float w = c[j];
      const float* e = m.bases + uint64_t(j) * 3 * n + 3 * uint64_t(begin);
      for (uint32_t i = 0; i < len; ++i) block[i] += w * e[i];
    }
    for (uint32_t i = 0; i < count; ++i) {
      const float x = block[3 * i], y = block[3 * i + 1], z = block[3 * i + 2];
      float* p = out + (uint64_t(begin) + i) * stride;
      if (a) {
        p[0] = a[0] * x + a[1] * y + a[2] * z + a[3];
        p[1] = a[4] * x + a[5] * y + a[6] * z + a[7];
        p[2] = a[8] * x + a[9] * y + a[10] * z + a[11];
      } else {
        p[0] = x; p[1] = y; p[2] = z;
      }
    }
  }
}

}  // namespace mpca::dec
