// Predictor 3 (mesh) of a quantized array (spec/mpca_format.md, section 3):
// element j of a run over a vertex list is predicted by the rounded mean of
// the values of its *earlier neighbours*, the elements j' < j whose vertices
// share a triangle edge with j's vertex, each counted once.
//
// Shared by the encoder and the decoder so that both predict alike. Nothing
// here allocates (the decoder draws every byte from its caller's allocator):
// callers size the arrays. The mesh's adjacency is built once; each part
// then builds its elements' lists of earlier neighbours once, which every
// run of its arrays reads; the work is bounded by kMaxMeshPredictionWork.
#pragma once
#include <algorithm>
#include <cstdint>

namespace mpca {

inline constexpr uint32_t kNotInList = 0xFFFFFFFFu;

// Entries `indices` needs for BuildAdjacency: two per triangle edge.
inline uint64_t AdjacencySlots(uint64_t triangle_count) { return 6 * triangle_count; }

// Each input vertex's distinct edge neighbours, ascending: vertex v's are
// indices[offsets[v] .. offsets[v + 1]). offsets holds vertex_count + 1
// entries, indices AdjacencySlots, cursor vertex_count (scratch). Triangle
// order and each triangle's first corner do not change the result (TOPO
// keeps the triangle set, not its order). Every index must be < vertex_count.
inline void BuildAdjacency(const uint32_t* triangles, uint64_t triangle_count, uint32_t vertex_count,
                           uint32_t* offsets, uint32_t* indices, uint32_t* cursor) {
  for (uint32_t v = 0; v <= vertex_count; ++v) offsets[v] = 0;
  auto each_edge = [&](auto&& visit) {
    for (uint64_t t = 0; t < triangle_count; ++t)
      for (int e = 0; e < 3; ++e) {
        const uint32_t a = triangles[3 * t + e], b = triangles[3 * t + (e + 1) % 3];
        if (a != b) visit(a, b), visit(b, a);
      }
  };
  each_edge([&](uint32_t a, uint32_t) { ++offsets[a + 1]; });
  for (uint32_t v = 0; v < vertex_count; ++v) offsets[v + 1] += offsets[v];
  for (uint32_t v = 0; v < vertex_count; ++v) cursor[v] = offsets[v];
  each_edge([&](uint32_t a, uint32_t b) { indices[cursor[a]++] = b; });
  // Sort each list and drop repeats (an edge of two triangles), compacting.
  uint32_t written = 0;
  for (uint32_t v = 0; v < vertex_count; ++v) {
    uint32_t* begin = indices + offsets[v];
    uint32_t* end = indices + offsets[v + 1];
    std::sort(begin, end);
    end = std::unique(begin, end);
    offsets[v] = written;
    for (uint32_t* p = begin; p < end; ++p) indices[written++] = *p;
  }
  offsets[vertex_count] = written;
}

// The work a decoder may spend on predictor 3 in one file, in neighbour
// visits (spec section 6): building each part's lists visits every edge of
// each of its vertices, and each predictor-3 run visits the part's lists
// once. Real files stay orders of magnitude below (a million-vertex mesh
// with 200 bases is about 2^31); the bound keeps a forged part table (a hub
// vertex in every part) from costing hours. Encoders write no file over it.
inline constexpr uint64_t kMaxMeshPredictionWork = uint64_t(1) << 32;

// Visits to build the lists of a part: the degrees of its vertices
// (`vertices` null: every vertex of the mesh, in order).
inline uint64_t PartListWork(const uint32_t* offsets, const uint32_t* vertices, uint32_t count) {
  uint64_t work = 0;
  for (uint32_t j = 0; j < count; ++j) {
    const uint32_t v = vertices ? vertices[j] : j;
    work += offsets[v + 1] - offsets[v];
  }
  return work;
}

// Element j's earlier neighbours, as element indices: into list_offsets
// (count + 1 entries) and, when list_indices is non-null, list_indices
// (list_offsets[count] entries; call once without to size it). `local[u]`
// is the element of input vertex u or kNotInList; `vertices` and `local`
// both null: every vertex in input order.
inline void BuildEarlierNeighbours(const uint32_t* offsets, const uint32_t* indices, const uint32_t* vertices,
                                   const uint32_t* local, uint32_t count, uint32_t* list_offsets,
                                   uint32_t* list_indices) {
  uint32_t written = 0;
  for (uint32_t j = 0; j < count; ++j) {
    list_offsets[j] = written;
    const uint32_t v = vertices ? vertices[j] : j;
    for (uint32_t at = offsets[v]; at < offsets[v + 1]; ++at) {
      const uint32_t element = local ? local[indices[at]] : indices[at];
      if (element >= j) continue;  // later, itself, or not in the list (kNotInList)
      if (list_indices) list_indices[written] = element;
      ++written;
    }
  }
  list_offsets[count] = written;
}

// Predictor 4 (welded mesh, version 8). PART's twins array gives each
// element j an offset t_j: 0, or element j is a copy of element j - t_j
// (a split vertex at a UV seam, whose values equal its twin's). An
// element's representative is itself when t_j = 0, else its twin's
// representative; `twin` must satisfy t_j <= j (t_0 = 0).
inline void Representatives(const uint32_t* twin, uint32_t count, uint32_t* rep) {
  for (uint32_t j = 0; j < count; ++j) rep[j] = twin[j] ? rep[j - twin[j]] : j;
}

// The elements of each representative s, itself first and then its copies
// ascending: members[member_offsets[s] .. member_offsets[s + 1]), empty for
// a copy. member_offsets holds count + 1 entries, members count.
inline void GroupMembers(const uint32_t* rep, uint32_t count, uint32_t* member_offsets, uint32_t* members) {
  for (uint32_t s = 0; s <= count; ++s) member_offsets[s] = 0;
  for (uint32_t j = 0; j < count; ++j) ++member_offsets[rep[j] + 1];
  for (uint32_t s = 0; s < count; ++s) member_offsets[s + 1] += member_offsets[s];
  // Filled with each group's start as its cursor, which leaves
  // member_offsets[s] at group s + 1's start: shifted back after.
  for (uint32_t j = 0; j < count; ++j) members[member_offsets[rep[j]]++] = j;
  for (uint32_t s = count; s > 0; --s) member_offsets[s] = member_offsets[s - 1];
  member_offsets[0] = 0;
}

// Each representative's *earlier welded neighbours*: the distinct
// representatives r < s of the elements whose vertices are edge
// neighbours of any member of s's group (copies have none). This is
// predictor 3's rule on the mesh with every group welded into one vertex.
// Lists and sizing as BuildEarlierNeighbours; `stamp` is count entries of
// scratch. The visits are the degrees of the part's vertices, as there.
inline void BuildWeldedNeighbours(const uint32_t* offsets, const uint32_t* indices, const uint32_t* vertices,
                                  const uint32_t* local, const uint32_t* rep, const uint32_t* member_offsets,
                                  const uint32_t* members, uint32_t count, uint32_t* stamp,
                                  uint32_t* list_offsets, uint32_t* list_indices) {
  for (uint32_t j = 0; j < count; ++j) stamp[j] = kNotInList;
  uint32_t written = 0;
  for (uint32_t s = 0; s < count; ++s) {
    list_offsets[s] = written;
    for (uint32_t m = member_offsets[s]; m < member_offsets[s + 1]; ++m) {
      const uint32_t i = members[m];
      const uint32_t v = vertices ? vertices[i] : i;
      for (uint32_t at = offsets[v]; at < offsets[v + 1]; ++at) {
        const uint32_t element = local ? local[indices[at]] : indices[at];
        if (element == kNotInList) continue;  // outside the part
        const uint32_t r = rep[element];
        if (r >= s || stamp[r] == s) continue;  // not earlier, or counted already
        stamp[r] = s;
        if (list_indices) list_indices[written] = r;
        ++written;
      }
    }
  }
  list_offsets[count] = written;
}

// The prediction of an element from the values of its c earlier
// neighbours (`neighbours`, element indices into `values`, the run's
// integers): with S their sum, floor((S + floor(c / 2)) / c), the mean
// rounded half up (equal to floor((2 S + c) / (2 c)); exact in 64 bits, as
// |S| <= 2^31 c and c < 2^32), taken modulo 2^32. With none, `previous`
// (the value of the element before, 0 for the first).
inline uint32_t MeshPrediction(const int32_t* values, const uint32_t* neighbours, uint32_t c, uint32_t previous) {
  if (c == 0) return previous;
  int64_t sum = 0;
  for (uint32_t i = 0; i < c; ++i) sum += values[neighbours[i]];
  const int64_t num = sum + int64_t(c / 2);
  // Floor division (toward minus infinity). Nearly every vertex has one to
  // six earlier neighbours: dividing by those as constants lets the
  // compiler multiply instead (a 64-bit division per value was a third of
  // opening a file). Same results.
  auto floor_div = [](int64_t n, int64_t d) { return n / d - (n % d != 0 && n < 0 ? 1 : 0); };
  int64_t q;
  switch (c) {
    case 1: q = num; break;
    case 2: q = floor_div(num, 2); break;
    case 3: q = floor_div(num, 3); break;
    case 4: q = floor_div(num, 4); break;
    case 5: q = floor_div(num, 5); break;
    case 6: q = floor_div(num, 6); break;
    default: q = floor_div(num, int64_t(c));
  }
  return uint32_t(uint64_t(q));
}

// Element j's prediction under predictor 3, or under predictor 4 with
// `rep` (the part's representatives; null without twins, where 4 is 3): a
// copy takes its representative's value, any other element the mean of its
// list (offsets/indices: the earlier or the earlier welded neighbours).
inline uint32_t ElementPrediction(const int32_t* values, const uint32_t* rep, const uint32_t* offsets,
                                  const uint32_t* indices, uint32_t j, uint32_t previous) {
  if (rep && rep[j] != j) return uint32_t(values[rep[j]]);
  return MeshPrediction(values, indices + offsets[j], offsets[j + 1] - offsets[j], previous);
}

}  // namespace mpca
