// The target always holds: over generated families of every kind the
// encoder must handle (rigid pieces, skinned single meshes, travelling
// waves, a flag, a drape, a soft body, a noisy and a near-still mesh, clips
// of two and three frames), the default encoder writes a file whose KG
// error, measured here on the public decoder's output with an independent
// implementation of the metric, is at or below the target; and a target
// that cannot be met is reported as missed rather than written as met.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "codec/enc/encoder.h"
#include "corpus/families.h"
#include "corpus/generator.h"
#include "mpca/mpca.h"

namespace {

using namespace mpca;

// Every frame through the C API: what a user of the decoder gets.
std::vector<float> DecodeAll(const std::vector<uint8_t>& bytes, uint32_t* vertices, uint32_t* frames) {
  mpca_decoder* d = nullptr;
  EXPECT_EQ(mpca_decoder_create(bytes.data(), bytes.size(), nullptr, nullptr, &d), MPCA_OK);
  if (!d) return {};
  mpca_info info;
  EXPECT_EQ(mpca_decoder_info(d, &info), MPCA_OK);
  *vertices = info.vertex_count;
  *frames = info.frame_count;
  std::vector<float> out(size_t(info.vertex_count) * 3 * info.frame_count);
  for (uint32_t f = 0; f < info.frame_count; ++f)
    EXPECT_EQ(mpca_decoder_decode_frame(d, f, out.data() + size_t(f) * 3 * info.vertex_count, 3 * sizeof(float),
                                        3 * sizeof(float) * info.vertex_count),
              MPCA_OK);
  mpca_decoder_destroy(d);
  return out;
}

// KG error in percent (Karni & Gotsman 2004), written out here rather than
// taken from the library: 100 ||A - A~|| / ||A - E(A)||, E(A) each frame's
// centroid.
double KgPercent(const Animation& a, const std::vector<float>& decoded) {
  long double err = 0, spread = 0;
  const uint32_t n = a.vertex_count;
  for (uint32_t f = 0; f < a.frame_count; ++f) {
    const float* p = a.Frame(f);
    long double c[3] = {0, 0, 0};
    for (uint32_t v = 0; v < n; ++v)
      for (int i = 0; i < 3; ++i) c[i] += p[3 * v + uint32_t(i)];
    for (auto& x : c) x /= n;
    for (uint32_t v = 0; v < n; ++v)
      for (int i = 0; i < 3; ++i) {
        const size_t at = size_t(f) * 3 * n + 3 * v + size_t(i);
        const long double d = (long double)p[3 * v + uint32_t(i)] - decoded[at];
        err += d * d;
        spread += (p[3 * v + uint32_t(i)] - c[i]) * (p[3 * v + uint32_t(i)] - c[i]);
      }
  }
  return double(100 * std::sqrt(err / spread));
}

struct Case {
  std::string name;
  Animation animation;
};

std::vector<Case> Cases() {
  std::vector<Case> cases;
  for (corpus::Family f : corpus::AllFamilies())
    cases.push_back({corpus::FamilyName(f), corpus::GenerateFamily(f, {10, 36, 30.0})});
  // The shortest clips: two and three frames (alignment and PCA degenerate).
  cases.push_back({"waves-2-frames", corpus::GenerateFamily(corpus::Family::kWaves, {10, 2, 30.0})});
  cases.push_back({"biped-3-frames", corpus::GenerateFamily(corpus::Family::kBiped, {8, 3, 30.0})});
  cases.push_back({"creature", corpus::GenerateCreature({12, 8, 30, 30.0})});
  return cases;
}

class TargetHolds : public ::testing::TestWithParam<double> {};

TEST_P(TargetHolds, OnEveryGeneratedFamily) {
  const double target = GetParam();
  for (const Case& c : Cases()) {
    SCOPED_TRACE(c.name + " at " + std::to_string(target) + " %");
    EncodeOptions o;
    o.target_error = target;
    const EncodeResult r = Encode(c.animation, o);
    uint32_t n = 0, m = 0;
    const std::vector<float> decoded = DecodeAll(r.bytes, &n, &m);
    ASSERT_EQ(n, c.animation.vertex_count);
    ASSERT_EQ(m, c.animation.frame_count);
    const double kg = KgPercent(c.animation, decoded);
    EXPECT_TRUE(r.target_met);
    EXPECT_LE(kg, target * (1 + 1e-6)) << "the file misses the target it claims";
    // The report is the decoded truth, not an estimate.
    EXPECT_NEAR(r.error.kg_percent, kg, 1e-3 * target + 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, TargetHolds, ::testing::Values(2.0, 0.5, 0.1, 0.02));

// With K forced to one basis, a tight target on a rich motion cannot be met:
// the result says so (the tool then refuses to write it, tools_test).
TEST(TargetHolds, ForcedMissIsReportedAsMissed) {
  const Animation a = corpus::GenerateFamily(corpus::Family::kWaves, {12, 40, 30.0});
  EncodeOptions o;
  o.target_error = 0.05;
  o.bases = 1;
  o.method = Method::kPca;
  const EncodeResult r = Encode(a, o);
  uint32_t n = 0, m = 0;
  const double kg = KgPercent(a, DecodeAll(r.bytes, &n, &m));
  EXPECT_GT(kg, o.target_error);
  EXPECT_FALSE(r.target_met);
}

}  // namespace
