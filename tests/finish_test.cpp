// The final write (codec/enc/enc_finish.h): candidates are ranked at the
// fast zstd level and only the kept one is written at the user's level.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "codec/enc/enc_clip_grams.h"
#include "codec/enc/enc_finish.h"
#include "codec/enc/encoder.h"
#include "corpus/families.h"
#include "io/input.h"
#include "test_support.h"

namespace mpca {
namespace {

EncodeResult EncodeAtLevel(const Animation& a, EncodeOptions o, int level) {
  o.zstd_level = level;
  return Encode(a, o);
}

// A slower zstd level never makes a larger file, and changes no frame: a
// user who asks for more compression gets at least as small a file. Before
// the final write kept width-8 arrays whose tables later arrays reuse, the
// slow level could swap such an array for zstd and cost the later ones
// their reused tables: chickenCrossing's default file at level 16 was 112
// bytes larger than at level 3.
TEST(FinalWrite, SlowerLevelIsNeverLarger) {
  std::vector<std::pair<std::string, Animation>> inputs;
  for (corpus::Family f : {corpus::Family::kBiped, corpus::Family::kSeamedBiped, corpus::Family::kCrossing,
                           corpus::Family::kFlag})
    inputs.push_back({corpus::FamilyName(f), corpus::GenerateFamily(f, {16, 40, 30.0})});
  if (!test::SharedCorpus().empty())
    inputs.push_back({"chickenCrossing",
                      io::ReadAnimation(test::SharedCorpus() + "/chickenCrossing/chickenCrossing.pc2", {})});
  else
    std::printf("[ skipped ] chickenCrossing: the shared corpus is absent\n");
  int smaller = 0;  // the slow level really ran: some file is smaller for it
  for (const auto& [name, a] : inputs) {
    for (int variant = 0; variant < 3; ++variant) {
      EncodeOptions o;
      o.method = variant == 1 ? Method::kPca : Method::kMotion;
      o.table_references = variant != 2;  // without them, no width-8 array is kept for its tables
      const EncodeResult fast = EncodeAtLevel(a, o, 3), slow = EncodeAtLevel(a, o, 16);
      ASSERT_TRUE(fast.target_met && slow.target_met) << name;
      EXPECT_LE(slow.bytes.size(), fast.bytes.size()) << name << " variant " << variant;
      smaller += slow.bytes.size() < fast.bytes.size();
      test::ExpectSameFrames(slow.bytes, fast.bytes);
    }
  }
  EXPECT_GT(smaller, 0);
}

// The default encode keeps the better of its two sides' files, each side
// written as it would be alone (EncodeMotion, EncodePca): the same bytes as
// the smaller, or (when their fast-level files were close and both were
// written at the final level) no larger than either.
TEST(FinalWrite, DefaultKeepsTheSmallerSide) {
  int parts_won = 0, single_won = 0;
  std::vector<std::pair<std::string, Animation>> inputs = {{"medium creature", test::MediumCreature()}};
  for (corpus::Family f : {corpus::Family::kWaves, corpus::Family::kNoisyStill})
    inputs.push_back({corpus::FamilyName(f), corpus::GenerateFamily(f, {16, 40, 30.0})});
  for (const auto& [name, a] : inputs) {
    EncodeOptions o;
    const EncodeResult both = Encode(a, o), motion = EncodeMotion(a, o), single = EncodePca(a, o);
    o.threads = 1;  // the sides one after the other: the same file
    EXPECT_TRUE(Encode(a, o).bytes == both.bytes) << name;
    ASSERT_TRUE(both.target_met && motion.target_met && single.target_met) << name;
    const std::vector<uint8_t>& smaller = motion.bytes.size() < single.bytes.size() ? motion.bytes : single.bytes;
    EXPECT_LE(both.bytes.size(), smaller.size()) << name;
    EXPECT_TRUE(both.bytes == motion.bytes || both.bytes == single.bytes || both.bytes.size() < smaller.size())
        << name;
    (both.method == Method::kMotion ? parts_won : single_won) += 1;
  }
  // Both outcomes occur, or the test would not see the comparison.
  EXPECT_GT(parts_won, 0);
  EXPECT_GT(single_won, 0);
}

}  // namespace
}  // namespace mpca

namespace mpca {
namespace {

// The single pass with its alignment chosen keeps the better of the two
// files each alignment makes alone, on a clip where both plans are refined
// (two first rounds): the parallel refinement picks, it does not mix.
TEST(FinalWrite, SinglePassKeepsTheBetterAlignment) {
  const Animation a = corpus::GenerateFamily(corpus::Family::kBiped, {16, 40, 30.0});
  EncodeOptions o;
  o.method = Method::kPca;
  int first_rounds = 0;
  o.progress = [&](const std::string& s) { first_rounds += s.find("(attempt 1)") != std::string::npos; };
  const EncodeResult chosen = Encode(a, o);
  ASSERT_EQ(first_rounds, 2) << "both plans refined";
  o.progress = nullptr;
  o.align = Alignment::kNone;
  const EncodeResult none = Encode(a, o);
  o.align = Alignment::kAffine;
  const EncodeResult affine = Encode(a, o);
  ASSERT_TRUE(chosen.target_met && none.target_met && affine.target_met);
  EXPECT_TRUE(chosen.bytes == none.bytes || chosen.bytes == affine.bytes);
  EXPECT_EQ(chosen.bytes.size(), std::min(none.bytes.size(), affine.bytes.size()));
}

}  // namespace
}  // namespace mpca

namespace mpca {
namespace {

// FinishBest's own rules, on real candidates whose fast-level sizes are
// disguised: a candidate within kFinishMargin of the best is written at
// the final level too and wins if its final file is smaller; one outside
// it is not written again; one that missed the target never beats one that
// met, however small.
TEST(FinalWrite, FinishBestRanksAtTheFastLevelAndWritesTheCloseOnesAgain) {
  EncodeOptions o;
  o.method = Method::kPca;
  // (A candidate's contents point at its animation's triangles: both live
  // through the test, as through an encode.)
  const Animation waves = corpus::GenerateFamily(corpus::Family::kWaves, {12, 20, 30.0});
  const Animation biped = corpus::GenerateFamily(corpus::Family::kBiped, {12, 20, 30.0});
  const enc::Unfinished small = EncodePcaCandidates(waves, o, nullptr).at(0);
  const enc::Unfinished large = EncodePcaCandidates(biped, o, nullptr).at(0);
  const std::vector<uint8_t> small_file = enc::FinishBest({small}, o).bytes;
  const std::vector<uint8_t> large_file = enc::FinishBest({large}, o).bytes;
  ASSERT_LT(small_file.size(), large_file.size());
  ASSERT_LE(large_file.size(), large.result.bytes.size());  // the final level is never larger

  // Padded at the fast level to 1.05x the large one's: within the margin,
  // so written again, and its final file is the smaller.
  enc::Unfinished disguised = small;
  disguised.result.bytes.resize(size_t(1.05 * double(large.result.bytes.size())), 0);
  EXPECT_TRUE(enc::FinishBest({large, disguised}, o).bytes == small_file);
  EXPECT_TRUE(enc::FinishBest({disguised, large}, o).bytes == small_file);
  // At 1.2x it is outside the margin: the large one is kept, unwritten again.
  disguised.result.bytes.resize(size_t(1.2 * double(large.result.bytes.size())), 0);
  EXPECT_TRUE(enc::FinishBest({large, disguised}, o).bytes == large_file);
  EXPECT_TRUE(enc::FinishBest({disguised, large}, o).bytes == large_file);

  enc::Unfinished missed = small;
  missed.result.target_met = false;
  EXPECT_TRUE(enc::FinishBest({missed, large}, o).bytes == large_file);
  // At the fast level itself nothing is written again: the bytes stand.
  o.zstd_level = 3;
  EXPECT_TRUE(enc::FinishBest({large, small}, o).bytes == small.result.bytes);
}

}  // namespace
}  // namespace mpca
