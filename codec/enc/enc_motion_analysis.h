// Motion analysis of the seed paper (Lee, Lin, Yan & Lin 2005), on welded
// vertex groups: per-vertex motion complexity (Eqs. 3-4, then one-ring
// averaging) and per-edge motion similarity (Eq. 5), from a PCA of the
// aligned sequence.
#pragma once
#include <vector>

#include "codec/common/animation.h"
#include "codec/enc/enc_mesh_graph.h"
#include "codec/enc/enc_pca.h"

namespace mpca::enc {

struct MotionOptions {
  double complexity_threshold = 0.01;  // delta_c, as a fraction of the bbox diagonal
  double correlation_threshold = 0.9;  // lambda_c
  double epsilon = 0.5;                // epsilon of Eq. 5
  double analysis_energy = 0.99;       // L: eigenvectors explaining this share of motion energy
  int max_analysis_bases = 24;
  double grow_threshold = 0.8;         // a vertex joins a part above this similarity
  // > 0: the grow threshold is instead this quantile of the analysed
  // subset's own edge similarities, so that it adapts to the mesh (a
  // connected character whose similarities all exceed 0.8 still splits).
  double grow_quantile = 0;
  // Codec only: try several settings (these thresholds, and quantile ones)
  // and keep the decomposition with the least estimated rate. Cleared when
  // a user sets a threshold by hand.
  bool adaptive = true;
  double merge_threshold = 0.5;        // fragments join the most similar neighbour above this
  double min_part_fraction = 0.05;    // parts under this share of the vertices are fragments (codec; mpca-seg uses 0.02)
  double split_fraction = 0.3;         // third pass: parts over this share are decomposed again
  // Subsets with more coordinates than this are analysed this many rows
  // at a time (memory: no whole 3N x M copy); 0: always whole. The result
  // differs by rounding only; tests compare the two.
  Eigen::Index analysis_block_rows = kRowBlock;
};

struct MotionAnalysis {
  std::vector<double> complexity;               // per group of the subset, smoothed
  std::vector<std::vector<double>> similarity;  // per group, one per neighbour in the subset
  std::vector<std::vector<uint32_t>> neighbours;  // subset-local neighbour indices
  int analysis_bases = 0;                       // L
};

// Analyses the groups in `subset` (all groups when empty), in their own
// aligned frame. `diagonal` scales delta_c.
MotionAnalysis AnalyseMotion(const Animation& animation, const MeshGraph& graph,
                             const std::vector<uint32_t>& subset, double diagonal,
                             const MotionOptions& options);

}  // namespace mpca::enc
