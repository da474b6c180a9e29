// The decoder's frame kernel against spec section 5 written out plainly,
// one vertex at a time: per part q = mean + c_0 e_0 + c_1 e_1 + ... (j
// increasing), x = A q + t, and out_v = the sum over parts, in part order,
// of w_pv x_pv starting from zero (a lone part of every vertex stores x).
// The kernel blocks vertices, sums two basis chunks at once, copies runs of
// unshared vertices and skips zeroing the output (dec::Part::write): none
// of that may change a bit, so the comparison is exact (and this file is
// built without FMA contraction, as the decoder is).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <vector>

#include "codec/dec/dec_memory.h"
#include "codec/dec/dec_model.h"
#include "codec/enc/encoder.h"
#include "io/file_util.h"
#include "test_support.h"

namespace mpca {
namespace {

namespace fs = std::filesystem;

// Part `part` of model `m` (a version 1 or 2 model, or a window) at
// `frame`: x for each part vertex, in the part's order.
std::vector<float> PartPositions(const dec::Model& m, const dec::Part& part, uint32_t frame) {
  const uint32_t n = part.vertex_count, k = part.component_count;
  const float* map = part.alignment ? part.alignment + uint64_t(frame) * 12
                                    : (m.aligned ? m.alignment + uint64_t(frame) * 12 : nullptr);
  std::vector<float> x(3 * size_t(n));
  for (uint32_t i = 0; i < n; ++i) {
    float q[3];
    for (uint32_t c = 0; c < 3; ++c) {
      q[c] = part.mean[3 * i + c];
      for (uint32_t j = 0; j < k; ++j)
        q[c] += part.coefficients[uint64_t(frame) * k + j] * part.bases[dec::BasisIndex(n, k, j, 3 * uint64_t(i) + c)];
    }
    for (uint32_t r = 0; r < 3; ++r)
      x[3 * i + r] = map ? map[4 * r] * q[0] + map[4 * r + 1] * q[1] + map[4 * r + 2] * q[2] + map[4 * r + 3] : q[r];
  }
  return x;
}

// (1 - alpha) frame0 + alpha frame1 of one model, as section 5 defines it.
std::vector<float> Reference(const dec::Model& m, uint32_t frame0, uint32_t frame1, float alpha) {
  std::vector<float> out(3 * size_t(m.vertex_count), 0.0f);
  for (uint32_t p = 0; p < m.part_count; ++p) {
    const dec::Part& part = m.parts[p];
    std::vector<float> x = PartPositions(m, part, frame0);
    if (alpha != 0.0f) {
      const std::vector<float> y = PartPositions(m, part, frame1);
      for (size_t i = 0; i < x.size(); ++i) x[i] += alpha * (y[i] - x[i]);
    }
    for (uint32_t i = 0; i < part.vertex_count; ++i) {
      const uint32_t v = part.vertices ? part.vertices[i] : i;
      for (uint32_t c = 0; c < 3; ++c) {
        float& o = out[3 * size_t(v) + c];
        if (!part.vertices && m.part_count == 1) o = x[3 * i + c];
        else o += part.weights[i] * x[3 * i + c];
      }
    }
  }
  return out;
}

// Section 5, version 3: across a window boundary each window reconstructs
// its own frame, out = (1 - alpha) x0 + sum over window 1's parts of
// (alpha w) x1.
std::vector<float> ReferenceAcross(const dec::Model& w0, uint32_t f0, const dec::Model& w1, uint32_t f1, float alpha) {
  std::vector<float> out = Reference(w0, f0, f0, 0.0f);
  for (float& o : out) o *= 1.0f - alpha;
  for (uint32_t p = 0; p < w1.part_count; ++p) {
    const dec::Part& part = w1.parts[p];
    const std::vector<float> x = PartPositions(w1, part, f1);
    for (uint32_t i = 0; i < part.vertex_count; ++i) {
      const uint32_t v = part.vertices ? part.vertices[i] : i;
      const float w = (part.weights ? part.weights[i] : 1.0f) * alpha;
      for (uint32_t c = 0; c < 3; ++c) out[3 * size_t(v) + c] += w * x[3 * i + c];
    }
  }
  return out;
}

struct Opened {
  dec::Memory memory{nullptr, uint64_t(1) << 32};
  dec::Model model;
  explicit Opened(const std::vector<uint8_t>& bytes) {
    EXPECT_EQ(dec::OpenModel(bytes.data(), bytes.size(), {}, memory, &model), MPCA_OK);
  }
  ~Opened() { dec::FreeModel(memory, &model); }
};

// Every frame and some fractional times through the kernel, packed and
// strided (5 floats a vertex), against the reference.
void ExpectKernelMatchesReference(const std::vector<uint8_t>& bytes) {
  Opened file(bytes);
  const dec::Model& m = file.model;
  ASSERT_GT(m.vertex_count, 0u);
  const size_t n = m.vertex_count;
  std::vector<float> packed(3 * n), strided(5 * n);
  for (uint32_t f = 0; f < m.frame_count; ++f) {
    const uint32_t g = std::min(f + 1, m.frame_count - 1);
    for (float alpha : {0.0f, 0.375f}) {
      SCOPED_TRACE(testing::Message() << "frame " << f << " + " << alpha);
      uint32_t local0, local1;
      const dec::Model& w0 = dec::ModelOfFrame(m, f, &local0);
      const dec::Model& w1 = dec::ModelOfFrame(m, g, &local1);
      const std::vector<float> want = &w0 == &w1 ? Reference(w0, local0, local1, alpha)
                                                 : ReferenceAcross(w0, local0, w1, local1, alpha);
      std::fill(strided.begin(), strided.end(), -7.0f);
      dec::ReconstructBetween(m, f, g, alpha, packed.data(), 3);
      dec::ReconstructBetween(m, f, g, alpha, strided.data(), 5);
      // Bits, not ==: a +0 for a -0 is a different output.
      for (size_t v = 0; v < n; ++v) {
        ASSERT_EQ(std::memcmp(&packed[3 * v], &want[3 * v], 12), 0) << "vertex " << v;
        ASSERT_EQ(std::memcmp(&strided[5 * v], &want[3 * v], 12), 0) << "vertex " << v << ", strided";
        ASSERT_EQ(strided[5 * v + 3], -7.0f) << "the stride's gap is written";
        ASSERT_EQ(strided[5 * v + 4], -7.0f) << "the stride's gap is written";
      }
    }
  }
}

// Parts whose vertex ids jump inside a block (a shuffled input): the copy
// runs must end at every jump.
TEST(Reconstruction, ShuffledPartsMatchTheSpecsSums) {
  Animation a = test::MediumCreature();
  std::vector<uint32_t> perm(a.vertex_count);
  for (uint32_t i = 0; i < a.vertex_count; ++i) perm[i] = (i * 7919u) % a.vertex_count;
  Animation s = a;
  for (uint32_t f = 0; f < a.frame_count; ++f)
    for (uint32_t i = 0; i < a.vertex_count; ++i)
      for (uint32_t c = 0; c < 3; ++c) s.Frame(f)[3 * perm[i] + c] = a.Frame(f)[3 * i + c];
  for (auto& v : s.triangles) v = perm[v];
  const EncodeResult r = Encode(s, {});
  Opened file(r.bytes);
  ASSERT_GT(file.model.part_count, 1u) << "the test needs a file of several parts";
  ExpectKernelMatchesReference(r.bytes);
}

// The released files: shared, blended vertices (waves-parts), parts in
// time windows and the boundary blend between them, one part alone.
TEST(Reconstruction, ReleasedFilesMatchTheSpecsSums) {
  const fs::path dir = fs::path(MPCA_SOURCE_DIR) / "corpus/conformance";
  int checked = 0;
  for (const char* name : {"waves-parts-v4.0.mpca", "creature-medium-windows-v3.0.mpca", "creature-medium-v2.0.mpca",
                           "creature-v1.0.mpca", "flag-v4.0.mpca"}) {
    SCOPED_TRACE(name);
    ExpectKernelMatchesReference(io::ReadFileBytes((dir / name).string()));
    ++checked;
  }
  EXPECT_EQ(checked, 5);
}

}  // namespace
}  // namespace mpca
