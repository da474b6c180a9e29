// TOPO chunk payload: Draco-coded triangles. Two coders are tried and the
// smaller kept: Draco's sequential coder (keeps vertex and face order) and
// Edgebreaker with each point's input vertex id as its POSITION attribute
// (the remap travels inside Draco). Edgebreaker is used only when its decoded
// triangle set equals the input's (it drops degenerate faces).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mpca::enc {

struct TopologyChoice {
  std::vector<uint8_t> payload;
  uint8_t coder = 0;
  size_t sequential_bytes = 0, edgebreaker_bytes = 0;  // 0 = not tried or refused
};

TopologyChoice EncodeTopology(const std::vector<uint32_t>& triangles, uint32_t vertex_count);

// Triangles rotated so each starts at its smallest index, then sorted: two
// lists are the same surface with the same winding iff these are equal.
std::vector<uint32_t> CanonicalTriangles(const std::vector<uint32_t>& triangles);

}  // namespace mpca::enc
