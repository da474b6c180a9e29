// The joint allocation's price of a part's maps and mean (enc_allocation.h):
// quantized at equal slope with the bases, they follow the step the
// allocation tries, so their error and bits are counted at that step, not
// at the step they were last quantized with. Checked against the formulas
// of spec/quantization.md, computed here.
#include <gtest/gtest.h>

#include <cmath>

#include "codec/enc/enc_allocation.h"

using namespace mpca::enc;

namespace {

// One part of 10 vertices whose PCA has no motion left to code (one
// component of zero energy): an allocation adds no component, so its bits
// and error are those of the maps and mean alone.
struct StillPart {
  GramPca pca;
  Eigen::MatrixXd bases = Eigen::MatrixXd::Zero(30, 1);
  PartCandidate candidate;
  StillPart() {
    pca.energy = Eigen::VectorXd::Zero(1);
    pca.time = Eigen::MatrixXd::Zero(20, 1);
    pca.rank = 0;
    candidate.vertex_count = 10;
    candidate.pca = &pca;
    candidate.bases = &bases;
    candidate.kmax = 0;
    candidate.fixed_bits = 1000;
    candidate.fixed_distortion = 0.5;
  }
};

TEST(Allocation, PricesMapsAndMeansAtTheStepItTries) {
  StillPart part;
  part.candidate.fixed_values = 500;
  part.candidate.fixed_step = 0.01;
  const double frames = 20;
  for (double delta : {0.02, 0.01, 0.005}) {
    const Allocation a = AllocateAtStep({part.candidate}, uint32_t(frames), 1e9, delta);
    EXPECT_NEAR(a.bits, 1000 + 500 * std::log2(0.01 / delta), 1e-9) << delta;
    EXPECT_NEAR(a.distortion, 500 * delta * delta / 12, 1e-15) << delta;  // not the 0.5 given for 0.01
    EXPECT_TRUE(a.feasible);
  }
  // Far coarser: the maps cannot cost less than nothing.
  EXPECT_EQ(AllocateAtStep({part.candidate}, uint32_t(frames), 1e9, 1.0).bits, 0.0);
}

TEST(Allocation, WithoutAStepTheMapsAndMeanAreAFixedCost) {
  StillPart part;  // fixed_step 0: quantized from budget shares, whatever the step
  for (double delta : {0.02, 0.005}) {
    const Allocation a = AllocateAtStep({part.candidate}, 20, 1e9, delta);
    EXPECT_EQ(a.bits, 1000.0);
    EXPECT_EQ(a.distortion, 0.5);
  }
}

// What the price is for: the step search. Maps and means that follow the
// step make a finer step dearer and add their own error, so the step found
// for a budget is the largest whose error fits: 500 values at step delta
// add 500 delta^2 / 12, and of the 14 steps tried (each 1.35 times finer)
// the first within the budget is the cheapest.
TEST(Allocation, TheStepFoundLeavesRoomForTheMapsError) {
  StillPart part;
  part.candidate.fixed_values = 500;
  part.candidate.fixed_step = 0.01;
  const double budget = 500 * 0.004 * 0.004 / 12;  // the maps' error at step 0.004
  const Allocation a = AllocateComponents({part.candidate}, 20, budget);
  ASSERT_TRUE(a.feasible);
  EXPECT_LE(a.distortion, budget);
  EXPECT_LE(a.delta, 0.004);
  EXPECT_GT(a.delta * 1.35, 0.004);  // the next coarser step tried would not fit
}

}  // namespace
