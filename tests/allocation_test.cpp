// The joint allocation's price of a part's maps and mean (enc_allocation.h):
// quantized at equal slope with the bases, they follow the step the
// allocation tries, so their error and bits are counted at that step, not
// at the step they were last quantized with. Checked against the formulas
// of spec/quantization.md, computed here.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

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

// The steps are tried side by side: the allocation must be the one the
// search makes one step at a time, for any thread count. Parts with real PCAs (a
// decaying spectrum and random unit bases), so the greedy adds components.
TEST(Allocation, TheSameForAnyThreadCount) {
  constexpr int kParts = 6, kVertices = 40, kFrames = 60, kComponents = 12;
  std::vector<GramPca> pcas(kParts);
  std::vector<Eigen::MatrixXd> bases(kParts);
  std::vector<PartCandidate> parts(kParts);
  double total = 0;
  for (int p = 0; p < kParts; ++p) {
    pcas[p].energy.resize(kComponents);
    for (int j = 0; j < kComponents; ++j) pcas[p].energy(j) = 100.0 * std::exp(-0.4 * j - 0.1 * p);
    pcas[p].rank = kComponents;
    pcas[p].time = Eigen::MatrixXd::NullaryExpr(kFrames, kComponents, [&](Eigen::Index f, Eigen::Index j) {
      return std::sin(0.1 * double((f + 1) * (j + 1) + p)) / std::sqrt(0.5 * kFrames);
    });
    bases[p] = Eigen::MatrixXd::NullaryExpr(3 * kVertices, kComponents, [&](Eigen::Index i, Eigen::Index j) {
      return std::cos(0.37 * double((i + 2) * (j + 1) + 3 * p)) / std::sqrt(1.5 * kVertices);
    });
    parts[p].vertex_count = kVertices;
    parts[p].pca = &pcas[p];
    parts[p].bases = &bases[p];
    parts[p].kmax = kComponents - 2;  // the last two components stay: a budget below them is infeasible
    parts[p].fixed_bits = 500;
    total += pcas[p].Residual(0);
  }
  // The reference: spec/quantization.md's search written out, 14 steps from
  // the coarsest useful one, each 1.35 times finer, the cheapest feasible;
  // none feasible: every component at the finest step tried.
  auto reference = [&](double budget) {
    double entries = 0;
    for (const PartCandidate& p : parts) entries += 3.0 * p.vertex_count + kFrames;
    double delta = std::sqrt(12 * budget / entries);
    Allocation best;
    best.bits = INFINITY;
    for (int step = 0; step < 14; ++step, delta /= 1.35) {
      const Allocation a = AllocateAtStep(parts, kFrames, budget, delta);
      if (a.feasible && a.bits < best.bits) best = a;
    }
    return best.feasible ? best : AllocateAtStep(parts, kFrames, 0, delta);
  };
  // Budgets whose cheapest step lies inside the range, at its coarse end
  // (the whole motion may go: no component), and nowhere (the fallback).
  int inside = 0;
  for (double share : {0.05, 0.02, 2.0, 1e-9}) {
    const double budget = share * total;
    const Allocation expected = reference(budget);
    const Allocation one = AllocateComponents(parts, kFrames, budget, 1);
    EXPECT_EQ(one.k, expected.k) << share;
    EXPECT_EQ(one.delta, expected.delta) << share;
    EXPECT_EQ(one.bits, expected.bits) << share;
    EXPECT_EQ(one.feasible, share > 1e-6) << share;  // 1e-9: under what kmax leaves
    int components = 0;
    for (int k : one.k) components += k;
    inside += components > kParts;  // the greedy had choices to make
    for (int threads : {2, 3, 0}) {
      const Allocation other = AllocateComponents(parts, kFrames, budget, threads);
      EXPECT_EQ(other.k, one.k) << share << ", " << threads;
      EXPECT_EQ(other.delta, one.delta) << share << ", " << threads;
      EXPECT_EQ(other.bits, one.bits) << share << ", " << threads;
    }
  }
  EXPECT_GE(inside, 2);
}

}  // namespace
