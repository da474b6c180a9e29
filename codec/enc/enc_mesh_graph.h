// The surface as the motion analysis walks it: vertices welded where their
// whole trajectories coincide (glTF exporters split vertices along UV and
// normal seams, which cuts index connectivity into pieces), the edges
// between welded vertices, and connected components.
#pragma once
#include <cstdint>
#include <vector>

#include "codec/common/animation.h"

namespace mpca::enc {

struct MeshGraph {
  std::vector<uint32_t> group_of;               // input vertex -> welded group
  std::vector<uint32_t> representative;         // group -> one input vertex
  std::vector<std::vector<uint32_t>> members;   // group -> input vertices
  std::vector<std::vector<uint32_t>> neighbours;  // group -> adjacent groups, sorted
  std::vector<uint32_t> component;              // group -> component id
  uint32_t component_count = 0;
  size_t group_count() const { return representative.size(); }
};

// Welds vertices whose positions agree within `tolerance` in every frame.
MeshGraph BuildMeshGraph(const Animation& animation, double tolerance);

// The graph the motion analysis uses: trajectories welded where they agree
// to 1e-5 of the bounding-box diagonal (../shared/corpus/README.md's rule).
MeshGraph BuildWeldedGraph(const Animation& animation);

}  // namespace mpca::enc
