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

// GCC would otherwise vectorize the loop over bases (constant stride
// kBasisLanes, after unrolling the lanes) with shuffles, at half the speed
// of summing the unrolled lanes as vectors (measured, BM_DecodeFrame).
#if defined(__GNUC__) && !defined(__clang__)
#define MPCA_SUM_LANES_AS_VECTORS __attribute__((optimize("no-tree-loop-vectorize")))
#else
#define MPCA_SUM_LANES_AS_VECTORS
#endif

// Mean plus weighted bases of part vertices [begin, begin + count) at
// `frame`, in aligned space, into block.
MPCA_SUM_LANES_AS_VECTORS void PartBlock(const Part& part, uint32_t frame, uint32_t begin, uint32_t count, float* __restrict block) {
  const uint32_t n = part.vertex_count, k = part.component_count;
  const float* c = part.coefficients + uint64_t(frame) * k;
  const uint32_t len = 3 * count;
  const float* mean = part.mean + 3 * uint64_t(begin);
  if (k == 0) {
    std::memcpy(block, mean, len * sizeof(float));
    return;
  }
  // A chunk of kBasisLanes coordinates is summed over every basis in
  // registers, reading the chunk's bases in memory order (BasisIndex). Each
  // sum still runs mean + c0 e0 + c1 e1 + ... in increasing j, spec section
  // 5's order. Blocks start on a chunk (3 * kBlock is a multiple of it).
  static_assert(3 * kBlock % kBasisLanes == 0, "blocks must start on a basis chunk");
  constexpr uint32_t kLanes = kBasisLanes;
  const uint64_t first = 3 * uint64_t(begin);
  uint32_t i = 0;
  // Two chunks at a time: eight independent sums of four lanes hide the
  // latency of the adds, which four alone do not (measured, BM_DecodeFrame).
  for (; i + 2 * kLanes <= len; i += 2 * kLanes) {
    const float* e = part.bases + BasisIndex(n, k, 0, first + i);
    const float* f = e + uint64_t(kLanes) * k;  // the next chunk's bases
    float sum[2 * kLanes];
#pragma GCC unroll 32
    for (uint32_t t = 0; t < 2 * kLanes; ++t) sum[t] = mean[i + t];
    for (uint32_t j = 0; j < k; ++j, e += kLanes, f += kLanes) {
      const float w = c[j];
#pragma GCC unroll 16
      for (uint32_t t = 0; t < kLanes; ++t) sum[t] += w * e[t];
#pragma GCC unroll 16
      for (uint32_t t = 0; t < kLanes; ++t) sum[kLanes + t] += w * f[t];
    }
#pragma GCC unroll 32
    for (uint32_t t = 0; t < 2 * kLanes; ++t) block[i + t] = sum[t];
  }
  for (; i + kLanes <= len; i += kLanes) {
    const float* e = part.bases + BasisIndex(n, k, 0, first + i);
    float sum[kLanes];
    for (uint32_t t = 0; t < kLanes; ++t) sum[t] = mean[i + t];
    for (uint32_t j = 0; j < k; ++j, e += kLanes) {
      const float w = c[j];
      for (uint32_t t = 0; t < kLanes; ++t) sum[t] += w * e[t];
    }
    for (uint32_t t = 0; t < kLanes; ++t) block[i + t] = sum[t];
  }
  if (i < len) {  // the part's last, shorter chunk: r coordinates per basis
    const uint32_t r = len - i;
    const float* e = part.bases + BasisIndex(n, k, 0, first + i);
    for (uint32_t t = 0; t < r; ++t) {
      float sum = mean[i + t];
      for (uint32_t j = 0; j < k; ++j) sum += c[j] * e[uint64_t(j) * r + t];
      block[i + t] = sum;
    }
  }
}

const float* MapOf(const Model& m, const Part& part, uint32_t frame) {
  if (part.alignment) return part.alignment + uint64_t(frame) * 12;
  return m.aligned ? m.alignment + uint64_t(frame) * 12 : nullptr;
}

// Frame space from aligned space, in place over a block of `count`
// vertices: x = A q + t. A loop of its own (not fused with the scatter
// below) so that the compiler vectorizes it; the sums keep the order of
// spec section 5, so the result is the same bits as one vertex at a time.
void ApplyBlock(const float* __restrict map, float* __restrict block, uint32_t count) {
  const float a0 = map[0], a1 = map[1], a2 = map[2], t0 = map[3];
  const float a4 = map[4], a5 = map[5], a6 = map[6], t1 = map[7];
  const float a8 = map[8], a9 = map[9], a10 = map[10], t2 = map[11];
  for (uint32_t i = 0; i < count; ++i) {
    const float q0 = block[3 * i], q1 = block[3 * i + 1], q2 = block[3 * i + 2];
    block[3 * i] = a0 * q0 + a1 * q1 + a2 * q2 + t0;
    block[3 * i + 1] = a4 * q0 + a5 * q1 + a6 * q2 + t1;
    block[3 * i + 2] = a8 * q0 + a9 * q1 + a10 * q2 + t2;
  }
}

// How a part's positions reach the output.
enum class Write {
  kStore,       // the part covers every vertex alone: positions are stored
  kBlend,       // out_v = sum_p w_pv p_pv: a vertex's first part stores 0 + w p, later ones add
  kAccumulate,  // adds scale * w p into whatever out holds (the second window of a boundary blend)
};

// A block of part vertices into the output by the part's write plan
// (Part::write): copies for runs, 0 + w x for a vertex's first part, adds
// for the later ones.
void BlendBlock(const Part& part, uint32_t begin, uint32_t count, const float* block, float* out, size_t stride) {
  const uint32_t* vertices = part.vertices + begin;
  const float* weights = part.weights + begin;
  const uint32_t* write = part.write + begin;
  for (uint32_t i = 0; i < count;) {
    const float* x = block + 3 * i;
    float* p = out + uint64_t(vertices[i]) * stride;
    if (write[i] > 1) {
      // A run of copies, cut at the block's end. 0 + x, not x: the sum as
      // if the output had been zeroed, so a -0 still comes out +0.
      const uint32_t run = write[i] - 1 < count - i ? write[i] - 1 : count - i;
      if (stride == 3) {
        for (uint32_t t = 0; t < 3 * run; ++t) p[t] = 0.0f + x[t];
      } else {
        for (uint32_t r = 0; r < run; ++r, p += stride)
          p[0] = 0.0f + x[3 * r], p[1] = 0.0f + x[3 * r + 1], p[2] = 0.0f + x[3 * r + 2];
      }
      i += run;
      continue;
    }
    const float w = weights[i];
    if (write[i]) {
      p[0] = 0.0f + w * x[0]; p[1] = 0.0f + w * x[1]; p[2] = 0.0f + w * x[2];
    } else {
      p[0] += w * x[0]; p[1] += w * x[1]; p[2] += w * x[2];
    }
    ++i;
  }
}

// Adds scale * w x for a block of part vertices into whatever out holds
// (a part without a table: every vertex in order, weight 1).
void AccumulateBlock(const Part& part, uint32_t begin, uint32_t count, const float* block, float scale, float* out,
                     size_t stride) {
  for (uint32_t i = 0; i < count; ++i) {
    const float* x = block + 3 * i;
    const uint32_t v = part.vertices ? part.vertices[begin + i] : begin + i;
    float* p = out + uint64_t(v) * stride;
    const float w = (part.weights ? part.weights[begin + i] : 1.0f) * scale;
    p[0] += w * x[0]; p[1] += w * x[1]; p[2] += w * x[2];
  }
}

// Reconstructs `part` at (1 - alpha) * frame0 + alpha * frame1 (frame1 is
// not read when alpha == 0) into out, as `mode` says.
void ReconstructPart(const Model& m, const Part& part, uint32_t frame0, uint32_t frame1,
                     float alpha, Write mode, float scale, float* out, size_t stride) {
  float block[3 * kBlock], second[3 * kBlock];
  const float* map0 = MapOf(m, part, frame0);
  const float* map1 = MapOf(m, part, frame1);
  for (uint32_t begin = 0; begin < part.vertex_count; begin += kBlock) {
    const uint32_t count = part.vertex_count - begin < kBlock ? part.vertex_count - begin : kBlock;
    PartBlock(part, frame0, begin, count, block);
    if (map0) ApplyBlock(map0, block, count);
    if (alpha != 0.0f) {
      PartBlock(part, frame1, begin, count, second);
      if (map1) ApplyBlock(map1, second, count);
      for (uint32_t i = 0; i < 3 * count; ++i) block[i] += alpha * (second[i] - block[i]);
    }
    if (mode == Write::kStore) {
      if (stride == 3) {  // packed output: the block is the output
        std::memcpy(out + 3 * uint64_t(begin), block, 3 * count * sizeof(float));
        continue;
      }
      for (uint32_t i = 0; i < count; ++i) {
        float* p = out + uint64_t(begin + i) * stride;
        p[0] = block[3 * i]; p[1] = block[3 * i + 1]; p[2] = block[3 * i + 2];
      }
    } else if (mode == Write::kBlend) {
      // Packed output as its own call, so the compiler can specialise the
      // stride (least of 8 runs: sequence 3.36 ms with it, 3.50 without).
      if (stride == 3) BlendBlock(part, begin, count, block, out, 3);
      else BlendBlock(part, begin, count, block, out, stride);
    } else {
      AccumulateBlock(part, begin, count, block, scale, out, stride);
    }
  }
}

// One version 1 or 2 model (a whole file, or a version 3 window). Every
// vertex is in some part (the part table is refused otherwise), so the
// blend writes every output vertex.
void ReconstructModel(const Model& m, uint32_t frame0, uint32_t frame1, float alpha, float* out, size_t stride) {
  const Write mode = m.part_count == 1 && m.parts[0].vertices == nullptr ? Write::kStore : Write::kBlend;
  for (uint32_t p = 0; p < m.part_count; ++p)
    ReconstructPart(m, m.parts[p], frame0, frame1, alpha, mode, 1.0f, out, stride);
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
    ReconstructPart(window1, window1.parts[p], local1, local1, 0.0f, Write::kAccumulate, alpha, out, stride);
}

void ReconstructFrame(const Model& m, uint32_t frame, float* out, size_t stride) {
  ReconstructBetween(m, frame, frame, 0.0f, out, stride);
}

}  // namespace mpca::dec
