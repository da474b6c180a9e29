#include "codec/dec/dec_rans.h"

#include "codec/common/rans_tokens.h"
#include "format/byte_reader.h"

#include <cstring>

namespace mpca::dec {
namespace {

using namespace rans;

// One context's table: each token's frequency and first slot (start[59] =
// 4096), and the token holding each 64th slot, from which a slot's token is
// the next few at most: a 64-byte index instead of one byte for each of the
// 4096 slots, which filling cost more than decoding on the small arrays of
// a file of many parts (version 7 codes them in up to 21 contexts).
constexpr uint32_t kBucketBits = 6;
struct Table {
  bool used = false;
  uint16_t freq[kTokenCount];
  uint16_t start[kTokenCount + 1];
  uint8_t first[kProbScale >> kBucketBits];
};

// The n (1 to 31) extra bits at bit `bit` of raw, least significant first
// (the caller checked that the n bits lie within raw): the five bytes that
// hold them read at once, or, near raw's end, those of them there are.
uint32_t ExtraBitsAt(const uint8_t* raw, uint32_t raw_size, uint64_t bit, uint32_t n) {
  const uint64_t at = bit / 8;
  uint64_t window = 0;
  if (at + 5 <= raw_size) {  // all five bytes there: no test per byte
    window = uint64_t(raw[at]) | uint64_t(raw[at + 1]) << 8 | uint64_t(raw[at + 2]) << 16 |
             uint64_t(raw[at + 3]) << 24 | uint64_t(raw[at + 4]) << 32;
  } else {
    for (uint32_t i = 0; i < 5 && at + i < raw_size; ++i) window |= uint64_t(raw[at + i]) << (8 * i);
  }
  return uint32_t((window >> (bit % 8)) & ((uint64_t(1) << n) - 1));
}

// The elements of a payload after its tables: the rANS state, the stream
// and the raw extra bits as RansUnpack found them.
struct Payload {
  const Table* tables;
  uint32_t x;
  const uint8_t* stream;
  size_t stream_size;
  const uint8_t* raw;
  uint32_t raw_size;
};

// Decodes every element in context mode `kMode`, counting each token per
// mode 2 context into `counted` when `kCount` (version 7). A template so
// that the per-element context needs no test of the mode. On success the
// final state, the stream bytes and the extra bits read are left in
// *x_end, *next_end and *bit_end for the caller's checks.
template <uint32_t kMode, bool kCount>
mpca_status DecodeElements(const Payload& p, uint32_t runs, uint32_t run_length, uint32_t* codes,
                           RansTableSet* counted, uint32_t* x_end, size_t* next_end, uint64_t* bit_end) {
  uint32_t x = p.x;
  size_t next = 0;
  uint64_t bit = 0;
  const uint64_t raw_bits = uint64_t(p.raw_size) * 8;
  for (uint32_t r = 0; r < runs; ++r) {
    uint32_t previous = 0, before = 0;
    const uint32_t* above_run = r > 0 ? codes + uint64_t(r - 1) * run_length : nullptr;
    uint32_t* out = codes + uint64_t(r) * run_length;
    for (uint32_t j = 0; j < run_length; ++j) {
      // The mode 2 context, which the counts need whatever the mode (the
      // element above is read only where one of them uses it); the mode's
      // own context follows from it.
      const uint32_t near = kMode == 0 && !kCount ? 0 : NearContext(previous, before);
      uint32_t c2 = near;
      if (kMode == 2 || kCount) {
        const uint32_t above = above_run ? TokenOf(above_run[j]) : 0;
        c2 = near + 7 * AboveClass(above);
      }
      const Table& t = p.tables[kMode == 0 ? 0 : kMode == 1 ? near : c2];
      if (!t.used) return MPCA_ERROR_ENTROPY;
      const uint32_t slot = x & (kProbScale - 1);
      uint32_t token = t.first[slot >> kBucketBits];
      while (slot >= t.start[token + 1]) ++token;  // stops by 58: start[59] = 4096 > slot
      // x < 2^31, so freq * (x >> 12) + slot - start < 2^31 too.
      x = uint32_t(t.freq[token]) * (x >> kProbBits) + slot - t.start[token];
      while (x < kStateLow) {
        if (next == p.stream_size) return MPCA_ERROR_ENTROPY;
        x = (x << 8) | p.stream[next++];
      }
      const uint32_t n = ExtraBits(token);
      uint32_t extra = 0;
      if (n) {
        if (raw_bits - bit < n) return MPCA_ERROR_ENTROPY;
        extra = ExtraBitsAt(p.raw, p.raw_size, bit, n);
        bit += n;
      }
      out[j] = CodeOf(token, extra);
      if (kCount) ++counted->counts[c2][token];
      before = previous;
      previous = token;
    }
  }
  *x_end = x;
  *next_end = next;
  *bit_end = bit;
  return MPCA_OK;
}

// A frequency: one byte under 128, else two (LEB128, low seven bits first).
bool Frequency(format::ByteReader& in, uint32_t* v) {
  const uint8_t low = in.U8();
  *v = low & 0x7F;
  if (!(low & 0x80)) return in.ok();
  const uint8_t high = in.U8();
  *v |= uint32_t(high) << 7;
  return in.ok() && high < 0x80;
}

// A mode's own tables (modes 0 to 2) into freq, checked.
mpca_status ReadTables(format::ByteReader& in, uint32_t contexts, uint16_t (*freq)[kTokenCount]) {
  for (uint32_t c = 0; c < contexts; ++c) {
    const uint8_t used = in.U8();
    if (!in.ok()) return MPCA_ERROR_ENTROPY;
    if (used == kSharedTable && c > 0) {
      for (uint32_t s = 0; s < kTokenCount; ++s) freq[c][s] = freq[c - 1][s];
      continue;
    }
    if (used > kTokenCount) return MPCA_ERROR_ENTROPY;
    uint32_t cum = 0;
    for (uint32_t s = 0; s < kTokenCount; ++s) {
      uint32_t f = 0;
      if (s < used && !Frequency(in, &f)) return MPCA_ERROR_ENTROPY;
      if (f > kProbScale - cum) return MPCA_ERROR_ENTROPY;
      freq[c][s] = uint16_t(f);
      cum += f;
    }
    if (used > 0 && cum != kProbScale) return MPCA_ERROR_ENTROPY;
  }
  return MPCA_OK;
}

}  // namespace

mpca_status RansUnpack(const uint8_t* packed, size_t size, uint32_t runs, uint32_t run_length, Memory& memory,
                       uint32_t* codes, RansHistory* history) {
  format::ByteReader in(packed, size);
  uint8_t mode = in.U8();
  if (!in.ok()) return MPCA_ERROR_ENTROPY;
  uint16_t freq[kMaxContexts][kTokenCount] = {};
  if (history && mode >= kReferenceMode && mode < kReferenceMode + kModeCount) {
    // Modes 3 to 5: the tables the array `source` width-8 arrays back in
    // the chunk left, for the contexts of mode 0 to 2.
    mode = uint8_t(mode - kReferenceMode);
    const uint8_t source = in.U8();
    if (!in.ok() || source == 0 || source > kTableSources || source > history->count) return MPCA_ERROR_ENTROPY;
    const RansTableSet& left = history->ring[(history->count - source) % kTableSources];
    for (uint32_t d = 0; d < ContextCount(mode); ++d) LeftTable(left.counts, mode, d, freq[d]);
  } else {
    if (mode >= kModeCount) return MPCA_ERROR_ENTROPY;
    if (mpca_status s = ReadTables(in, ContextCount(mode), freq); s != MPCA_OK) return s;
  }
  const uint32_t contexts = ContextCount(mode);
  Table tables[kMaxContexts];
  for (uint32_t c = 0; c < contexts; ++c) {
    Table& t = tables[c];
    uint32_t cum = 0;
    for (uint32_t s = 0; s < kTokenCount; ++s) {
      const uint32_t f = freq[c][s];
      t.freq[s] = uint16_t(f);
      t.start[s] = uint16_t(cum);
      // The 64th slots this token holds.
      for (uint32_t b = (cum + (1u << kBucketBits) - 1) >> kBucketBits; (b << kBucketBits) < cum + f; ++b)
        t.first[b] = uint8_t(s);
      cum += f;
    }
    t.start[kTokenCount] = uint16_t(cum);
    t.used = cum == kProbScale;  // what the checks above leave: 4096 or nothing
  }
  const uint32_t raw_size = in.U32();
  const uint8_t* raw = in.Take(raw_size);
  if (!in.ok()) return MPCA_ERROR_ENTROPY;
  const uint8_t* state = in.Take(4);
  if (!state) return MPCA_ERROR_ENTROPY;
  uint32_t x = uint32_t(state[0]) | uint32_t(state[1]) << 8 | uint32_t(state[2]) << 16 | uint32_t(state[3]) << 24;
  if (x < kStateLow || x >= 0x80000000u) return MPCA_ERROR_ENTROPY;
  // Version 7: the tokens coded, per mode 2 context, for the arrays after,
  // counted into the ring's next entry (the source's tables are made).
  RansTableSet* counted = nullptr;
  if (history) {
    if (!history->ring && !(history->ring = memory.Array<RansTableSet>(kTableSources))) return memory.status();
    counted = &history->ring[history->count % kTableSources];
    std::memset(counted, 0, sizeof *counted);
  }
  const Payload payload{tables, x, packed + in.position(), in.remaining(), raw, raw_size};
  size_t next = 0;
  uint64_t bit = 0;
  using Decode = mpca_status (*)(const Payload&, uint32_t, uint32_t, uint32_t*, RansTableSet*, uint32_t*, size_t*,
                                 uint64_t*);
  static constexpr Decode kDecode[2][kModeCount] = {
      {DecodeElements<0, false>, DecodeElements<1, false>, DecodeElements<2, false>},
      {DecodeElements<0, true>, DecodeElements<1, true>, DecodeElements<2, true>}};
  if (mpca_status s = kDecode[counted ? 1 : 0][mode](payload, runs, run_length, codes, counted, &x, &next, &bit);
      s != MPCA_OK)
    return s;
  // The encoder starts from kStateLow and writes no byte it does not need:
  // anything else is a damaged stream.
  if (x != kStateLow || next != payload.stream_size) return MPCA_ERROR_ENTROPY;
  if (raw_size != (bit + 7) / 8) return MPCA_ERROR_ENTROPY;
  if (bit % 8 && (raw[bit / 8] >> (bit % 8)) != 0) return MPCA_ERROR_ENTROPY;
  if (history) ++history->count;
  return MPCA_OK;
}

}  // namespace mpca::dec
