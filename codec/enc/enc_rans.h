// Residual width 8 (spec/mpca_format.md, section 3.1): a quantized array's
// zigzag codes as rANS over per-context frequency tables.
#pragma once
#include <cstdint>
#include <vector>

namespace mpca::enc {

// The width-8 `packed` bytes of `codes` (runs x run_length zigzag codes,
// run-major): the smaller of the one-table and the seven-context coding.
std::vector<uint8_t> RansPack(const std::vector<uint32_t>& codes, uint32_t runs, uint32_t run_length);

}  // namespace mpca::enc
