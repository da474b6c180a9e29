// Residual width 8 (spec/mpca_format.md, section 3.1): decodes a quantized
// array's rANS-coded zigzag codes.
#pragma once
#include <cstddef>
#include <cstdint>

#include "codec/dec/dec_memory.h"

namespace mpca::dec {

// Writes the runs x run_length codes of `packed` to `codes` (run-major).
// Any defect of the payload (a table that does not sum to 4096, a context
// or token without a table entry, a state out of range, bytes missing or
// left over, non-zero padding) is MPCA_ERROR_ENTROPY; scratch comes from
// `memory`.
mpca_status RansUnpack(const uint8_t* packed, size_t size, uint32_t runs, uint32_t run_length, Memory& memory,
                       uint32_t* codes);

}  // namespace mpca::dec
