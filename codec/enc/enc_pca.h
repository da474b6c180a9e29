// PCA of a 3N x M data matrix through its Gram matrix on the smaller side:
// Y^T Y (M x M) when 3N >= M, cost O(3N M^2 + M^3); Y Y^T only when it is the
// smaller one. Never a 3N x 3N matrix larger than M x M.
#pragma once
#include <Eigen/Core>
#include <functional>
#include <memory>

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

// Data made a block of rows at a time, for matrices too large to hold
// beside the encoder's other copies: writes rows [first, first + count)
// of a rows x M matrix into *out (resized to count x M).
using RowBlocks = std::function<void(Eigen::Index first, Eigen::Index count, Eigen::MatrixXd* out)>;
constexpr Eigen::Index kRowBlock = 3 * 1365;  // whole vertices, about 13 MB a block at 400 frames

// ComputeGramPca of such data (M <= rows: the Gram matrix over frames),
// accumulated `block_rows` (a multiple of 3) at a time; SpatialBases of it,
// block by block. The same results as the whole-matrix functions up to
// rounding: the sums are grouped differently.
GramPca BlockedGramPca(Eigen::Index rows, Eigen::Index m, const RowBlocks& blocks, int max_vectors = -1,
                       Eigen::Index block_rows = kRowBlock);
Eigen::MatrixXd BlockedSpatialBases(Eigen::Index rows, const RowBlocks& blocks, const GramPca& pca, int k,
                                    Eigen::Index block_rows = kRowBlock);

// The Gram over frames Y^T Y (lower triangle, M <= rows), summed over
// blocks of kRowBlock rows, and the PCA of y from it (ComputeGramPca's
// solve). The single-pass plan's PCA, in two steps so that the Gram can be
// made once for a default encode's two sides (enc_clip_grams.h).
Eigen::MatrixXd FrameGram(const Eigen::MatrixXd& y);
GramPca PcaOfFrameGram(const Eigen::MatrixXd& gram, const Eigen::MatrixXd& y, int max_vectors = -1);

// Both Grams a default encode's sides form of the clip's frames: of the
// frames less a per-row value q (the single pass's, less their quantized
// mean), FrameGram's bits, and of the frames less their exact row means
// (what the motion side's subspace solves), derived from the first: with
// delta = the shifted rows' means, w = Y^T delta and s = delta^T delta, it
// is G - w 1^T - 1 w^T + s 1 1^T. Shifted rows keep every term small, so
// nothing large cancels: the centred Gram up to rounding, for an M-vector's
// work. `less` null: y is already shifted (the single pass's own frames);
// else each block of y less it is formed in turn (no copy of y), with the
// same values RemoveMean would leave. Either way the same bits.
struct FrameGrams {
  Eigen::MatrixXd shifted, centred;  // lower triangles
};
FrameGrams GramsOfShiftedFrames(const Eigen::MatrixXd& y, const Eigen::VectorXd* less);

// The time subspace that holds nearly all of a sequence's motion, shared by
// the parts cut from it: a part's PCA is then solved on J x J instead of
// M x M (its rows are rows of the same data). What the subspace misses is
// measured per part and counted as error no component removes, so rates
// estimated through it are never optimistic.
struct TimeSubspace {
  Eigen::MatrixXd v;      // M x J, orthonormal; the constant direction included (not in a sketch)
  Eigen::VectorXd v_sum;  // V^T 1: where a constant row (a part's mean) projects
  // Y V for the data rows it was last projected from, 3N x J; empty in
  // the basis-only copy the encoder keeps between requantizations (only
  // v and v_sum are read then; the projection is made again when needed).
  Eigen::MatrixXd z;
};

// The leading time vectors of y's (row-centred) PCA whose discarded energy
// is at most `floor`, plus the constant direction, and z = Y V. False when
// that would keep more than half of the frames' dimensions (nothing saved)
// or there are too few frames to gain from it.
// `gram`, when given, returns the Gram over frames of y's rows less their
// exact means (lower triangle; made elsewhere, e.g. GramsOfShiftedFrames),
// called only where the subspace is tried; else it is made here the same
// way (GramsOfShiftedFrames, y less its exact means).
using FrameGramSource = std::function<std::shared_ptr<const Eigen::MatrixXd>()>;
bool DominantTimeSubspace(const Eigen::MatrixXd& y, double floor, TimeSubspace* out,
                          const FrameGramSource& gram = nullptr);

// The subspace of the first j orthonormal time vectors (columns of `time`,
// M rows) plus the constant direction, basis only (z left empty). False,
// as above, for fewer than 128 frames or j over half of them.
bool SubspaceOfTimeVectors(const Eigen::MatrixXd& time, Eigen::Index j, TimeSubspace* out);

// An approximation of the first `width` time vectors of y's PCA by a
// randomized range finder with one power iteration (Halko, Martinsson and
// Tropp 2011, algorithm 4.3): V = orth(Y^T Y orth(Y^T Y Omega)) for a fixed
// pseudo-random M x width Omega, and z = Y V. Five products of 3N x M by
// M x width instead of the Gram matrix (3N M^2) and its eigenproblem (M^3):
// for a part of 126 vertices at 400 frames and width 24, 2.5 ms against
// 61 ms with its bases (a microbenchmark on a busy machine). ProjectedPca
// of it counts what the subspace misses as error, so a rate estimated
// through it is never optimistic. Unlike the clip's subspace, it has no
// constant direction added (the encoder adds one where it keeps the part's
// time vectors, SubspaceOfTimeVectors). Deterministic. False (nothing
// written) for fewer than 128 frames, width under 1 or over half of the
// frames, or fewer rows than width.
bool SketchedTimeSubspace(const Eigen::MatrixXd& y, Eigen::Index width, TimeSubspace* out);

// PCA of rows Y_p whose projection z = Y_p V is given, with V a subspace's
// basis and total = ||Y_p||^2. The first J entries of `energy` are the
// eigenvalues within the subspace; one more entry holds what it misses, so
// Residual(k) stays the error of keeping k components (rank and the time
// vectors cover the first J only). Writes the first min(rank, max_vectors)
// (all when -1) unit spatial bases, Z W diag(1/sigma) = Y_p V_time diag(1/sigma).
GramPca ProjectedPca(const Eigen::MatrixXd& z, const Eigen::MatrixXd& v, double total, int max_vectors,
                     Eigen::MatrixXd* bases);

}  // namespace mpca::enc
