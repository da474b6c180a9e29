// TOPO chunk: triangle connectivity, coded by Draco.
#pragma once
#include <cstdint>

#include "codec/dec/dec_memory.h"

namespace mpca::dec {

// Decodes `size` bytes of TOPO payload into 3 * triangle_count indices, each
// checked to be below vertex_count, in an array from `memory` that the
// caller frees (allocated only once Draco has produced that many faces).
mpca_status DecodeTopology(const uint8_t* payload, uint32_t size, uint32_t vertex_count,
                           uint32_t triangle_count, Memory& memory, uint32_t** indices,
                           uint8_t* coder_out);

}  // namespace mpca::dec
