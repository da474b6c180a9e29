#include "codec/enc/enc_boundary.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>

namespace mpca::enc {
namespace {

Eigen::Vector3d Rest(const Animation& a, uint32_t v) {
  const float* p = a.positions.data() + 3 * size_t(v);
  return {p[0], p[1], p[2]};
}

// The Eq. 6 weight of each group edge: the dual segment between the
// centroids of the faces beside it, over 1 + the cosine of their normals.
std::map<std::pair<uint32_t, uint32_t>, double> DualWeights(const Animation& a, const MeshGraph& g) {
  struct Side {
    Eigen::Vector3d centroid, normal;
  };
  std::map<std::pair<uint32_t, uint32_t>, std::vector<Side>> faces;
  for (size_t t = 0; t + 2 < a.triangles.size(); t += 3) {
    const uint32_t v[3] = {a.triangles[t], a.triangles[t + 1], a.triangles[t + 2]};
    const Eigen::Vector3d p0 = Rest(a, v[0]), p1 = Rest(a, v[1]), p2 = Rest(a, v[2]);
    Eigen::Vector3d n = (p1 - p0).cross(p2 - p0);
    if (n.norm() > 0) n.normalize();
    const Side side{(p0 + p1 + p2) / 3, n};
    for (int k = 0; k < 3; ++k) {
      uint32_t x = g.group_of[v[k]], y = g.group_of[v[(k + 1) % 3]];
      if (x == y) continue;
      if (x > y) std::swap(x, y);
      faces[{x, y}].push_back(side);
    }
  }
  std::map<std::pair<uint32_t, uint32_t>, double> w;
  for (const auto& [edge, sides] : faces) {
    const Eigen::Vector3d mid = 0.5 * (Rest(a, g.representative[edge.first]) + Rest(a, g.representative[edge.second]));
    if (sides.size() == 1) {
      w[edge] = (sides[0].centroid - mid).norm() / 2;  // a mesh boundary edge: half a segment, flat
    } else {
      const double bend = 1 + sides[0].normal.dot(sides[1].normal);
      // Folded back on itself (bend 0): the most expensive place to cut.
      w[edge] = (sides[0].centroid - sides[1].centroid).norm() / std::max(bend, 1e-3);
    }
  }
  return w;
}

// Splits parts that came apart into pieces: all but each part's largest
// piece join the neighbouring part they share most edges with.
void Reconnect(const MeshGraph& g, std::vector<uint32_t>& part) {
  const uint32_t n = uint32_t(g.group_count());
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<int> piece(n, -1);
    std::vector<size_t> piece_size;
    std::vector<uint32_t> piece_part;
    for (uint32_t s = 0; s < n; ++s) {
      if (piece[s] >= 0) continue;
      const int id = int(piece_size.size());
      std::vector<uint32_t> stack{s};
      piece[s] = id;
      size_t size = 0;
      while (!stack.empty()) {
        const uint32_t x = stack.back();
        stack.pop_back();
        ++size;
        for (uint32_t y : g.neighbours[x])
          if (piece[y] < 0 && part[y] == part[x]) {
            piece[y] = id;
            stack.push_back(y);
          }
      }
      piece_size.push_back(size);
      piece_part.push_back(part[s]);
    }
    // The largest piece of each part (first on ties) keeps the label; a part
    // whose pieces are whole components is left alone.
    std::map<uint32_t, int> largest;
    for (int id = 0; id < int(piece_size.size()); ++id) {
      auto it = largest.find(piece_part[size_t(id)]);
      if (it == largest.end() || piece_size[size_t(id)] > piece_size[size_t(it->second)]) largest[piece_part[size_t(id)]] = id;
    }
    for (int id = 0; id < int(piece_size.size()); ++id) {
      if (largest[piece_part[size_t(id)]] == id) continue;
      std::map<uint32_t, size_t> shared;
      for (uint32_t x = 0; x < n; ++x)
        if (piece[x] == id)
          for (uint32_t y : g.neighbours[x])
            if (piece[y] != id) ++shared[part[y]];
      if (shared.empty()) continue;  // a component of its own
      uint32_t best = shared.begin()->first;
      for (const auto& [q, count] : shared)
        if (count > shared[best]) best = q;
      for (uint32_t x = 0; x < n; ++x)
        if (piece[x] == id) part[x] = best;
      changed = true;
    }
  }
}

}  // namespace

double BorderLength(const Animation& a, const std::vector<uint32_t>& part_of_vertex) {
  double cut = 0, area = 0;
  std::vector<std::pair<uint32_t, uint32_t>> cut_edges;
  for (size_t t = 0; t + 2 < a.triangles.size(); t += 3) {
    const uint32_t v[3] = {a.triangles[t], a.triangles[t + 1], a.triangles[t + 2]};
    area += 0.5 * (Rest(a, v[1]) - Rest(a, v[0])).cross(Rest(a, v[2]) - Rest(a, v[0])).norm();
    for (int k = 0; k < 3; ++k) {
      const uint32_t x = v[k], y = v[(k + 1) % 3];
      if (part_of_vertex[x] != part_of_vertex[y]) cut_edges.push_back({std::min(x, y), std::max(x, y)});
    }
  }
  // Each edge once, whether one face or two are beside it.
  std::sort(cut_edges.begin(), cut_edges.end());
  cut_edges.erase(std::unique(cut_edges.begin(), cut_edges.end()), cut_edges.end());
  for (const auto& [x, y] : cut_edges) cut += (Rest(a, x) - Rest(a, y)).norm();
  return area > 0 ? cut / std::sqrt(area) : 0;
}

void SmoothBoundaries(const Animation& a, const MeshGraph& g, Segmentation* seg, const BoundaryOptions& o) {
  const uint32_t n = uint32_t(g.group_count());
  std::vector<uint32_t>& part = seg->part_of_group;
  if (seg->part_count < 2 || part.size() != n || seg->analysis.neighbours.size() != n) return;
  const auto weights = DualWeights(a, g);
  auto weight = [&](uint32_t x, uint32_t y) {
    auto it = weights.find({std::min(x, y), std::max(x, y)});
    return it == weights.end() ? 0.0 : it->second;
  };
  // The band: groups within o.band rings of the first border.
  std::vector<int> ring(n, -1);
  std::vector<uint32_t> frontier;
  for (uint32_t x = 0; x < n; ++x)
    for (uint32_t y : g.neighbours[x])
      if (part[y] != part[x]) {
        ring[x] = 0;
        frontier.push_back(x);
        break;
      }
  for (int r = 1; r <= o.band; ++r) {
    std::vector<uint32_t> next;
    for (uint32_t x : frontier)
      for (uint32_t y : g.neighbours[x])
        if (ring[y] < 0) {
          ring[y] = r;
          next.push_back(y);
        }
    frontier.swap(next);
  }
  std::vector<size_t> size(seg->part_count, 0);
  for (uint32_t p : part) ++size[p];
  const std::vector<size_t> first_size = size;  // smoothing moves borders; it does not eat parts
  // Mean motion similarity of group x to its neighbours in part q.
  auto affinity = [&](uint32_t x, uint32_t q) {
    double sum = 0;
    int count = 0;
    const auto& nb = seg->analysis.neighbours[x];
    for (size_t e = 0; e < nb.size(); ++e)
      if (part[nb[e]] == q) {
        sum += seg->analysis.similarity[x][e];
        ++count;
      }
    return count ? sum / count : -INFINITY;
  };
  for (int pass = 0; pass < o.max_passes; ++pass) {
    int moved = 0;
    for (uint32_t x = 0; x < n; ++x) {
      if (ring[x] < 0) continue;
      const uint32_t from = part[x];
      if (size[from] <= 1 || 2 * size[from] <= first_size[from]) continue;
      uint32_t best = from;
      double best_gain = 1e-12;
      for (uint32_t y : g.neighbours[x]) {
        const uint32_t to = part[y];
        if (to == from || to == best) continue;
        // Cost change of the cut when x moves from `from` to `to`.
        double delta = 0;
        for (uint32_t z : g.neighbours[x]) delta += weight(x, z) * (double(part[z] != to) - double(part[z] != from));
        if (-delta > best_gain && affinity(x, to) >= affinity(x, from) - o.tolerance) {
          best_gain = -delta;
          best = to;
        }
      }
      if (best != from) {
        part[x] = best;
        --size[from];
        ++size[best];
        ++moved;
      }
    }
    if (moved == 0) break;
  }
  Reconnect(g, part);
  for (uint32_t v = 0; v < a.vertex_count; ++v) seg->part_of_vertex[v] = part[g.group_of[v]];
}

}  // namespace mpca::enc
