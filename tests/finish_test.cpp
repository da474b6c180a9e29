// The final write (codec/enc/enc_finish.h): candidates are ranked at the
// fast zstd level and only the kept one is written at the user's level.
#include <gtest/gtest.h>

#include <string>
#include <vector>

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
  for (const auto& [name, a] : inputs) {
    for (Method method : {Method::kMotion, Method::kPca}) {
      EncodeOptions o;
      o.method = method;
      const EncodeResult fast = EncodeAtLevel(a, o, 3), slow = EncodeAtLevel(a, o, 16);
      ASSERT_TRUE(fast.target_met && slow.target_met) << name;
      EXPECT_LE(slow.bytes.size(), fast.bytes.size()) << name << (method == Method::kPca ? " pca" : " motion");
      test::ExpectSameFrames(slow.bytes, fast.bytes);
    }
  }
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
    const EncodeOptions o;
    const EncodeResult both = Encode(a, o), motion = EncodeMotion(a, o), single = EncodePca(a, o);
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
