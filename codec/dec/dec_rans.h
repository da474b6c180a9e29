// Residual width 8 (spec/mpca_format.md, section 3.1): decodes a quantized
// array's rANS-coded zigzag codes.
#pragma once
#include <cstddef>
#include <cstdint>

#include "codec/common/rans_tokens.h"
#include "codec/dec/dec_memory.h"

namespace mpca::dec {

// What one width-8 array leaves for later arrays of its chunk (version 7):
// the tokens it coded, counted per mode 2 context whatever its mode.
struct RansTableSet {
  uint32_t counts[rans::kMaxContexts][rans::kTokenCount];
};

// Version 7: the table sets of the last rans::kTableSources width-8 arrays
// of one chunk, which a later array of the chunk may code with (mode 3);
// a ring allocated from `memory` at the first array, freed with the chunk.
struct RansHistory {
  explicit RansHistory(Memory& m) : memory(m) {}
  RansHistory(const RansHistory&) = delete;
  RansHistory& operator=(const RansHistory&) = delete;
  ~RansHistory() { Release(); }
  // Frees the ring once the chunk's arrays are decoded.
  void Release() {
    memory.Free(ring);
    ring = nullptr;
    count = 0;
  }
  Memory& memory;
  RansTableSet* ring = nullptr;
  uint64_t count = 0;  // width-8 arrays of the chunk so far
};

// Writes the runs x run_length codes of `packed` to `codes` (run-major).
// Any defect of the payload (a table that does not sum to 4096, a context
// or token without a table entry, a state out of range, bytes missing or
// left over, non-zero padding, mode 3 without `history` or naming an array
// it does not hold) is MPCA_ERROR_ENTROPY; scratch comes from `memory`.
// With `history` the array's counts are added to it; after a failed
// decode the history is not to be used again (the ring's next entry may be
// part written; every caller abandons the open).
mpca_status RansUnpack(const uint8_t* packed, size_t size, uint32_t runs, uint32_t run_length, Memory& memory,
                       uint32_t* codes, RansHistory* history = nullptr);

}  // namespace mpca::dec
