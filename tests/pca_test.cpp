// ComputeGramPca's partial solve (the first k eigenvectors by inverse
// iteration on the tridiagonal matrix) against Eigen's full solver, the
// independent reference: same energies, the same vectors up to sign,
// orthonormal even where eigenvalues cluster.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "codec/enc/enc_clip_grams.h"
#include "codec/enc/enc_pca.h"
#include "codec/enc/enc_quantize.h"

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

using namespace mpca;

namespace {

// 3n x m data with a decaying spectrum; `clustered` repeats singular values in pairs.
Eigen::MatrixXd Data(Eigen::Index rows, Eigen::Index m, bool clustered) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd u = Eigen::MatrixXd::NullaryExpr(rows, m, [&] { return normal(rng); });
  Eigen::MatrixXd v = Eigen::MatrixXd::NullaryExpr(m, m, [&] { return normal(rng); });
  Eigen::HouseholderQR<Eigen::MatrixXd> qu(u), qv(v);
  const Eigen::MatrixXd uq = qu.householderQ() * Eigen::MatrixXd::Identity(rows, m);
  const Eigen::MatrixXd vq = qv.householderQ() * Eigen::MatrixXd::Identity(m, m);
  Eigen::VectorXd sigma(m);
  for (Eigen::Index j = 0; j < m; ++j) sigma(j) = std::exp(-0.05 * double(clustered ? j / 2 : j));
  return uq * sigma.asDiagonal() * vq.transpose();
}

void ExpectMatchesFullSolve(const Eigen::MatrixXd& y, int k, bool clustered) {
  const enc::GramPca full = enc::ComputeGramPca(y);
  const enc::GramPca part = enc::ComputeGramPca(y, k);
  ASSERT_EQ(part.energy.size(), full.energy.size());
  EXPECT_EQ(part.rank, full.rank);
  for (Eigen::Index j = 0; j < full.energy.size(); ++j)
    EXPECT_NEAR(part.energy(j), full.energy(j), 1e-9 * full.energy(0)) << j;
  ASSERT_GE(part.time.cols(), k);
  const Eigen::MatrixXd v = part.time.leftCols(k);
  EXPECT_LT((v.transpose() * v - Eigen::MatrixXd::Identity(k, k)).cwiseAbs().maxCoeff(), 1e-9);
  // The Gram matrix's own equation, whichever side was solved.
  const Eigen::MatrixXd g = y.transpose() * y;
  for (int j = 0; j < k; ++j) {
    EXPECT_LT((g * v.col(j) - part.energy(j) * v.col(j)).norm(), 1e-8 * full.energy(0)) << j;
    if (!clustered) EXPECT_GT(std::abs(v.col(j).dot(full.time.col(j))), 1 - 1e-8) << j;
  }
}

}  // namespace

TEST(GramPca, PartialSolveMatchesTheFullOneOnFrames) { ExpectMatchesFullSolve(Data(900, 300, false), 96, false); }

TEST(GramPca, PartialSolveMatchesTheFullOneOnCoordinates) {
  // Fewer coordinates than frames: the spatial side is solved.
  ExpectMatchesFullSolve(Data(240, 400, false), 24, false);
}

TEST(GramPca, PartialSolveStaysOrthonormalOnClusteredEigenvalues) {
  ExpectMatchesFullSolve(Data(900, 300, true), 96, true);
}

// The encoder computes the PCA of large matrices a block of rows at a time
// (BlockedGramPca, BlockedSpatialBases) so as not to hold them whole: on a
// matrix that spans several blocks, with a last block shorter than the
// others, the result is that of the whole-matrix solve.
TEST(GramPca, BlockedSolveMatchesTheWholeMatrixOne) {
  const Eigen::Index rows = 2 * enc::kRowBlock + 3 * 101;
  const Eigen::MatrixXd y = Data(rows, 150, false);
  const enc::RowBlocks blocks = [&y](Eigen::Index first, Eigen::Index count, Eigen::MatrixXd* out) {
    *out = y.middleRows(first, count);
  };
  const int k = 40;
  const enc::GramPca whole = enc::ComputeGramPca(y, k);
  const enc::GramPca blocked = enc::BlockedGramPca(rows, y.cols(), blocks, k);
  ASSERT_EQ(blocked.energy.size(), whole.energy.size());
  EXPECT_EQ(blocked.rank, whole.rank);
  for (Eigen::Index j = 0; j < whole.energy.size(); ++j)
    EXPECT_NEAR(blocked.energy(j), whole.energy(j), 1e-10 * whole.energy(0)) << j;
  const Eigen::MatrixXd u_whole = enc::SpatialBases(y, whole, k);
  const Eigen::MatrixXd u_blocked = enc::BlockedSpatialBases(rows, blocks, blocked, k);
  ASSERT_EQ(u_blocked.rows(), rows);
  for (int j = 0; j < k; ++j) {
    EXPECT_GT(std::abs(blocked.time.col(j).dot(whole.time.col(j))), 1 - 1e-9) << j;
    // Unit bases, the same up to the sign their time vectors took.
    EXPECT_NEAR(u_blocked.col(j).norm(), 1.0, 1e-9) << j;
    EXPECT_GT(std::abs(u_blocked.col(j).dot(u_whole.col(j))), 1 - 1e-9) << j;
  }
}

// The shared time subspace (DominantTimeSubspace + ProjectedPca), against
// the exact PCA of the same rows: what a part's estimates rely on.
namespace {

// Rows of `y` (a "part"), less a per-row constant that is not quite the
// row's mean, as a part's quantized mean is not.
Eigen::MatrixXd PartRows(const Eigen::MatrixXd& y, Eigen::Index first, Eigen::Index count,
                         Eigen::VectorXd* removed) {
  *removed = y.middleRows(first, count).rowwise().mean();
  for (Eigen::Index r = 0; r < count; ++r) (*removed)(r) += 1e-3 * std::sin(double(r));
  Eigen::MatrixXd rows = y.middleRows(first, count);
  rows.colwise() -= *removed;
  return rows;
}

Eigen::MatrixXd Projected(const enc::TimeSubspace& s, Eigen::Index first, const Eigen::VectorXd& removed) {
  Eigen::MatrixXd z = s.z.middleRows(first, removed.size());
  for (Eigen::Index r = 0; r < removed.size(); ++r) z.row(r) -= removed(r) * s.v_sum.transpose();
  return z;
}

}  // namespace

TEST(TimeSubspace, PartPcaMatchesTheExactOneWhenTheMotionLiesInside) {
  // Rank-12 motion in time plus per-row offsets: the subspace holds all of it.
  const Eigen::MatrixXd motion = Data(600, 300, false).leftCols(12) * Data(300, 300, false).leftCols(12).transpose();
  Eigen::MatrixXd y = motion;
  for (Eigen::Index r = 0; r < y.rows(); ++r) y.row(r).array() += 5.0 + 0.01 * double(r);
  enc::TimeSubspace s;
  ASSERT_TRUE(enc::DominantTimeSubspace(y, 1e-12 * motion.squaredNorm(), &s));
  EXPECT_LE(s.v.cols(), 13);  // twelve directions and the constant one
  EXPECT_LT((s.v.transpose() * s.v - Eigen::MatrixXd::Identity(s.v.cols(), s.v.cols())).cwiseAbs().maxCoeff(), 1e-9);
  Eigen::VectorXd removed;
  const Eigen::MatrixXd part = PartRows(y, 90, 240, &removed);
  Eigen::MatrixXd bases;
  const enc::GramPca approx = enc::ProjectedPca(Projected(s, 90, removed), s.v, part.squaredNorm(), 8, &bases);
  const enc::GramPca exact = enc::ComputeGramPca(part);
  const double top = exact.energy(0);
  EXPECT_EQ(approx.rank, exact.rank);
  for (int k = 0; k <= exact.rank; ++k) EXPECT_NEAR(approx.Residual(k), exact.Residual(k), 1e-9 * top) << k;
  ASSERT_EQ(bases.cols(), 8);
  const Eigen::MatrixXd reference = enc::SpatialBases(part, exact, 8);
  for (int j = 0; j < 8; ++j) EXPECT_NEAR(std::abs(bases.col(j).dot(reference.col(j))), 1.0, 1e-6) << j;
}

TEST(TimeSubspace, EstimatesAreNeverOptimisticAndMissAtMostTheFloor) {
  // A full spectrum: the subspace must drop directions, and a part's
  // Residual(k) through it may only exceed the exact one, by what it missed.
  const Eigen::MatrixXd y = Data(900, 300, false);
  Eigen::MatrixXd centred = y;
  centred.colwise() -= y.rowwise().mean();
  const enc::GramPca whole = enc::ComputeGramPca(centred);
  const double floor = whole.Residual(60);  // keeps about 60 directions
  enc::TimeSubspace s;
  ASSERT_TRUE(enc::DominantTimeSubspace(y, floor, &s));
  EXPECT_GE(s.v.cols(), 60);
  EXPECT_LE(s.v.cols(), 62);
  Eigen::VectorXd removed;
  const Eigen::MatrixXd part = PartRows(y, 300, 450, &removed);
  Eigen::MatrixXd bases;
  const enc::GramPca approx = enc::ProjectedPca(Projected(s, 300, removed), s.v, part.squaredNorm(), 40, &bases);
  const enc::GramPca exact = enc::ComputeGramPca(part);
  const double missed = approx.energy(approx.energy.size() - 1);
  EXPECT_GT(missed, 0);
  EXPECT_LE(missed, floor * (1 + 1e-9));
  EXPECT_NEAR(missed, (part - part * s.v * s.v.transpose()).squaredNorm(), 1e-9 * part.squaredNorm());
  for (int k = 0; k <= 40; ++k) {
    EXPECT_GE(approx.Residual(k), exact.Residual(k) * (1 - 1e-12)) << k;
    EXPECT_LE(approx.Residual(k), exact.Residual(k) + missed * (1 + 1e-9) + 1e-9 * exact.energy(0)) << k;
  }
  // The bases are unit and orthogonal: the encoder quantizes them as such.
  EXPECT_LT((bases.transpose() * bases - Eigen::MatrixXd::Identity(40, 40)).cwiseAbs().maxCoeff(), 1e-9);
  // Shapes the encoder indexes by: rank and time vectors cover the subspace
  // only; the one extra energy entry is what it misses.
  EXPECT_LE(approx.rank, s.v.cols());
  EXPECT_EQ(approx.time.cols(), s.v.cols());
  EXPECT_EQ(approx.energy.size(), s.v.cols() + 1);
  // All bases (max_vectors -1, the whole-mesh part): one per rank.
  Eigen::MatrixXd all;
  const enc::GramPca every = enc::ProjectedPca(Projected(s, 300, removed), s.v, part.squaredNorm(), -1, &all);
  EXPECT_EQ(all.cols(), every.rank);
}

TEST(TimeSubspace, NotUsedWhereItSavesNothing) {
  enc::TimeSubspace s;
  // Too few frames.
  EXPECT_FALSE(enc::DominantTimeSubspace(Data(300, 100, false), 0.0, &s));
  // White noise: keeping the energy needs more than half of the dimensions.
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  const Eigen::MatrixXd noise = Eigen::MatrixXd::NullaryExpr(600, 200, [&] { return normal(rng); });
  EXPECT_FALSE(enc::DominantTimeSubspace(noise, 1e-3 * noise.squaredNorm(), &s));
}

// The sketched time subspace (SketchedTimeSubspace + ProjectedPca) that
// the map trial solves its PCAs in, against the exact PCA of the same data.
TEST(SketchedSubspace, LeadingComponentsMatchTheExactPcaAndEstimatesAreNeverOptimistic) {
  // A part's frames: a decaying spectrum over 400 frames (sigma_j = e^(-0.05 j)).
  const Eigen::MatrixXd y = Data(378, 400, false);
  const enc::GramPca exact = enc::ComputeGramPca(y);
  enc::TimeSubspace s;
  ASSERT_TRUE(enc::SketchedTimeSubspace(y, 32, &s));
  ASSERT_EQ(s.v.cols(), 32);
  EXPECT_LT((s.v.transpose() * s.v - Eigen::MatrixXd::Identity(32, 32)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((s.z - y * s.v).cwiseAbs().maxCoeff(), 1e-9 * y.cwiseAbs().maxCoeff());
  Eigen::MatrixXd bases;
  const enc::GramPca sketch = enc::ProjectedPca(s.z, s.v, y.squaredNorm(), 96, &bases);
  const double top = exact.energy(0);
  // What the encoder lets a part take from a sketch of width 32: up to 16
  // components, whose energies and spatial bases are nearly the exact
  // ones' even on this slowly decaying spectrum (energies 10 % apart; the
  // error grows towards the sketch's middle: 2e-6 at j = 0, 1e-4 at 7, 3e-3 at 14).
  const Eigen::MatrixXd reference = enc::SpatialBases(y, exact, 16);
  for (int j = 0; j < 16; ++j) {
    EXPECT_NEAR(sketch.energy(j), exact.energy(j), (j < 8 ? 3e-4 : 1e-2) * exact.energy(j)) << j;
    EXPECT_GT(std::abs(bases.col(j).dot(reference.col(j))), 0.99) << j;
  }
  // Ritz values never exceed the eigenvalues (interlacing), so the
  // residual of every k through the sketch is at least the exact one: the
  // rates the trial estimates are never optimistic.
  for (int k = 0; k <= 32; ++k) EXPECT_GE(sketch.Residual(k), exact.Residual(k) * (1 - 1e-12) - 1e-12 * top) << k;
  EXPECT_NEAR(sketch.Residual(0), y.squaredNorm(), 1e-9 * y.squaredNorm());
}

TEST(SketchedSubspace, ExactWhereTheMotionHasLowRank) {
  // Rank-10 motion: a sketch of width 24 holds all of it.
  const Eigen::MatrixXd y = Data(450, 300, false).leftCols(10) * Data(300, 300, false).leftCols(10).transpose();
  enc::TimeSubspace s;
  ASSERT_TRUE(enc::SketchedTimeSubspace(y, 24, &s));
  Eigen::MatrixXd bases;
  const enc::GramPca sketch = enc::ProjectedPca(s.z, s.v, y.squaredNorm(), 96, &bases);
  const enc::GramPca exact = enc::ComputeGramPca(y);
  EXPECT_EQ(sketch.rank, 10);
  for (int k = 0; k <= 10; ++k) EXPECT_NEAR(sketch.Residual(k), exact.Residual(k), 1e-9 * exact.energy(0)) << k;
}

TEST(SketchedSubspace, DeterministicAndRefusedWhereItSavesNothing) {
  const Eigen::MatrixXd y = Data(378, 400, false);
  enc::TimeSubspace a, b;
  ASSERT_TRUE(enc::SketchedTimeSubspace(y, 20, &a));
  ASSERT_TRUE(enc::SketchedTimeSubspace(y, 20, &b));
  EXPECT_EQ(a.v, b.v);  // the same bits: the encoder's output may not depend on the run
  enc::TimeSubspace s;
  EXPECT_FALSE(enc::SketchedTimeSubspace(Data(300, 100, false), 20, &s));  // too few frames
  EXPECT_FALSE(enc::SketchedTimeSubspace(y, 201, &s));                     // over half of them
  EXPECT_FALSE(enc::SketchedTimeSubspace(y, 0, &s));
  EXPECT_FALSE(enc::SketchedTimeSubspace(Data(300, 400, false).topRows(12), 20, &s));  // fewer rows than width
}

// The single pass's Gram (frames less their quantized mean) and the motion
// side's (frames less their exact mean) from one product, against those
// products formed directly: rows far from the origin, so that a derivation
// which cancelled large terms would show. 130 frames (the motion side uses
// it from 128) over several row blocks, the last one short. Made the two
// ways the encoder makes them, from the single pass's frames (RemoveMean)
// and from the motion side's (QuantizedRowMeans, block by block): the same
// bits, and FrameGram's (the single pass alone) too.
TEST(FrameGrams, BothGramsMatchTheDirectProductsAndEitherMaker) {
  const Eigen::Index rows = 2 * enc::kRowBlock + 303, m = 130;
  Eigen::MatrixXd y = Data(rows, m, false);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> offset(-1000, 1000);
  for (Eigen::Index r = 0; r < rows; ++r) y.row(r).array() += offset(rng);
  const double budget = 1e-3 * y.squaredNorm() / double(m);
  Eigen::MatrixXd shifted = y;
  enc::RemoveMean(shifted, budget, 0);  // the single pass's frames
  const Eigen::VectorXd q = enc::QuantizedRowMeans(y, budget, 0, nullptr);
  EXPECT_GT((shifted - (y.colwise() - y.rowwise().mean())).cwiseAbs().maxCoeff(), 0.0) << "no visible shift";
  Eigen::MatrixXd centred = y;
  centred.colwise() -= centred.rowwise().mean();
  const Eigen::MatrixXd direct_shifted = shifted.transpose() * shifted, direct_centred = centred.transpose() * centred;
  const enc::FrameGrams single_pass = enc::GramsOfShiftedFrames(shifted, nullptr);
  const enc::FrameGrams motion_side = enc::GramsOfShiftedFrames(y, &q);
  auto worst = [](const Eigen::MatrixXd& lower, const Eigen::MatrixXd& full) {
    double w = 0;
    for (Eigen::Index j = 0; j < full.cols(); ++j)
      for (Eigen::Index i = j; i < full.rows(); ++i) w = std::max(w, std::abs(lower(i, j) - full(i, j)));
    return w / full.cwiseAbs().maxCoeff();
  };
  EXPECT_LT(worst(single_pass.shifted, direct_shifted), 1e-12);
  EXPECT_LT(worst(single_pass.centred, direct_centred), 1e-10);
  auto lower = [](const Eigen::MatrixXd& g) -> Eigen::MatrixXd { return g.triangularView<Eigen::Lower>(); };
  EXPECT_TRUE(lower(motion_side.shifted) == lower(single_pass.shifted));
  EXPECT_TRUE(lower(motion_side.centred) == lower(single_pass.centred));
  EXPECT_TRUE(lower(enc::FrameGram(shifted)) == lower(single_pass.shifted));
}

// ClipGrams makes each key's Grams once, whoever asks first; a caller that
// asks while they are in the making waits for them. A failed making is
// not kept: its caller gets the exception, the next caller makes them.
TEST(ClipGramsTest, EachKeyIsMadeOnceAndSharedAcrossThreads) {
  enc::ClipGrams grams;
  std::atomic<int> makes{0};
  auto make = [&] {
    ++makes;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the other thread asks meanwhile
    enc::FrameGrams g;
    g.shifted = Eigen::MatrixXd::Constant(2, 2, 1.0);
    return g;
  };
  enc::ClipGrams::Grams first, second;
  std::thread t([&] { first = grams.Get(true, 0.25, 6, 2, make); });
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  second = grams.Get(true, 0.25, 6, 2, make);
  t.join();
  EXPECT_EQ(makes.load(), 1);
  EXPECT_EQ(first.get(), second.get());
  EXPECT_NE(grams.Get(false, 0.25, 6, 2, make).get(), first.get());  // another alignment
  EXPECT_NE(grams.Get(true, 0.125, 6, 2, make).get(), first.get());  // another budget
  EXPECT_EQ(makes.load(), 3);
  EXPECT_EQ(grams.requests(), 4u);
  EXPECT_EQ(grams.made(), 3u);
  EXPECT_THROW(grams.Get(true, 0.25, 9, 2, make), std::logic_error);  // the same key, other frames
  auto fail = []() -> enc::FrameGrams { throw std::runtime_error("no memory"); };
  EXPECT_THROW(grams.Get(false, 1.0, 6, 2, fail), std::runtime_error);
  EXPECT_EQ(grams.made(), 3u);
  EXPECT_NE(grams.Get(false, 1.0, 6, 2, make), nullptr);  // made by the next caller
  EXPECT_EQ(makes.load(), 4);
}
