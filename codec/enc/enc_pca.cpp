#include "codec/enc/enc_pca.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace mpca::enc {

double GramPca::Residual(int k) const {
  double r = 0;
  for (Eigen::Index j = k; j < energy.size(); ++j) r += std::max(0.0, energy(j));
  return r;
}

GramPca ComputeGramPca(const Eigen::MatrixXd& y) {
  const Eigen::Index m = y.cols(), rows = y.rows();
  // The eigenproblem is solved on the smaller side: Y^T Y (M x M) for the
  // usual tall data, Y Y^T when a part has fewer coordinates than frames.
  // Accumulated in double: in float the small singular values lose digits
  // (../shared/NOTES-deps.md measured 3 % on sigma_63).
  const bool by_frames = m <= rows;
  const Eigen::Index side = by_frames ? m : rows;
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(side, side);
  if (by_frames) gram.selfadjointView<Eigen::Lower>().rankUpdate(y.transpose());
  else gram.selfadjointView<Eigen::Lower>().rankUpdate(y);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(gram.selfadjointView<Eigen::Lower>());
  GramPca pca;
  pca.energy = solver.eigenvalues().reverse();
  const double top = pca.energy.size() ? std::max(pca.energy(0), 0.0) : 0.0;
  while (pca.rank < pca.energy.size() && pca.energy(pca.rank) > 1e-12 * top && pca.energy(pca.rank) > 0)
    ++pca.rank;
  if (by_frames) {
    pca.time = solver.eigenvectors().rowwise().reverse();
  } else {
    // Time vectors from the spatial ones: v_j = Y^T u_j / sigma_j.
    Eigen::MatrixXd u = solver.eigenvectors().rowwise().reverse().leftCols(pca.rank);
    pca.time = Eigen::MatrixXd::Zero(m, side);
    pca.time.leftCols(pca.rank) = y.transpose() * u;
    for (int j = 0; j < pca.rank; ++j) pca.time.col(j) /= std::sqrt(pca.energy(j));
  }
  return pca;
}

Eigen::MatrixXd SpatialBases(const Eigen::MatrixXd& y, const GramPca& pca, int k) {
  Eigen::MatrixXd u = y * pca.time.leftCols(k);
  for (int j = 0; j < k; ++j) u.col(j) /= std::sqrt(pca.energy(j));
  return u;
}

}  // namespace mpca::enc
