// Predictor 3 (mesh) of a quantized array (spec/mpca_format.md, section 3):
// element j of a run over a vertex list is predicted by the rounded mean of
// the values of its *earlier neighbours*, the elements j' < j whose vertices
// share a triangle edge with j's vertex, each counted once.
//
// Shared by the encoder and the decoder so that both predict alike. Nothing
// here allocates (the decoder draws every byte from its caller's allocator):
// callers size the arrays. The mesh's adjacency is built once; each vertex
// list (a part) only maps input vertices to its elements, so a file of many
// parts costs the sum of its parts' neighbourhoods, never parts x mesh.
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

// The prediction of element j (input vertex `vertex`) of a run whose
// elements 0 .. j-1 hold `values`: with S the sum of its earlier
// neighbours' values and c their count, floor((S + floor(c / 2)) / c), the
// mean rounded half up (equal to floor((2 S + c) / (2 c)); exact in 64 bits,
// as |S| <= 2^31 c and c < 2^32), taken modulo 2^32. With no earlier
// neighbour, `previous` (the value of element j - 1, 0 for the first).
// `local[u]` is the element of input vertex u, or kNotInList; null: the
// list is every vertex in input order.
inline uint32_t MeshPrediction(const int32_t* values, const uint32_t* offsets, const uint32_t* indices,
                               const uint32_t* local, uint32_t vertex, uint32_t j, uint32_t previous) {
  int64_t sum = 0, c = 0;
  for (uint32_t at = offsets[vertex]; at < offsets[vertex + 1]; ++at) {
    const uint32_t element = local ? local[indices[at]] : indices[at];
    if (element < j) sum += values[element], ++c;  // kNotInList is never < j
  }
  if (c == 0) return previous;
  const int64_t num = sum + c / 2;
  int64_t q = num / c;
  if (num % c != 0 && num < 0) --q;  // toward minus infinity
  return uint32_t(uint64_t(q));
}

}  // namespace mpca
