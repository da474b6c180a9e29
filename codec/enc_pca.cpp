#include "codec/enc_pca.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace mpca::enc {

double GramPca::Residual(int k) const {
  double r = 0;
  for (Eigen::Index j = k; j < energy.size(); ++j) r += std::max(0.0, energy(j));
  return r;
}

GramPca ComputeGramPca(const Eigen::MatrixXd& y) {
  const Eigen::Index m = y.cols();
  // Accumulated in double: in float the small singular values lose digits
  // (../shared/NOTES-deps.md measured 3 % on sigma_63).
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(m, m);
  gram.selfadjointView<Eigen::Lower>().rankUpdate(y.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(gram.selfadjointView<Eigen::Lower>());
  GramPca pca;
  pca.energy = solver.eigenvalues().reverse();
  pca.time = solver.eigenvectors().rowwise().reverse();
  const double top = pca.energy.size() ? std::max(pca.energy(0), 0.0) : 0.0;
  while (pca.rank < pca.energy.size() && pca.energy(pca.rank) > 1e-12 * top && pca.energy(pca.rank) > 0)
    ++pca.rank;
  return pca;
}

Eigen::MatrixXd SpatialBases(const Eigen::MatrixXd& y, const GramPca& pca, int k) {
  Eigen::MatrixXd u = y * pca.time.leftCols(k);
  for (int j = 0; j < k; ++j) u.col(j) /= std::sqrt(pca.energy(j));
  return u;
}

}  // namespace mpca::enc
