// Encoder and decoder behaviour a user relies on: the error target holds
// after quantization, vertex order and triangles survive, frames decode
// independently.
#include <Eigen/SVD>
#include <cmath>
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <new>
#include <set>
#include <stdexcept>
#include <string>
#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include "codec/enc/decode_animation.h"
#include "codec/enc/enc_parallel.h"
#include "codec/enc/enc_pca.h"
#include "codec/enc/enc_target.h"
#include "codec/enc/enc_topology.h"
#include "codec/enc/encoder.h"
#include "corpus/families.h"
#include "corpus/generator.h"
#include "mpca/mpca.h"
#include "tests/test_support.h"

using namespace mpca;

namespace {
Animation Creature(uint32_t frames = 40) {
  corpus::CreatureOptions o;
  o.rings = 16;
  o.sides = 10;
  o.frames = frames;
  return corpus::GenerateCreature(o);
}
}  // namespace

class TargetSweep : public ::testing::TestWithParam<double> {};

TEST_P(TargetSweep, MeasuredErrorMeetsTheTarget) {
  Animation a = Creature();
  EncodeOptions o;
  o.target_error = GetParam();
  EncodeResult r = Encode(a, o);
  ASSERT_TRUE(r.target_met);
  Animation d = DecodeAnimation(r.bytes, "t");
  ErrorReport e = MeasureError(a, d.positions.data());
  EXPECT_LE(e.kg_percent, o.target_error);
  EXPECT_DOUBLE_EQ(e.kg_percent, r.error.kg_percent);  // the report is the decoded truth
  // The budget is used, not squandered: within a factor of the target.
  EXPECT_GT(e.kg_percent, 0.3 * o.target_error);
}
INSTANTIATE_TEST_SUITE_P(Targets, TargetSweep, ::testing::Values(2.0, 0.5, 0.1, 0.02));

// Error left unused is bytes spent for nothing: a file that lands between
// 90 % and 95 % of the target gets one more round aimed closer. This
// input's first round lands at 90.1 % of 0.1 % (just inside the band, so an
// encoder change that moves it below 90 % would make this pass without the
// rule; the unit test below has the rule alone); the second at 95.8 %, in
// a file 2 % smaller. That it reaches 95 % is this input's, not a promise.
TEST(Codec, AFileLandingBelow95PercentGetsAnotherRound) {
  const Animation a = corpus::GenerateFamily(corpus::Family::kSoftBody, {16, 40, 30});
  EncodeOptions o;
  o.target_error = 0.1;
  const EncodeResult r = Encode(a, o);
  ASSERT_TRUE(r.target_met);
  const double kg = MeasureError(a, DecodeAnimation(r.bytes, "soft body").positions.data()).kg_percent;
  EXPECT_LE(kg, o.target_error);
  EXPECT_GE(kg, 0.95 * o.target_error);
  EXPECT_GE(r.attempts, 2);
}

// The stopping rule itself (codec/enc/enc_target.h), on results made up
// for each case: only a file that met the target stops a refinement, below
// 90 % never; the first file between 90 % and 95 % gets one more round,
// unless the next round could not aim closer or the frames are large; that
// round is the last, whatever it gives.
TEST(Codec, LandingRuleGivesOneMoreRoundOnce) {
  auto result = [](bool met, double kg) {
    EncodeResult r;
    r.target_met = met;
    r.error.kg_percent = kg;
    return r;
  };
  // chickenCrossing's frames and a window of the large-character stand-in.
  const bool small = enc::SmallFrames(3030, 400), large = enc::SmallFrames(33802, 524);
  ASSERT_TRUE(small);
  ASSERT_FALSE(large);
  EXPECT_TRUE(enc::SmallFrames(1, uint32_t(enc::kSmallFramesCoordinates / 3)));
  EXPECT_FALSE(enc::SmallFrames(1, uint32_t(enc::kSmallFramesCoordinates / 3) + 1));
  EXPECT_EQ(EncodeOptions().one_copy_above, enc::kSmallFramesCoordinates);  // one bound for large frames
  {
    enc::LandingRule rule(small);
    EXPECT_FALSE(rule.Stop(result(false, 1.2), 1.0, true));  // missed
    EXPECT_FALSE(rule.Stop(result(true, 0.85), 1.0, true));  // met, far under
    EXPECT_TRUE(rule.Stop(result(true, 0.97), 1.0, true));   // met, close
  }
  {
    enc::LandingRule rule(small);
    EXPECT_FALSE(rule.Stop(result(true, 0.92), 1.0, true));  // in the band: one more round
    EXPECT_TRUE(rule.Stop(result(false, 1.01), 1.0, true));  // it missed: the earlier file stands
  }
  {
    enc::LandingRule rule(small);
    EXPECT_TRUE(rule.Stop(result(true, 0.92), 1.0, false));  // no closer round to give
  }
  {
    enc::LandingRule rule(large);
    EXPECT_FALSE(rule.Stop(result(true, 0.85), 1.0, true));  // large frames: the old rule
    EXPECT_TRUE(rule.Stop(result(true, 0.92), 1.0, true));
  }
}

TEST(Codec, SmallerTargetsCostMoreBytes) {
  Animation a = Creature();
  size_t previous = 0;
  for (double t : {2.0, 0.5, 0.1}) {
    EncodeOptions o;
    o.target_error = t;
    size_t bytes = Encode(a, o).bytes.size();
    EXPECT_GT(bytes, previous) << t;
    previous = bytes;
  }
}

TEST(Codec, VertexOrderAndTrianglesAreKept) {
  Animation a = Creature();
  EncodeResult r = Encode(a, {});
  Animation d = DecodeAnimation(r.bytes, "t");
  ASSERT_EQ(d.vertex_count, a.vertex_count);
  EXPECT_EQ(enc::CanonicalTriangles(d.triangles), enc::CanonicalTriangles(a.triangles));
  // Order: every decoded vertex is nearest to the input vertex of the same
  // index (a permutation would put it next to another one).
  for (uint32_t f = 0; f < a.frame_count; f += 7)
    EXPECT_EQ(test::VerticesNearerToAnother(a, d.Frame(f), f), 0u) << "frame " << f;
  // The check sees a swap of two neighbouring vertices.
  Animation swapped = d;
  for (int c = 0; c < 3; ++c) std::swap(swapped.Frame(0)[c], swapped.Frame(0)[3 + c]);
  EXPECT_EQ(test::VerticesNearerToAnother(a, swapped.Frame(0), 0), 2u);
  // The unused last vertex of the generator is kept too.
  EXPECT_LT(MeasureError(a, d.positions.data()).max_error_ratio, 0.05);
}

TEST(Codec, ShuffledVertexOrderIsKept) {
  // Edgebreaker reorders vertices: a shuffled input must still come back in
  // its own order.
  Animation a = Creature(10);
  std::vector<uint32_t> perm(a.vertex_count);
  for (uint32_t i = 0; i < a.vertex_count; ++i) perm[i] = (i * 7919u) % a.vertex_count;
  Animation s = a;
  for (uint32_t f = 0; f < a.frame_count; ++f)
    for (uint32_t i = 0; i < a.vertex_count; ++i)
      for (int c = 0; c < 3; ++c) s.Frame(f)[3 * perm[i] + uint32_t(c)] = a.Frame(f)[3 * i + uint32_t(c)];
  for (auto& v : s.triangles) v = perm[v];
  EncodeResult r = Encode(s, {});
  Animation d = DecodeAnimation(r.bytes, "t");
  EXPECT_EQ(enc::CanonicalTriangles(d.triangles), enc::CanonicalTriangles(s.triangles));
  EXPECT_LE(MeasureError(s, d.positions.data()).kg_percent, 0.5);
}

TEST(Codec, RandomAccessFrameEqualsSequentialDecode) {
  Animation a = Creature();
  EncodeResult r = Encode(a, {});
  Animation all = DecodeAnimation(r.bytes, "t");
  mpca_decoder* d = nullptr;
  ASSERT_EQ(mpca_decoder_create(r.bytes.data(), r.bytes.size(), nullptr, nullptr, &d), MPCA_OK);
  std::unique_ptr<mpca_decoder, void (*)(mpca_decoder*)> guard(d, mpca_decoder_destroy);
  // Strided output, frames out of order.
  std::vector<float> buffer(size_t(a.vertex_count) * 5, -1.0f);
  for (uint32_t f : {a.frame_count - 1, 0u, 17u, 3u}) {
    ASSERT_EQ(mpca_decoder_decode_frame(d, f, buffer.data(), 20, buffer.size() * 4), MPCA_OK);
    for (uint32_t i = 0; i < a.vertex_count; ++i) {
      for (int c = 0; c < 3; ++c) ASSERT_EQ(buffer[5 * i + uint32_t(c)], all.Frame(f)[3 * i + uint32_t(c)]);
      ASSERT_EQ(buffer[5 * i + 3], -1.0f);  // the stride gap is untouched
    }
  }
  EXPECT_EQ(mpca_decoder_decode_frame(d, a.frame_count, buffer.data(), 12, buffer.size() * 4), MPCA_ERROR_OUT_OF_RANGE);
  EXPECT_EQ(mpca_decoder_decode_frame(d, 0, buffer.data(), 12, 8), MPCA_ERROR_BUFFER_TOO_SMALL);
  EXPECT_EQ(mpca_decoder_decode_frame(d, 0, buffer.data(), 10, buffer.size() * 4), MPCA_ERROR_INVALID_ARGUMENT);
}

TEST(Codec, FixedBasisCountIsHonoured) {
  Animation a = Creature();
  EncodeOptions o;
  o.bases = 3;
  EncodeResult r = Encode(a, o);
  EXPECT_EQ(r.components, 3u);
  mpca_decoder* d = nullptr;
  ASSERT_EQ(mpca_decoder_create(r.bytes.data(), r.bytes.size(), nullptr, nullptr, &d), MPCA_OK);
  mpca_info info;
  mpca_decoder_info(d, &info);
  EXPECT_EQ(info.component_count, 3u);
  mpca_decoder_destroy(d);
}

TEST(Codec, AlignmentCanBeTurnedOff) {
  Animation a = Creature();
  EncodeOptions o;
  o.align = Alignment::kNone;
  EncodeResult r = Encode(a, o);
  EXPECT_FALSE(r.aligned);
  EXPECT_TRUE(r.target_met);
}

TEST(Codec, EdgeCasesEncode) {
  Animation a = Creature(1);  // one frame
  EncodeResult one = Encode(a, {});
  EXPECT_TRUE(one.target_met);
  EXPECT_EQ(DecodeAnimation(one.bytes, "t").frame_count, 1u);

  Animation still = Creature(5);  // every frame identical
  for (uint32_t f = 1; f < still.frame_count; ++f)
    std::copy(still.Frame(0), still.Frame(0) + 3 * still.vertex_count, still.Frame(f));
  EncodeResult s = Encode(still, {});
  EXPECT_TRUE(s.target_met);
  EXPECT_EQ(s.components, 0u);

  Animation cloud = Creature(5);  // no faces at all
  cloud.triangles.clear();
  EncodeResult c = Encode(cloud, {});
  EXPECT_TRUE(c.target_met);
  EXPECT_TRUE(DecodeAnimation(c.bytes, "t").triangles.empty());
}

TEST(Codec, InvalidInputIsRefusedWithItsReason) {
  Animation a = Creature(5);
  a.positions[3 * a.vertex_count + 4] = std::nanf("");
  try {
    Encode(a, {});
    FAIL() << "NaN accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 1, vertex 1"), std::string::npos) << e.what();
  }
  Animation b = Creature(5);
  b.triangles[0] = b.vertex_count;
  EXPECT_THROW(Encode(b, {}), Error);
}

TEST(GramPca, WideDataUsesTheSmallerSide) {
  Eigen::MatrixXd y = Eigen::MatrixXd::Random(9, 40);  // fewer coordinates than frames
  enc::GramPca pca = enc::ComputeGramPca(y);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(y);
  ASSERT_EQ(pca.rank, 9);
  for (int j = 0; j < 9; ++j) EXPECT_NEAR(std::sqrt(pca.energy(j)), svd.singularValues()(j), 1e-9);
  Eigen::MatrixXd u = enc::SpatialBases(y, pca, 9);
  EXPECT_LT((u * u.transpose() * y - y).norm(), 1e-9);  // a complete basis reconstructs Y
}

TEST(GramPca, MatchesTheSingularValuesOfTheData) {
  Eigen::MatrixXd y = Eigen::MatrixXd::Random(300, 12);
  enc::GramPca pca = enc::ComputeGramPca(y);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(y);
  for (int j = 0; j < 12; ++j) EXPECT_NEAR(std::sqrt(pca.energy(j)), svd.singularValues()(j), 1e-9);
  Eigen::MatrixXd u = enc::SpatialBases(y, pca, 5);
  EXPECT_LT((u.transpose() * u - Eigen::MatrixXd::Identity(5, 5)).norm(), 1e-9);
  EXPECT_NEAR(pca.Residual(5), svd.singularValues().tail(7).squaredNorm(), 1e-8);
}

// Counts every global operator new, to show that decoding a frame
// allocates nothing once the decoder is open.
static std::atomic<size_t> g_allocations{0};
void* operator new(size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new(size_t size, const std::nothrow_t&) noexcept {
  ++g_allocations;
  return std::malloc(size ? size : 1);
}
void* operator new[](size_t size, const std::nothrow_t&) noexcept {
  ++g_allocations;
  return std::malloc(size ? size : 1);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }

TEST(Decoder, DecodingAFrameAllocatesNothing) {
  Animation a = Creature();
  EncodeResult r = Encode(a, {});
  size_t hooked = 0;
  mpca_allocator hook{&hooked,
                      [](void* opaque, size_t size) { ++*static_cast<size_t*>(opaque); return std::malloc(size); },
                      [](void*, void* p) { std::free(p); }};
  mpca_decoder* d = nullptr;
  ASSERT_EQ(mpca_decoder_create(r.bytes.data(), r.bytes.size(), &hook, nullptr, &d), MPCA_OK);
  EXPECT_GT(hooked, 0u);  // the decoder's own tables came from the hook
  std::vector<float> out(size_t(a.vertex_count) * 3), normals(out.size());
  const size_t before_new = g_allocations.load(), before_hook = hooked;
  for (uint32_t f = 0; f < a.frame_count; ++f) {
    ASSERT_EQ(mpca_decoder_decode_frame(d, f, out.data(), 12, out.size() * 4), MPCA_OK);
    ASSERT_EQ(mpca_decoder_decode_time(d, (f + 0.5) / a.fps * (f + 1 < a.frame_count), out.data(),
                                       12, out.size() * 4),
              MPCA_OK);
    ASSERT_EQ(mpca_decoder_normals(d, out.data(), 12, out.size() * 4, normals.data(), 12,
                                   normals.size() * 4),
              MPCA_OK);
  }
  ASSERT_EQ(mpca_decoder_decode_frames(d, 0, 1, out.data(), 12, 0, out.size() * 4), MPCA_OK);
  EXPECT_EQ(g_allocations.load(), before_new);
  EXPECT_EQ(hooked, before_hook);
  mpca_decoder_destroy(d);
}

// The single pass refines its two alignments' plans side by side when
// their estimates are close: the file is the same for any thread count,
// on a clip where both plans are refined (two first rounds in progress).
TEST(Codec, SinglePassIsTheSameForAnyThreadCount) {
  const Animation a = corpus::GenerateFamily(corpus::Family::kBiped, {16, 40, 30.0});
  EncodeOptions o;
  o.method = Method::kPca;
  o.threads = 1;
  int first_rounds = 0;
  o.progress = [&](const std::string& s) { first_rounds += s.find("(attempt 1)") != std::string::npos; };
  const std::vector<uint8_t> one = Encode(a, o).bytes;
  ASSERT_EQ(first_rounds, 2) << "both plans refined";
  for (int threads : {2, 3}) {
    o.threads = threads;
    EXPECT_TRUE(Encode(a, o).bytes == one) << threads << " threads";
  }
}

// Where several candidates fail, the error a user sees is the same for any
// thread count: the failure of least index, the one a single thread stops
// at (workers that fail later indices first must not win the race).
TEST(Codec, ParallelForRethrowsTheFailureOfLeastIndex) {
  for (int threads : {1, 2, 4, 8})
    for (int repeat = 0; repeat < 20; ++repeat) {
      try {
        enc::ParallelFor(64, threads, [&](size_t i) {
          if (i % 7 == 3) throw std::runtime_error(std::to_string(i));
        });
        ADD_FAILURE() << "nothing thrown";
      } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "3") << threads << " threads";
      }
    }
}

#if defined(__linux__)
// The default encode runs its single pass at the least priority on a
// thread of its own: the caller's thread (a game engine's, an editor's)
// keeps its priority.
TEST(Codec, DefaultEncodeLeavesTheCallersPriority) {
  const id_t self = id_t(syscall(SYS_gettid));
  const int before = getpriority(PRIO_PROCESS, self);
  EncodeOptions o;
  o.threads = 2;
  // The single pass's refinement rounds ("K=") run lowered (nice 10, or
  // the caller's if already lower), the motion side's ("parts") at the
  // caller's priority.
  std::mutex seen;
  std::set<int> single, motion;
  o.progress = [&](const std::string& s) {
    const int nice = getpriority(PRIO_PROCESS, id_t(syscall(SYS_gettid)));
    std::lock_guard<std::mutex> lock(seen);
    if (s.find("quantizing K=") != std::string::npos) single.insert(nice);
    if (s.find("parts (attempt") != std::string::npos) motion.insert(nice);
  };
  for (int repeat = 0; repeat < 3; ++repeat) {
    ASSERT_TRUE(Encode(test::MediumCreature(), o).target_met);
    EXPECT_EQ(getpriority(PRIO_PROCESS, self), before);
  }
  EXPECT_EQ(single, std::set<int>{std::max(before, 10)});
  EXPECT_EQ(motion, std::set<int>{before});
}
#endif

// Threads only share out independent candidates: the bytes are the same
// for any thread count (a batch scheduler may run the tool anywhere).
TEST(Codec, OutputIsTheSameForAnyThreadCount) {
  const Animation a = test::MediumCreature();
  EncodeOptions o;
  o.threads = 1;
  const std::vector<uint8_t> one = Encode(a, o).bytes;
  for (int threads : {2, 3, 8}) {
    o.threads = threads;
    EXPECT_TRUE(Encode(a, o).bytes == one) << threads << " threads";
  }
}
