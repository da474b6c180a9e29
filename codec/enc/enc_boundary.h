// Boundary smoothing of a decomposition: the seed paper's Equation 6, as a
// relabelling of the vertices along part borders (spec/decomposition.md,
// "Boundary smoothing", derives it and says what differs from the paper).
#pragma once
#include <cstdint>
#include <vector>

#include "codec/common/animation.h"
#include "codec/enc/enc_mesh_graph.h"
#include "codec/enc/enc_segment.h"

namespace mpca::enc {

struct BoundaryOptions {
  int band = 4;              // rings around the first border a vertex may change part within
  double tolerance = 0.2;   // a vertex may join a part whose mean motion similarity to it is this much lower
  int max_passes = 20;
};

// Border length of a decomposition, dimensionless: the summed rest-pose
// length of mesh edges joining different parts over the square root of
// the surface area.
double BorderLength(const Animation& a, const std::vector<uint32_t>& part_of_vertex);

// Moves border vertices (welded groups) between the parts that meet there
// while that lowers the Eq. 6 cost of the cut, sum over cut edges of
// |c_f - c_g| / (1 + n_f . n_g) for the two faces f, g beside each edge
// (the paper's path through samples, on the mesh's dual), and the motion
// similarity allows it. Parts stay connected and none disappears.
// part_of_group and part_of_vertex of `seg` are updated.
void SmoothBoundaries(const Animation& a, const MeshGraph& g, Segmentation* seg, const BoundaryOptions& o = {});

}  // namespace mpca::enc
