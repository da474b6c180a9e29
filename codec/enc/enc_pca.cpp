#include "codec/enc/enc_pca.h"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace mpca::enc {

double GramPca::Residual(int k) const {
  double r = 0;
  for (Eigen::Index j = k; j < energy.size(); ++j) r += std::max(0.0, energy(j));
  return r;
}

namespace {

// Solves (T - shift I) x = b in place for the symmetric tridiagonal T
// (diagonal d, off-diagonal e): LU with partial pivoting, as LAPACK's
// dgtsv, since T - shift I is indefinite.
void SolveShiftedTridiagonal(const Eigen::VectorXd& d, const Eigen::VectorXd& e, double shift, Eigen::VectorXd& b) {
  const Eigen::Index m = d.size();
  Eigen::VectorXd dd = d.array() - shift, du = e, du2 = Eigen::VectorXd::Zero(m), dl = e;
  constexpr double kTiny = 1e-300;  // a zero pivot: the shift sits on an eigenvalue, whose vector we want
  for (Eigen::Index i = 0; i + 1 < m; ++i) {
    if (std::abs(dd(i)) >= std::abs(dl(i))) {
      if (dd(i) == 0) dd(i) = kTiny;
      const double f = dl(i) / dd(i);
      dd(i + 1) -= f * du(i);
      b(i + 1) -= f * b(i);
    } else {
      const double f = dd(i) / dl(i);
      dd(i) = dl(i);
      const double t = dd(i + 1);
      dd(i + 1) = du(i) - f * t;
      if (i + 2 < m) {
        du2(i) = du(i + 1);
        du(i + 1) = -f * du2(i);
      }
      du(i) = t;
      std::swap(b(i), b(i + 1));
      b(i + 1) -= f * b(i);
    }
  }
  if (dd(m - 1) == 0) dd(m - 1) = kTiny;
  b(m - 1) /= dd(m - 1);
  if (m > 1) b(m - 2) = (b(m - 2) - du(m - 2) * b(m - 1)) / dd(m - 2);
  for (Eigen::Index i = m - 3; i >= 0; --i) b(i) = (b(i) - du(i) * b(i + 1) - du2(i) * b(i + 2)) / dd(i);
}

// Components with non-negligible energy, of eigenvalues in descending order.
int RankOf(const Eigen::VectorXd& energy) {
  const double top = energy.size() ? std::max(energy(0), 0.0) : 0.0;
  int rank = 0;
  while (rank < energy.size() && energy(rank) > 1e-12 * top && energy(rank) > 0) ++rank;
  return rank;
}

// The eigenvalues of the symmetric `gram` (descending) and the eigenvectors
// of the first `vectors` of them. Eigen's solver accumulates every
// eigenvector (O(side^3) twice over); parts need at most 96 of 400. Here:
// Householder tridiagonalization, eigenvalues alone from the tridiagonal
// matrix, inverse iteration for the wanted vectors (three steps from a
// fixed start, reorthogonalized against the earlier ones, so clustered
// eigenvalues still give an orthonormal set), and the back-transform of
// those columns only. Deterministic: no random start.
void TopEigenpairs(const Eigen::MatrixXd& gram, int max_vectors, Eigen::VectorXd* values,
                   Eigen::MatrixXd* eigenvectors) {
  const Eigen::Index side = gram.rows();
  Eigen::Tridiagonalization<Eigen::MatrixXd> tri(gram);
  const Eigen::VectorXd d = tri.diagonal(), e = tri.subDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver;
  solver.computeFromTridiagonal(d, e, Eigen::EigenvaluesOnly);
  *values = solver.eigenvalues().reverse();
  const Eigen::Index vectors = std::min(max_vectors, RankOf(*values));
  const double scale = std::max(values->cwiseAbs().maxCoeff(), 1e-300);
  Eigen::MatrixXd z(side, vectors);
  for (Eigen::Index j = 0; j < vectors; ++j) {
    // A start with weight on every coordinate, different per vector.
    Eigen::VectorXd x(side);
    for (Eigen::Index i = 0; i < side; ++i) x(i) = 1.0 + 0.5 * std::sin(double(i + 1) * double(j + 1) * 0.7071);
    const double shift = (*values)(j) + 1e-10 * scale;
    for (int step = 0; step < 3; ++step) {
      SolveShiftedTridiagonal(d, e, shift, x);
      for (Eigen::Index q = 0; q < j; ++q) x -= z.col(q).dot(x) * z.col(q);
      const double norm = x.norm();
      if (!(norm > 0) || !std::isfinite(norm)) {  // cannot happen for a finite Gram matrix; stay safe
        x = Eigen::VectorXd::Unit(side, j % side);
        for (Eigen::Index q = 0; q < j; ++q) x -= z.col(q).dot(x) * z.col(q);
      }
      x /= x.norm();
    }
    z.col(j) = x;
  }
  *eigenvectors = tri.matrixQ() * z;
}

// Below this side the full solve is as fast, and keeps the small files'
// (fuzzing, golden) bits as they were.
constexpr Eigen::Index kPartialSolveSide = 128;

}  // namespace

namespace {

// The PCA of data whose Gram matrix over frames (lower triangle, M x M) is
// given; `y` is needed only when the eigenproblem was solved on the other
// side (by_frames false), to turn spatial vectors into time vectors.
GramPca PcaOfGram(const Eigen::MatrixXd& gram, bool by_frames, const Eigen::MatrixXd* y, int max_vectors) {
  const Eigen::Index side = gram.rows();
  GramPca pca;
  Eigen::MatrixXd vectors;
  const bool partial = max_vectors >= 0 && side >= kPartialSolveSide && 2 * Eigen::Index(max_vectors) <= side;
  if (partial) {
    TopEigenpairs(gram.selfadjointView<Eigen::Lower>(), max_vectors, &pca.energy, &vectors);
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(gram.selfadjointView<Eigen::Lower>());
    pca.energy = solver.eigenvalues().reverse();
    vectors = solver.eigenvectors().rowwise().reverse();
  }
  pca.rank = RankOf(pca.energy);
  const Eigen::Index columns = partial ? vectors.cols() : side;
  if (by_frames) {
    pca.time = vectors;
  } else {
    // Time vectors from the spatial ones: v_j = Y^T u_j / sigma_j.
    const Eigen::Index m = y->cols();
    const Eigen::Index usable = std::min<Eigen::Index>(pca.rank, columns);
    pca.time = Eigen::MatrixXd::Zero(m, columns);
    pca.time.leftCols(usable) = y->transpose() * vectors.leftCols(usable);
    for (Eigen::Index j = 0; j < usable; ++j) pca.time.col(j) /= std::sqrt(pca.energy(j));
  }
  return pca;
}

}  // namespace

GramPca ComputeGramPca(const Eigen::MatrixXd& y, int max_vectors) {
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
  return PcaOfGram(gram, by_frames, &y, max_vectors);
}

GramPca BlockedGramPca(Eigen::Index rows, Eigen::Index m, const RowBlocks& blocks, int max_vectors,
                       Eigen::Index block_rows) {
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(m, m), block;
  for (Eigen::Index r = 0; r < rows; r += block_rows) {
    blocks(r, std::min(block_rows, rows - r), &block);
    gram.selfadjointView<Eigen::Lower>().rankUpdate(block.transpose());
  }
  return PcaOfGram(gram, /*by_frames=*/true, nullptr, max_vectors);
}

namespace {

// One block's share of FrameGram: its rows' outer products. Eigen packs
// both operands before multiplying, so a view into y and a copy of the
// same values give the same bits (FrameGrams tests check it).
template <typename Rows>
void AddBlockGram(const Rows& rows, Eigen::MatrixXd* gram) {
  gram->selfadjointView<Eigen::Lower>().rankUpdate(rows.transpose());
}

}  // namespace

Eigen::MatrixXd FrameGram(const Eigen::MatrixXd& y) {
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(y.cols(), y.cols());
  for (Eigen::Index r = 0; r < y.rows(); r += kRowBlock)
    AddBlockGram(y.middleRows(r, std::min(kRowBlock, y.rows() - r)), &gram);
  return gram;
}

GramPca PcaOfFrameGram(const Eigen::MatrixXd& gram, const Eigen::MatrixXd& y, int max_vectors) {
  if (gram.rows() != y.cols() || gram.cols() != y.cols() || y.rows() < y.cols())
    throw std::logic_error("PcaOfFrameGram: the Gram does not match the frames");
  return PcaOfGram(gram, /*by_frames=*/true, &y, max_vectors);
}

FrameGrams GramsOfShiftedFrames(const Eigen::MatrixXd& y, const Eigen::VectorXd* less) {
  const Eigen::Index rows = y.rows(), m = y.cols();
  if (less && less->size() != rows) throw std::logic_error("GramsOfShiftedFrames: one value per row");
  FrameGrams g;
  g.shifted = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(m);
  double s = 0;
  std::vector<double> delta;
  Eigen::MatrixXd shifted_rows;
  for (Eigen::Index r = 0; r < rows; r += kRowBlock) {
    const Eigen::Index count = std::min(kRowBlock, rows - r);
    auto add = [&](const auto& b) {
      AddBlockGram(b, &g.shifted);
      // The rows' means, then w += B^T delta and s += |delta|^2, as plain
      // loops: the same sums in the same order for a view and a copy.
      delta.assign(size_t(count), 0.0);
      for (Eigen::Index f = 0; f < m; ++f)
        for (Eigen::Index i = 0; i < count; ++i) delta[size_t(i)] += b(i, f);
      for (double& d : delta) d /= double(m), s += d * d;
      for (Eigen::Index f = 0; f < m; ++f) {
        double sum = w(f);
        for (Eigen::Index i = 0; i < count; ++i) sum += b(i, f) * delta[size_t(i)];
        w(f) = sum;
      }
    };
    if (less) {
      shifted_rows = y.middleRows(r, count);
      shifted_rows.colwise() -= less->segment(r, count);  // RemoveMean's subtraction
      add(shifted_rows);
    } else {
      add(y.middleRows(r, count));
    }
  }
  g.centred = g.shifted;
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = j; i < m; ++i) g.centred(i, j) -= (w(i) + w(j)) - s;
  return g;
}

Eigen::MatrixXd BlockedSpatialBases(Eigen::Index rows, const RowBlocks& blocks, const GramPca& pca, int k,
                                    Eigen::Index block_rows) {
  Eigen::MatrixXd u(rows, k), block;
  for (Eigen::Index r = 0; r < rows; r += block_rows) {
    const Eigen::Index count = std::min(block_rows, rows - r);
    blocks(r, count, &block);
    u.middleRows(r, count) = block * pca.time.leftCols(k);
  }
  for (int j = 0; j < k; ++j) u.col(j) /= std::sqrt(pca.energy(j));
  return u;
}

Eigen::MatrixXd SpatialBases(const Eigen::MatrixXd& y, const GramPca& pca, int k) {
  Eigen::MatrixXd u = y * pca.time.leftCols(k);
  for (int j = 0; j < k; ++j) u.col(j) /= std::sqrt(pca.energy(j));
  return u;
}

bool DominantTimeSubspace(const Eigen::MatrixXd& y, double floor, TimeSubspace* out, const FrameGramSource& gram) {
  const Eigen::Index m = y.cols();
  if (m < kPartialSolveSide || y.rows() < m) return false;
  // The PCA of the row-centred frames, a block of rows at a time: a
  // centred copy of the whole 3N x M matrix would double the encoder's
  // peak memory on long windows of large meshes.
  std::shared_ptr<const Eigen::MatrixXd> given = gram ? gram() : nullptr;
  if (!given) {  // made here the encoder's way, y less its exact means
    const Eigen::VectorXd mean = y.rowwise().mean();
    given = std::make_shared<const Eigen::MatrixXd>(GramsOfShiftedFrames(y, &mean).centred);
  }
  if (given->rows() != m || given->cols() != m)
    throw std::logic_error("DominantTimeSubspace: the Gram does not match the frames");
  const GramPca pca = PcaOfGram(*given, /*by_frames=*/true, nullptr, int(m / 2));
  Eigen::Index j = pca.energy.size();
  double tail = 0;
  while (j > 0 && tail + std::max(0.0, pca.energy(j - 1)) <= floor) tail += std::max(0.0, pca.energy(--j));
  j = std::max<Eigen::Index>(j, 1);
  if (!SubspaceOfTimeVectors(pca.time, j, out)) return false;
  out->z = y * out->v;
  return true;
}

bool SubspaceOfTimeVectors(const Eigen::MatrixXd& time, Eigen::Index j, TimeSubspace* out) {
  const Eigen::Index m = time.rows();
  if (m < kPartialSolveSide || j < 1 || j > m / 2 || j > time.cols()) return false;
  out->v.resize(m, j + 1);
  out->v.leftCols(j) = time.leftCols(j);
  // Parts remove their own quantized means, which differ from the exact
  // ones by a constant per row: the constant direction keeps that inside.
  Eigen::VectorXd ones = Eigen::VectorXd::Constant(m, 1.0 / std::sqrt(double(m)));
  for (int pass = 0; pass < 2; ++pass) ones -= out->v.leftCols(j) * (out->v.leftCols(j).transpose() * ones);
  const double norm = ones.norm();
  if (norm > 1e-6) {
    out->v.col(j) = ones / norm;
  } else {
    out->v.conservativeResize(m, j);
  }
  out->v_sum = out->v.transpose() * Eigen::VectorXd::Ones(m);
  out->z.resize(0, 0);
  return true;
}

namespace {

// Orthonormal columns spanning those of x (m x w, w <= m), by Householder QR.
Eigen::MatrixXd OrthonormalColumns(const Eigen::MatrixXd& x) {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(x);
  return qr.householderQ() * Eigen::MatrixXd::Identity(x.rows(), x.cols());
}

// A fixed pseudo-random value in [-1, 1) per index (splitmix64): the
// sketch's test matrix, the same on every machine and thread count.
double TestValue(uint64_t index) {
  uint64_t z = index + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return double(z >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

}  // namespace

bool SketchedTimeSubspace(const Eigen::MatrixXd& y, Eigen::Index width, TimeSubspace* out) {
  const Eigen::Index m = y.cols();
  if (m < kPartialSolveSide || width < 1 || width > m / 2 || y.rows() < width) return false;
  Eigen::MatrixXd omega(m, width);
  for (Eigen::Index j = 0; j < width; ++j)
    for (Eigen::Index i = 0; i < m; ++i) omega(i, j) = TestValue(uint64_t(j) * uint64_t(m) + uint64_t(i));
  // Orthonormalized between the products so that the leading directions
  // do not swamp the others in floating point.
  Eigen::MatrixXd v = OrthonormalColumns(y.transpose() * (y * omega));
  out->v = OrthonormalColumns(y.transpose() * (y * v));
  out->v_sum = out->v.transpose() * Eigen::VectorXd::Ones(m);
  out->z = y * out->v;
  return true;
}

GramPca ProjectedPca(const Eigen::MatrixXd& z, const Eigen::MatrixXd& v, double total, int max_vectors,
                     Eigen::MatrixXd* bases) {
  const Eigen::Index j = z.cols();
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(j, j);
  gram.selfadjointView<Eigen::Lower>().rankUpdate(z.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(gram.selfadjointView<Eigen::Lower>());
  const Eigen::VectorXd values = solver.eigenvalues().reverse();
  const Eigen::MatrixXd w = solver.eigenvectors().rowwise().reverse();
  GramPca pca;
  pca.rank = RankOf(values);
  double captured = 0;
  for (Eigen::Index i = 0; i < j; ++i) captured += std::max(0.0, values(i));
  pca.energy.resize(j + 1);
  pca.energy.head(j) = values;
  pca.energy(j) = std::max(0.0, total - captured);
  pca.time = v * w;
  const int k = max_vectors < 0 ? pca.rank : std::min(pca.rank, max_vectors);
  *bases = z * w.leftCols(k);
  for (int c = 0; c < k; ++c) bases->col(c) /= std::sqrt(values(c));
  return pca;
}

}  // namespace mpca::enc
