// Decomposition into parts that move alike: region growing on motion
// similarity inside each connected component, fragment merging, and a
// third pass that splits large parts by their own motion analysis.
#pragma once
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

// passes: 1 = one part; 2 = components, growing and merging; 3 = also
// split parts over options.split_fraction of the vertices.
Segmentation Segment(const Animation& animation, const MeshGraph& graph, const MotionOptions& options,
                     int passes);

}  // namespace mpca::enc
