// Residual width 8 (version 5): the zigzag codes of a quantized array coded
// with rANS over per-context frequency tables instead of zstd byte planes
// (spec/mpca_format.md, section 3.1). What the encoder and the decoder must
// agree on lives here: the token of a code, its extra bits, and the context
// an element is coded in.
//
// Why a token and extra bits: the codes of one array span many magnitudes
// but nearly all are small. Codes under 32 are their own token; a larger
// code is its bit length as a token, its lower bits sent raw (they are close
// to uniform), so the alphabet stays at 59 symbols and a table costs little.
//
// Why these contexts: zstd sees bytes; a residual's magnitude is predicted
// by its run's previous two magnitudes (file order is mostly mesh order: the
// mesh, vertex and time neighbours are the previous elements), which the
// bucket of their tokens' sum carries into seven tables (mode 1); and by the
// same element's magnitude in the run before (the same vertex's other
// coordinate or basis, the same frame's other component), three buckets of
// which split each of the seven (mode 2: 21 tables). On chickenCrossing's
// single-pass bases mode 2 measured 2.4 % under mode 1, tables included.
#pragma once
#include <algorithm>
#include <cstdint>

namespace mpca::rans {

inline constexpr uint32_t kProbBits = 12;
inline constexpr uint32_t kProbScale = 1u << kProbBits;  // every table sums to this
inline constexpr uint32_t kStateLow = 1u << 23;          // state lies in [kStateLow, 2^31)
inline constexpr uint32_t kDirectTokens = 32;            // codes 0..31 are their own token
inline constexpr uint32_t kTokenCount = 59;              // 32 + bit lengths 6..32
inline constexpr uint32_t kModeCount = 3;  // mode 0: one table; 1: seven by the run's neighbours; 2: 21, also by the run before
inline constexpr uint32_t kMaxContexts = 21;
// A table's `used` byte of 255: the context codes with the previous
// context's table (contexts that do not pay for a table of their own).
inline constexpr uint8_t kSharedTable = 255;

// Version 7 (modes 3 to 5): an array codes, in the contexts of mode 0, 1
// or 2, with the tables one of the last kTableSources width-8 arrays of its
// chunk left (HistoryTable of that array's token counts) instead of its own.
// Why: a file of many parts has many small arrays of like statistics (the
// parts' maps, means, bases), whose own tables measured 7 % of
// chickenCrossing at 0.1 %; tables made from the counts an earlier array
// leaves cost a mode and a source byte, and follow each array's statistics
// along the chunk.
inline constexpr uint8_t kReferenceMode = 3;  // modes 3, 4, 5: contexts of mode 0, 1, 2
inline constexpr uint32_t kTableSources = 16;

// Frequencies summing to kProbScale from `counts` (some nonzero; each
// below 2^50): each token its share of kProbScale rounded down, at least 1
// where its count is nonzero; what is left over goes to the most frequent
// token, and what is over is taken one at a time from the tokens in order of
// decreasing count that have more than 1, round and round. Ties in that
// order go to the lower token. The encoder's own tables are made this way,
// and (version 7) both sides make each array's history tables this way.
template <typename F>
void NormalizeCounts(const uint64_t* counts, F* freq) {
  uint64_t total = 0;
  for (uint32_t t = 0; t < kTokenCount; ++t) total += counts[t];
  int64_t sum = 0;
  // Most tokens of a table left for later arrays share one count (none
  // seen): one 64-bit division for each run of equal counts.
  uint64_t last_count = 0, share = 0;
  for (uint32_t t = 0; t < kTokenCount; ++t) {
    if (counts[t] != last_count) last_count = counts[t], share = counts[t] * kProbScale / total;
    freq[t] = F(counts[t] == 0 ? 0 : share > 0 ? share : 1);
    sum += int64_t(freq[t]);
  }
  int64_t diff = int64_t(kProbScale) - sum;
  if (diff > 0) {
    uint32_t most = 0;  // the first of the largest counts
    for (uint32_t t = 1; t < kTokenCount; ++t)
      if (counts[t] > counts[most]) most = t;
    freq[most] = F(freq[most] + uint32_t(diff));
    return;
  }
  // Tokens at 1 are passed over by the round, so only those above 1 are
  // put in order (by insertion, stable: a decoder does this per context of
  // every array that reuses tables, and most tokens sit at 1).
  uint32_t order[kTokenCount], n = 0;
  for (uint32_t t = 0; t < kTokenCount; ++t) {
    if (freq[t] <= 1) continue;
    uint32_t k = n++;
    for (; k > 0 && counts[order[k - 1]] < counts[t]; --k) order[k] = order[k - 1];
    order[k] = t;
  }
  // At most 59 tokens of at least 1 each always fit in 4096, so the round
  // always finds a token above 1.
  for (uint32_t i = 0; diff < 0; i = (i + 1) % n)
    if (freq[order[i]] > 1) freq[order[i]] = F(freq[order[i]] - 1), ++diff;
}

// Version 7: a table an array leaves for later arrays of its chunk, from
// `counts`, its tokens counted over the mode 2 contexts that make up one
// context of the reusing array's mode: NormalizeCounts of kHistoryWeight x
// count + 1 for every token, so that every context has a table and tokens
// the earlier array did not have can still be coded. The weight measured
// best of 4, 8, 16 and 32 on chickenCrossing at 0.1 % and 0.5 %.
inline constexpr uint64_t kHistoryWeight = 8;
template <typename F>
void HistoryTable(const uint64_t* counts, F* freq) {
  uint64_t weighted[kTokenCount];
  for (uint32_t t = 0; t < kTokenCount; ++t) weighted[t] = kHistoryWeight * counts[t] + 1;
  NormalizeCounts(weighted, freq);
}

// Bit length of z > 0.
inline uint32_t BitLength(uint32_t z) {
#if defined(__GNUC__) || defined(__clang__)
  return 32 - uint32_t(__builtin_clz(z));
#else
  uint32_t b = 0;
  while (z) ++b, z >>= 1;
  return b;
#endif
}

inline uint32_t TokenOf(uint32_t z) { return z < kDirectTokens ? z : 26 + BitLength(z); }
// Extra bits after a token, and the code they complete.
inline uint32_t ExtraBits(uint32_t token) { return token < kDirectTokens ? 0 : token - 27; }
inline uint32_t CodeOf(uint32_t token, uint32_t extra) {
  return token < kDirectTokens ? token : (1u << (token - 27)) + extra;
}

inline uint32_t ContextCount(uint32_t mode) { return mode == 0 ? 1 : mode == 1 ? 7 : 21; }

// Context of an element from the tokens of the two elements before it in
// its run (`previous`, `before`) and of the element at the same position of
// the run before (`above`), each 0 where there is none: always 0 in mode 0.
// `near` of a sum s of the two clamped tokens: s up to 2, then 3 (3-4), 4
// (5-7), 5 (8-11), 6 (12-30); and the class of `above`: 0, 1 (1-2), 2.
// Counted by comparisons, not branched on: the decoder computes one per
// element.
inline uint32_t NearContext(uint32_t previous, uint32_t before) {
  const uint32_t s = (previous < 15 ? previous : 15) + (before < 15 ? before : 15);
  return (s < 3 ? s : 3) + (s >= 5) + (s >= 8) + (s >= 12);
}
inline uint32_t AboveClass(uint32_t above) { return uint32_t(above >= 1) + uint32_t(above >= 3); }
inline uint32_t ContextOf(uint32_t mode, uint32_t previous, uint32_t before, uint32_t above) {
  if (mode == 0) return 0;
  const uint32_t near = NearContext(previous, before);
  if (mode == 1) return near;
  return near + 7 * AboveClass(above);
}

// An element's context in `mode` from its mode 2 context (mode 1's is the
// `near` part above, mode 0's always 0): what lets the encoder count every
// mode in one pass.
inline uint32_t ContextInMode(uint32_t mode, uint32_t mode2_context) {
  return mode == 0 ? 0 : mode == 1 ? mode2_context % 7 : mode2_context;
}

// Version 7: the table that an array's counts (`counts[c][t]`, per mode 2
// context c) leave for context d of an array coded in `mode`: the counts of
// the mode 2 contexts that fall into d, summed in 64 bits, through
// HistoryTable (spec 3.1, "Tables left for later arrays").
template <typename F>
void LeftTable(const uint32_t (*counts)[kTokenCount], uint32_t mode, uint32_t d, F* freq) {
  uint64_t merged[kTokenCount] = {};
  for (uint32_t c = 0; c < kMaxContexts; ++c)
    if (ContextInMode(mode, c) == d)
      for (uint32_t t = 0; t < kTokenCount; ++t) merged[t] += counts[c][t];
  HistoryTable(merged, freq);
}

}  // namespace mpca::rans
