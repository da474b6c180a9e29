#include "codec/enc/enc_rans.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <numeric>
#include <stdexcept>

#include "codec/common/rans_tokens.h"

namespace mpca::enc {
namespace {

using namespace rans;

using Table = std::array<uint32_t, kTokenCount>;

// Counts scaled to sum to kProbScale, every used token at least 1 (the
// remainder to or from the most frequent tokens, where it changes the code
// length least).
Table Normalize(const Table& counts) {
  uint64_t wide[kTokenCount];
  bool any = false;
  for (uint32_t s = 0; s < kTokenCount; ++s) wide[s] = counts[s], any |= counts[s] != 0;
  Table f{};
  if (any) NormalizeCounts(wide, f.data());
  return f;
}

// A frequency (at most 4096): one byte under 128, else two, low seven bits first.
void Frequency(std::vector<uint8_t>& out, uint32_t f) {
  if (f >= 0x80) out.push_back(uint8_t(f | 0x80)), f >>= 7;
  out.push_back(uint8_t(f));
}

// The coded bits of `counts` under the scaled frequencies `freq`, plus
// its table's bytes: what a mode is chosen by, without coding it.
double CostBits(const Table& counts, const Table& freq) {
  double bits = 8;  // `used`
  for (uint32_t s = 0; s < kTokenCount; ++s) {
    if (freq[s]) bits += freq[s] < 0x80 ? 8 : 16;
    if (counts[s]) bits -= double(counts[s]) * std::log2(double(freq[s]) / kProbScale);
  }
  return bits;
}

struct Tokens {
  std::vector<uint8_t> token, context;  // context in mode 2 (mode 1's is its remainder by 7)
  std::vector<Table> counts;            // per mode 2 context
  uint64_t extra_bits = 0;
};

Tokens Tokenize(const std::vector<uint32_t>& codes, uint32_t runs, uint32_t run_length) {
  Tokens t;
  t.token.resize(codes.size());
  t.context.resize(codes.size());
  t.counts.assign(ContextCount(2), Table{});
  for (uint32_t r = 0; r < runs; ++r) {
    uint32_t previous = 0, before = 0;
    for (uint32_t j = 0; j < run_length; ++j) {
      const size_t i = size_t(r) * run_length + j;
      const uint32_t token = TokenOf(codes[i]);
      const uint32_t above = r > 0 ? t.token[i - run_length] : 0;
      t.token[i] = uint8_t(token);
      t.context[i] = uint8_t(ContextOf(2, previous, before, above));
      ++t.counts[t.context[i]][token];
      t.extra_bits += ExtraBits(token);
      before = previous;
      previous = token;
    }
  }
  return t;
}

// A mode's tables: each context's frequencies, and whether it shares the
// previous context's table.
struct Tables {
  std::vector<Table> freq;
  std::vector<bool> shared;
  double bits = 0;  // estimated size of the tables and the coded tokens
};

// Contexts merged greedily into their predecessor's table wherever one
// table for both costs less than two.
Tables Plan(const std::vector<Table>& counts) {
  Tables t;
  Table group{};  // counts of the open group of contexts
  double group_bits = 0;
  for (size_t c = 0; c < counts.size(); ++c) {
    const Table own = Normalize(counts[c]);
    const double own_bits = CostBits(counts[c], own);
    bool merge = false;
    Table merged = group;
    double merged_bits = 0;
    if (c > 0) {
      for (uint32_t s = 0; s < kTokenCount; ++s) merged[s] += counts[c][s];
      merged_bits = CostBits(merged, Normalize(merged)) + 8;  // + the 255 byte
      merge = merged_bits < group_bits + own_bits;
    }
    if (merge) {
      group = merged;
      t.bits += merged_bits - group_bits;
      group_bits = merged_bits - 8;
      t.shared.push_back(true);
    } else {
      group = counts[c];
      group_bits = own_bits;
      t.bits += own_bits;
      t.shared.push_back(false);
    }
    t.freq.push_back(Table{});
    // Every context of a group codes with the group's final table.
    const Table table = Normalize(group);
    for (size_t k = c + 1; k-- > 0;) {
      t.freq[k] = table;
      if (!t.shared[k]) break;
    }
  }
  return t;
}

// How an array's tables are written: its own (modes 0 to 2, `freq` and
// `shared` from Plan), or those an earlier array left (modes 3 to 5,
// `source` arrays back, in `freq`).
struct Coding {
  uint32_t mode = 0;       // the context mode the elements are coded in
  uint32_t source = 0;     // 0: own tables
  std::vector<Table> freq;
  std::vector<bool> shared;  // own tables only
};

std::vector<uint8_t> Code(const std::vector<uint32_t>& codes, const Tokens& t, const Coding& coding) {
  const std::vector<Table>& freq = coding.freq;
  const uint32_t mode = coding.mode;
  const size_t count = codes.size();
  const uint32_t contexts = ContextCount(mode);
  std::vector<Table> start(contexts);
  std::vector<uint8_t> out;
  for (uint32_t c = 0; c < contexts; ++c) {
    uint32_t cum = 0;
    for (uint32_t s = 0; s < kTokenCount; ++s) start[c][s] = cum, cum += freq[c][s];
  }
  if (coding.source) {
    out.push_back(uint8_t(kReferenceMode + mode));
    out.push_back(uint8_t(coding.source));
  } else {
    out.push_back(uint8_t(mode));
    for (uint32_t c = 0; c < contexts; ++c) {
      if (coding.shared[c]) {
        out.push_back(kSharedTable);
        continue;
      }
      uint32_t used = 0;
      for (uint32_t s = 0; s < kTokenCount; ++s)
        if (freq[c][s]) used = s + 1;
      out.push_back(uint8_t(used));
      for (uint32_t s = 0; s < used; ++s) Frequency(out, freq[c][s]);
    }
  }
  // Extra bits, least significant first, in element order.
  const uint64_t raw_size = (t.extra_bits + 7) / 8;
  if (raw_size > UINT32_MAX) throw std::length_error("rANS extra bits over 4 GiB");
  for (int b = 0; b < 4; ++b) out.push_back(uint8_t(raw_size >> (8 * b)));
  const size_t raw_at = out.size();
  out.resize(raw_at + raw_size, 0);
  uint64_t bit = 0;
  for (size_t i = 0; i < count; ++i) {
    const uint32_t n = ExtraBits(t.token[i]);
    if (!n) continue;
    const uint32_t extra = codes[i] - (1u << n);
    for (uint32_t k = 0; k < n; ++k, ++bit) out[raw_at + bit / 8] |= uint8_t(((extra >> k) & 1) << (bit % 8));
  }
  // rANS runs backwards so that the decoder reads forwards; the bytes are
  // gathered reversed and flipped at the end.
  std::vector<uint8_t> reversed;
  reversed.reserve(count / 2 + 16);
  uint32_t x = kStateLow;
  for (size_t i = count; i-- > 0;) {
    const uint32_t c = ContextInMode(mode, t.context[i]);
    const uint32_t f = freq[c][t.token[i]], s = start[c][t.token[i]];
    const uint32_t x_max = ((kStateLow >> kProbBits) << 8) * f;
    while (x >= x_max) reversed.push_back(uint8_t(x)), x >>= 8;
    x = ((x / f) << kProbBits) + (x % f) + s;
  }
  for (int b = 3; b >= 0; --b) reversed.push_back(uint8_t(x >> (8 * b)));
  out.insert(out.end(), reversed.rbegin(), reversed.rend());
  return out;
}

// The tables `set` leaves for an array coded in `mode` (spec 3.1, modes
// 3 to 5), one per context of the mode.
std::vector<Table> LeftTables(const RansTableSet& set, uint32_t mode) {
  std::vector<Table> left(ContextCount(mode));
  for (uint32_t d = 0; d < left.size(); ++d) LeftTable(set.counts, mode, d, left[d].data());
  return left;
}

// Each token's code length in bits under `tables` (every token has a slot).
std::vector<std::array<double, kTokenCount>> CodeLengths(const std::vector<Table>& tables) {
  std::vector<std::array<double, kTokenCount>> bits(tables.size());
  for (size_t c = 0; c < tables.size(); ++c)
    for (uint32_t s = 0; s < kTokenCount; ++s) bits[c][s] = -std::log2(double(tables[c][s]) / kProbScale);
  return bits;
}

// The estimated bits of coding `counts` (per context of a mode) with the
// tables an earlier array left (their code lengths `bits`), the source
// byte included (the mode byte, as in Plan's estimates, is not).
double ReusedCost(const std::vector<Table>& counts, const std::vector<std::array<double, kTokenCount>>& bits) {
  double total = 8;
  for (size_t c = 0; c < counts.size(); ++c)
    for (uint32_t s = 0; s < kTokenCount; ++s) total += double(counts[c][s]) * bits[c][s];
  return total;
}

}  // namespace

std::vector<uint8_t> RansPack(const std::vector<uint32_t>& codes, uint32_t runs, uint32_t run_length,
                              const RansHistory* history, RansTableSet* used, bool* referenced) {
  if (codes.size() != size_t(runs) * run_length) throw std::logic_error("rANS codes do not match the shape");
  // Both modes' tables from one pass; only the cheaper mode is coded (its
  // size is its table's bytes plus the cost of its counts, to within the
  // state's and the renormalization's few bytes).
  const Tokens t = Tokenize(codes, runs, run_length);
  std::vector<Table> counts[kModeCount];
  for (uint32_t mode = 0; mode < kModeCount; ++mode) {
    counts[mode].assign(ContextCount(mode), Table{});
    for (uint32_t c = 0; c < ContextCount(2); ++c)
      for (uint32_t s = 0; s < kTokenCount; ++s) counts[mode][ContextInMode(mode, c)][s] += t.counts[c][s];
  }
  // The mode of least estimated size (CostBits counts every table's `used`
  // byte, an unused context's too); the first on a tie.
  uint32_t best = 0;
  Tables tables[kModeCount];
  for (uint32_t mode = 0; mode < kModeCount; ++mode) {
    tables[mode] = Plan(counts[mode]);
    if (tables[mode].bits < tables[best].bits) best = mode;
  }
  Coding coding;
  coding.mode = best;
  coding.freq = tables[best].freq;
  coding.shared = tables[best].shared;
  // Then the tables an earlier array left, in any mode, where that
  // estimate is smaller (the nearest array and the lower mode on a tie).
  double least = tables[best].bits;
  const size_t sets = history ? history->sets.size() : 0;
  for (size_t back = 1; back <= std::min<size_t>(sets, kTableSources); ++back) {
    const RansTableSet& set = history->sets[sets - back];
    for (uint32_t mode = 0; mode < kModeCount; ++mode) {
      const std::vector<Table>& left = set.left[mode];
      const double bits = ReusedCost(counts[mode], set.code_lengths[mode]);
      if (bits < least) {
        least = bits;
        coding.mode = mode;
        coding.source = uint32_t(back);
        coding.freq = left;
        coding.shared.clear();
      }
    }
  }
  if (used) {
    for (uint32_t c = 0; c < kMaxContexts; ++c) std::copy(t.counts[c].begin(), t.counts[c].end(), used->counts[c]);
    for (uint32_t mode = 0; mode < kModeCount; ++mode) {
      used->left[mode] = LeftTables(*used, mode);
      used->code_lengths[mode] = CodeLengths(used->left[mode]);
    }
  }
  if (referenced) *referenced = coding.source != 0;
  return Code(codes, t, coding);
}

}  // namespace mpca::enc
