// Quantized arrays: `runs` runs of `run_length` integers, each run with its
// own step, stored as an integer stream (spec/mpca_format.md, "Quantized
// array"). Decoding checks every size against the chunk before allocating.
#pragma once
#include <cstdint>

#include "codec/dec/dec_memory.h"
#include "format/byte_reader.h"

namespace mpca::dec {

// Reads a quantized array whose shape the header already fixed and writes
// out[r * run_length + i] = q * step[r] into `out` (runs * run_length floats).
mpca_status DecodeQuantizedArray(format::ByteReader& in, uint32_t runs, uint32_t run_length,
                                 Memory& memory, float* out);

// The checks of DecodeQuantizedArray that need no memory, on a copy of the
// reader: callers run it before allocating the array's destination, so
// counts a header forged without matching payload allocate nothing.
mpca_status CheckQuantizedArray(format::ByteReader in, uint32_t runs, uint32_t run_length);

}  // namespace mpca::dec
