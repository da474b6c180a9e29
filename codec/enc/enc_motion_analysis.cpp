#include "codec/enc/enc_motion_analysis.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "codec/enc/enc_align.h"
#include "codec/enc/enc_pca.h"

namespace mpca::enc {

MotionAnalysis AnalyseMotion(const Animation& a, const MeshGraph& g, const std::vector<uint32_t>& subset_in,
                             double diagonal, const MotionOptions& o) {
  std::vector<uint32_t> subset = subset_in;
  if (subset.empty())
    for (uint32_t x = 0; x < g.group_count(); ++x) subset.push_back(x);
  const uint32_t s_count = uint32_t(subset.size()), m = a.frame_count;
  std::vector<uint32_t> local(g.group_count(), UINT32_MAX);
  for (uint32_t s = 0; s < s_count; ++s) local[subset[s]] = s;

  // The subset's representatives as their own animation, aligned to its
  // first frame.
  std::vector<uint32_t> vertices(s_count);
  for (uint32_t s = 0; s < s_count; ++s) vertices[s] = g.representative[subset[s]];
  // A subset of every vertex in order (the whole mesh without seams) is the
  // input itself: no copy of its frames (on a long window of a large mesh,
  // hundreds of megabytes held while the single-pass plans run beside it).
  bool whole = s_count == a.vertex_count;
  for (uint32_t s = 0; s < s_count && whole; ++s) whole = vertices[s] == s;
  Animation copy;
  if (!whole) copy = SubAnimation(a, vertices);
  const Animation& sub = whole ? a : copy;
  std::vector<AffineMap> inverses = FitAlignment(sub);
  for (AffineMap& map : inverses) {
    AffineMap inverse;
    map = InvertMap(map, &inverse) ? inverse : IdentityMap();
  }
  // Rows [first, first + count) of the aligned frames, centred on their
  // mean over time.
  const RowBlocks aligned_rows = [&](Eigen::Index first, Eigen::Index count, Eigen::MatrixXd* block) {
    const uint32_t v0 = uint32_t(first / 3), vertex_count = uint32_t(count / 3);
    block->resize(count, m);
    std::vector<double> frame(static_cast<size_t>(count));
    for (uint32_t f = 0; f < m; ++f) {
      ApplyMap(inverses[f], sub.Frame(f) + size_t(3) * v0, vertex_count, frame.data());
      block->col(f) = Eigen::Map<Eigen::VectorXd>(frame.data(), count);
    }
    block->colwise() -= block->rowwise().mean().eval();
  };
  const Eigen::Index rows = 3 * Eigen::Index(s_count);
  // Large subsets (3N x M beside the encoder's other copies) a block of
  // rows at a time; smaller ones whole, as the Gram matrix on the smaller
  // side needs (and as their files were made before).
  const Eigen::Index block_rows = 3 * (o.analysis_block_rows / 3);
  const bool blocked = block_rows > 0 && rows > block_rows && m <= rows;
  Eigen::MatrixXd y;
  if (!blocked) aligned_rows(0, rows, &y);
  GramPca pca = blocked ? BlockedGramPca(rows, m, aligned_rows, o.max_analysis_bases, block_rows)
                        : ComputeGramPca(y, o.max_analysis_bases);

  MotionAnalysis r;
  r.neighbours.assign(s_count, {});
  r.similarity.assign(s_count, {});
  r.complexity.assign(s_count, 0.0);
  for (uint32_t s = 0; s < s_count; ++s)
    for (uint32_t nb : g.neighbours[subset[s]])
      if (local[nb] != UINT32_MAX) r.neighbours[s].push_back(local[nb]);

  const double total = pca.Residual(0);
  int l = 0;
  while (l < pca.rank && l < o.max_analysis_bases && pca.Residual(l) > (1 - o.analysis_energy) * total) ++l;
  r.analysis_bases = l;
  if (l == 0) {  // nothing moves (after alignment): one part, every edge alike
    for (uint32_t s = 0; s < s_count; ++s) r.similarity[s].assign(r.neighbours[s].size(), 1.0);
    return r;
  }
  Eigen::MatrixXd u = blocked ? BlockedSpatialBases(rows, aligned_rows, pca, l, block_rows) : SpatialBases(y, pca, l);
  // Range of each eigenvector's coefficient a_j(k) = sigma_j v_kj over time.
  std::vector<double> range(static_cast<size_t>(l));
  for (int j = 0; j < l; ++j) {
    Eigen::VectorXd aj = pca.time.col(j) * std::sqrt(pca.energy(j));
    range[size_t(j)] = aj.maxCoeff() - aj.minCoeff();
  }
  const double delta_c = o.complexity_threshold * diagonal;

  // Eqs. 3-4: count the eigenvectors a vertex needs, less one per correlated pair.
  std::vector<double> raw(s_count);
  std::vector<int> counted;
  for (uint32_t s = 0; s < s_count; ++s) {
    counted.clear();
    for (int j = 0; j < l; ++j)
      if (range[size_t(j)] * u.block<3, 1>(3 * s, j).norm() >= delta_c) counted.push_back(j);
    int c = int(counted.size());
    for (size_t p = 0; p < counted.size(); ++p)
      for (size_t q = p + 1; q < counted.size(); ++q) {
        Eigen::Vector3d ep = u.block<3, 1>(3 * s, counted[p]), eq = u.block<3, 1>(3 * s, counted[q]);
        double cosine = std::abs(ep.dot(eq)) / (ep.norm() * eq.norm());
        if (cosine > o.correlation_threshold) --c;
      }
    raw[s] = counted.empty() ? 0 : std::max(1, c);
  }
  for (uint32_t s = 0; s < s_count; ++s) {  // one-ring average
    double sum = raw[s];
    for (uint32_t nb : r.neighbours[s]) sum += raw[nb];
    r.complexity[s] = sum / double(1 + r.neighbours[s].size());
  }

  // Eq. 5: mean cosine of the vertices' eigen-information, damped where
  // their complexities differ.
  const double tiny = 1e-12;
  for (uint32_t s = 0; s < s_count; ++s) {
    for (uint32_t t : r.neighbours[s]) {
      double cosines = 0;
      for (int j = 0; j < l; ++j) {
        Eigen::Vector3d es = u.block<3, 1>(3 * s, j), et = u.block<3, 1>(3 * t, j);
        double ns = es.norm(), nt = et.norm();
        if (ns < tiny && nt < tiny) cosines += 1;  // neither moves in this mode
        else if (ns >= tiny && nt >= tiny) cosines += es.dot(et) / (ns * nt);
      }
      const double ci = r.complexity[s] + o.epsilon, cj = r.complexity[t] + o.epsilon;
      r.similarity[s].push_back(cosines / l * 4 * ci * cj / ((ci + cj) * (ci + cj)));
    }
  }
  return r;
}

}  // namespace mpca::enc
