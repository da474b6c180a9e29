// Residual width 8 (spec/mpca_format.md, section 3.1): a quantized array's
// zigzag codes as rANS over per-context frequency tables.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "codec/common/rans_tokens.h"

namespace mpca::enc {

// What one width-8 array leaves for later arrays of its chunk: the tokens
// it coded, counted per mode 2 context (whatever mode it coded in).
struct RansTableSet {
  uint32_t counts[rans::kMaxContexts][rans::kTokenCount] = {};
  // The tables they give an array coded in mode 0, 1 and 2, and each
  // token's code length under them (made once, for every later array's
  // estimate).
  std::array<std::vector<std::array<uint32_t, rans::kTokenCount>>, rans::kModeCount> left;
  std::array<std::vector<std::array<double, rans::kTokenCount>>, rans::kModeCount> code_lengths;
};

// Version 7: what the last rans::kTableSources width-8 arrays of a chunk
// left, oldest first (WriteQuantizedArray drops the older ones).
struct RansHistory {
  std::vector<RansTableSet> sets;
  bool referenced = false;  // some array of the chunk reused a set (modes 3 to 5)
  // At a slow zstd level, width-8 winners stay width 8 instead of being
  // replaced by a smaller zstd array: the chunk then keeps the fast level's
  // chain of reused tables (StreamContents::keep_width8).
  bool keep_width8 = false;
};

// The width-8 `packed` bytes of `codes` (runs x run_length zigzag codes,
// run-major): the smallest of the one-table, seven- and 21-context codings
// and, with `history`, of coding with the tables one of its sets leaves, in
// any mode (modes 3 to 5). `used` receives what this array leaves for the
// ones after it (its own counts); *referenced whether it reused a set.
std::vector<uint8_t> RansPack(const std::vector<uint32_t>& codes, uint32_t runs, uint32_t run_length,
                              const RansHistory* history = nullptr, RansTableSet* used = nullptr,
                              bool* referenced = nullptr);

}  // namespace mpca::enc
