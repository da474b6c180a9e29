// Quantized arrays: `runs` runs of `run_length` integers, each run with its
// own step, stored as an integer stream (spec/mpca_format.md, "Quantized
// array"). Decoding checks every size against the chunk before allocating.
#pragma once
#include <cstdint>

#include "codec/dec/dec_memory.h"
#include "format/byte_reader.h"

namespace mpca::dec {

// Each element's earlier neighbours (element indices) of an array over a
// part's vertices, for predictor 3 (codec/common/mesh_neighbours.h):
// element j's are indices[offsets[j] .. offsets[j + 1]).
struct MeshLists {
  const uint32_t* offsets = nullptr;
  const uint32_t* indices = nullptr;
};

// Reads a quantized array whose shape the header already fixed and writes
// out[r * run_length + i] = q * step[r] into `out` (runs * run_length floats).
// Predictor 3 is accepted only with `mesh` (a version 4 MEAN or BASE array).
mpca_status DecodeQuantizedArray(format::ByteReader& in, uint32_t runs, uint32_t run_length,
                                 Memory& memory, float* out, const MeshLists* mesh = nullptr);

// The checks of DecodeQuantizedArray that need no memory, on a copy of the
// reader: callers run it before allocating the array's destination, so
// counts a header forged without matching payload allocate nothing.
// `mesh_allowed`: predictor 3 is valid here.
mpca_status CheckQuantizedArray(format::ByteReader in, uint32_t runs, uint32_t run_length, bool mesh_allowed = false);

}  // namespace mpca::dec
