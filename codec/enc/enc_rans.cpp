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

// Counts scaled to sum to kProbScale, every used token at least 1. The
// remainder goes to (or comes from) the most frequent tokens, where it
// changes the code length least.
Table Normalize(const Table& counts) {
  uint64_t total = 0;
  for (uint32_t c : counts) total += c;
  Table f{};
  if (total == 0) return f;
  int64_t sum = 0;
  for (uint32_t s = 0; s < kTokenCount; ++s) {
    if (!counts[s]) continue;
    f[s] = std::max<uint32_t>(1, uint32_t(uint64_t(counts[s]) * kProbScale / total));
    sum += f[s];
  }
  std::array<uint32_t, kTokenCount> order;
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return counts[a] > counts[b]; });
  int64_t diff = int64_t(kProbScale) - sum;
  f[order[0]] += diff > 0 ? uint32_t(diff) : 0;
  for (size_t i = 0; diff < 0; i = (i + 1) % kTokenCount) {
    // Taken one at a time round the most frequent: at most 59 tokens of at
    // least 1 each always fit in 4096.
    if (f[order[i]] > 1) --f[order[i]], ++diff;
  }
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

std::vector<uint8_t> Code(const std::vector<uint32_t>& codes, const Tokens& t, uint32_t mode, const Tables& tables) {
  const std::vector<Table>& freq = tables.freq;
  const size_t count = codes.size();
  const uint32_t contexts = ContextCount(mode);
  std::vector<Table> start(contexts);
  std::vector<uint8_t> out;
  out.push_back(uint8_t(mode));
  for (uint32_t c = 0; c < contexts; ++c) {
    if (tables.shared[c]) {
      out.push_back(kSharedTable);
      start[c] = start[c - 1];
      continue;
    }
    uint32_t used = 0;
    for (uint32_t s = 0; s < kTokenCount; ++s)
      if (freq[c][s]) used = s + 1;
    out.push_back(uint8_t(used));
    for (uint32_t s = 0; s < used; ++s) Frequency(out, freq[c][s]);
    uint32_t cum = 0;
    for (uint32_t s = 0; s < kTokenCount; ++s) start[c][s] = cum, cum += freq[c][s];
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

}  // namespace

std::vector<uint8_t> RansPack(const std::vector<uint32_t>& codes, uint32_t runs, uint32_t run_length) {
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
  return Code(codes, t, best, tables[best]);
}

}  // namespace mpca::enc
