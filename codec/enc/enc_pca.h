// PCA of a 3N x M data matrix through its Gram matrix on the smaller side:
// Y^T Y (M x M) when 3N >= M, cost O(3N M^2 + M^3); Y Y^T only when it is the
// smaller one. Never a 3N x 3N matrix larger than M x M.
#pragma once
#include <Eigen/Core>

namespace mpca::enc {

struct GramPca {
  Eigen::VectorXd energy;   // eigenvalues of Y^T Y (squared singular values), descending
  Eigen::MatrixXd time;     // matching unit time vectors, M x min(3N, M), one per column
  int rank = 0;             // components with non-negligible energy

  // Squared Frobenius norm left after keeping k components.
  double Residual(int k) const;
};

// max_vectors >= 0: only the first max_vectors time vectors are wanted
// (`time` may then have just that many columns, or fewer when the rank is
// lower); -1: all of them.
GramPca ComputeGramPca(const Eigen::MatrixXd& y, int max_vectors = -1);

// The first k spatial bases U_k = Y V_k diag(1/sigma), 3N x k, unit columns.
Eigen::MatrixXd SpatialBases(const Eigen::MatrixXd& y, const GramPca& pca, int k);

}  // namespace mpca::enc
