// Decomposition into parts that move alike: region growing on motion
// similarity inside each connected component, fragment merging, and a
// third pass that splits large parts by their own motion analysis.
#pragma once
#include <future>
#include <mutex>
#include <vector>

#include "codec/enc/enc_mesh_graph.h"
#include "codec/enc/enc_motion_analysis.h"

namespace mpca::enc {

struct Segmentation {
  std::vector<uint32_t> part_of_group;
  std::vector<uint32_t> part_of_vertex;  // input vertex order
  uint32_t part_count = 0;
  std::vector<double> complexity;        // per input vertex (first pass)
  MotionAnalysis analysis;               // first pass, over all groups
};

// Motion analyses already made, by subset: the codec segments one mesh
// under several growing settings, and the analyses (of the whole mesh, of
// each component, of parts that come out alike) do not depend on them.
// Thread-safe: a subset asked for while another thread analyses it waits
// for that result instead of repeating it.
class AnalysisCache {
 public:
  MotionAnalysis Analyse(const Animation& animation, const MeshGraph& graph, const std::vector<uint32_t>& subset,
                         double diagonal, const MotionOptions& options);

 private:
  struct Entry {
    std::vector<uint32_t> subset;
    double thresholds[4];  // the analysis options the entry was made with
    int max_bases;
    Eigen::Index block_rows;  // rounding differs by the blocking: part of the key
    std::shared_future<MotionAnalysis> analysis;
  };
  std::mutex mutex_;
  std::vector<Entry> entries_;
};

// passes: 1 = one part; 2 = components, growing and merging; 3 = also
// split parts over options.split_fraction of the vertices. `cache` may be
// shared between calls on the same animation and graph.
Segmentation Segment(const Animation& animation, const MeshGraph& graph, const MotionOptions& options,
                     int passes, AnalysisCache* cache = nullptr);

}  // namespace mpca::enc
