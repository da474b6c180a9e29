#include "codec/enc/enc_mesh_graph.h"

#include "codec/common/metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace mpca::enc {
namespace {

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t Find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void Join(uint32_t a, uint32_t b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

bool SameTrajectory(const Animation& a, uint32_t i, uint32_t j, double tol) {
  for (uint32_t f = 0; f < a.frame_count; ++f) {
    const float* p = a.Frame(f);
    for (int c = 0; c < 3; ++c)
      if (std::abs(double(p[3 * i + uint32_t(c)]) - p[3 * j + uint32_t(c)]) > tol) return false;
  }
  return true;
}

}  // namespace

MeshGraph BuildWeldedGraph(const Animation& a) { return BuildMeshGraph(a, 1e-5 * BoundingDiagonal(a)); }

MeshGraph BuildMeshGraph(const Animation& a, double tol) {
  const uint32_t n = a.vertex_count;
  UnionFind weld(n);
  // Sweep in x of the first frame: only vertices within tol in x can match.
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  const float* p0 = a.Frame(0);
  std::sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) { return p0[3 * x] < p0[3 * y]; });
  for (size_t s = 0; s < n; ++s)
    for (size_t t = s + 1; t < n && p0[3 * order[t]] - p0[3 * order[s]] <= tol; ++t)
      if (weld.Find(order[s]) != weld.Find(order[t]) && SameTrajectory(a, order[s], order[t], tol))
        weld.Join(order[s], order[t]);

  MeshGraph g;
  g.group_of.assign(n, 0);
  std::vector<uint32_t> group_index(n, UINT32_MAX);
  for (uint32_t v = 0; v < n; ++v) {
    uint32_t root = weld.Find(v);
    if (group_index[root] == UINT32_MAX) {
      group_index[root] = uint32_t(g.representative.size());
      g.representative.push_back(v);
      g.members.emplace_back();
    }
    g.group_of[v] = group_index[root];
    g.members[g.group_of[v]].push_back(v);
  }
  g.neighbours.assign(g.group_count(), {});
  for (size_t t = 0; t + 2 < a.triangles.size(); t += 3)
    for (int e = 0; e < 3; ++e) {
      uint32_t x = g.group_of[a.triangles[t + size_t(e)]], y = g.group_of[a.triangles[t + size_t((e + 1) % 3)]];
      if (x == y) continue;
      g.neighbours[x].push_back(y);
      g.neighbours[y].push_back(x);
    }
  UnionFind components(g.group_count());
  for (uint32_t x = 0; x < g.group_count(); ++x) {
    auto& list = g.neighbours[x];
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    for (uint32_t y : list) components.Join(x, y);
  }
  g.component.assign(g.group_count(), 0);
  std::vector<uint32_t> id(g.group_count(), UINT32_MAX);
  for (uint32_t x = 0; x < g.group_count(); ++x) {
    uint32_t r = components.Find(x);
    if (id[r] == UINT32_MAX) id[r] = g.component_count++;
    g.component[x] = id[r];
  }
  return g;
}

}  // namespace mpca::enc
