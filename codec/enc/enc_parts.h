// Part memberships: each part's vertices, widened by `band` rings of
// shared vertices across its borders, with blend weights that fall with
// the ring distance (a part's own vertices weigh most).
#pragma once
#include <vector>

#include "codec/enc/enc_mesh_graph.h"

namespace mpca::enc {

struct PartMembership {
  std::vector<uint32_t> vertices;  // input ids, welded groups together, then ascending
  std::vector<int32_t> weights;    // 1..255, per vertex
  size_t shared = 0;               // vertices also in another part
};

std::vector<PartMembership> BuildMemberships(const MeshGraph& graph, const std::vector<uint32_t>& part_of_group,
                                             uint32_t part_count, int band);

}  // namespace mpca::enc
