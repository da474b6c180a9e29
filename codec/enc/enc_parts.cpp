#include "codec/enc/enc_parts.h"

#include <algorithm>
#include <numeric>

namespace mpca::enc {

std::vector<PartMembership> BuildMemberships(const MeshGraph& g, const std::vector<uint32_t>& part_of_group,
                                             uint32_t part_count, int band) {
  const uint32_t groups = uint32_t(g.group_count());
  std::vector<PartMembership> parts(part_count);
  std::vector<int> distance(groups);
  std::vector<uint32_t> frontier, next;
  std::vector<uint32_t> memberships(groups, 0);
  std::vector<std::vector<std::pair<uint32_t, int32_t>>> group_lists(part_count);
  for (uint32_t q = 0; q < part_count; ++q) {
    // Breadth-first from the part over foreign groups, `band` rings deep.
    std::fill(distance.begin(), distance.end(), -1);
    frontier.clear();
    for (uint32_t x = 0; x < groups; ++x)
      if (part_of_group[x] == q) { distance[x] = 0; frontier.push_back(x); }
    for (int d = 1; d <= band; ++d) {
      next.clear();
      for (uint32_t x : frontier)
        for (uint32_t y : g.neighbours[x])
          if (distance[y] < 0) { distance[y] = d; next.push_back(y); }
      frontier.swap(next);
    }
    for (uint32_t x = 0; x < groups; ++x) {
      if (distance[x] < 0) continue;
      const int32_t w = distance[x] == 0 ? 255 : std::max(1, 255 * (band + 1 - distance[x]) / (band + 1));
      group_lists[q].push_back({x, w});
      ++memberships[x];
    }
  }
  for (uint32_t q = 0; q < part_count; ++q) {
    std::vector<std::pair<uint32_t, int32_t>> vertices;
    for (auto [x, w] : group_lists[q])
      for (uint32_t v : g.members[x]) vertices.push_back({v, w});
    // Vertices of one welded group side by side: split copies of a vertex
    // then cost almost nothing under the streams' delta predictors.
    std::sort(vertices.begin(), vertices.end(), [&](const auto& x, const auto& y) {
      return std::make_pair(g.group_of[x.first], x.first) < std::make_pair(g.group_of[y.first], y.first);
    });
    for (auto [v, w] : vertices) {
      parts[q].vertices.push_back(v);
      parts[q].weights.push_back(w);
      if (memberships[g.group_of[v]] > 1) ++parts[q].shared;
    }
  }
  return parts;
}

}  // namespace mpca::enc
