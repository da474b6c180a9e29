// ComputeGramPca's partial solve (the first k eigenvectors by inverse
// iteration on the tridiagonal matrix) against Eigen's full solver, the
// independent reference: same energies, the same vectors up to sign,
// orthonormal even where eigenvalues cluster.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "codec/enc/enc_pca.h"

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
