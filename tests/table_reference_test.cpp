// Version 7 table references (spec/mpca_format.md, section 3.1, modes 3 to
// 5): a width-8 array coded with the tables an earlier width-8 array of its
// chunk left, made from that array's token counts. The tables against the
// spec's formula worked out independently (a transcription of the spec's
// pseudo-code outside this code base gave the expected values); what a
// user relies on: a 7.0 file decodes to exactly the frames of the same
// encode without the references (a 6.0 file) and is smaller; each defect of
// the new fields is ENTROPY; every refused allocation fails cleanly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "codec/common/rans_tokens.h"
#include "codec/dec/dec_memory.h"
#include "codec/dec/dec_rans.h"
#include "codec/enc/decode_animation.h"
#include "codec/enc/enc_rans.h"
#include "codec/enc/enc_stream.h"
#include "codec/enc/enc_topology.h"
#include "codec/enc/encoder.h"
#include "corpus/families.h"
#include "corpus/generator.h"
#include "format/byte_reader.h"
#include "format/format_shared.h"
#include "io/file_util.h"
#include "mpca/mpca.h"
#include "tests/chunk_edit.h"
#include "tests/failing_allocator.h"
#include "tests/test_support.h"

using namespace mpca;

namespace {

std::vector<uint16_t> Left(const std::vector<uint64_t>& counts) {
  std::vector<uint16_t> freq(rans::kTokenCount);
  rans::HistoryTable(counts.data(), freq.data());
  return freq;
}

TEST(TableReferences, LeftTablesFollowTheSpecFormula) {
  std::vector<uint64_t> n(rans::kTokenCount, 0);
  // No counts: w = 1 each, floor(4096 / 59) = 69, the 25 left over to
  // token 0 (every w ties; the lower token first).
  std::vector<uint16_t> f = Left(n);
  EXPECT_EQ(f[0], 94);
  EXPECT_EQ(f[1], 69);
  EXPECT_EQ(f[58], 69);
  // 1000 and 10: shares 4026, 40 and 57 ones make 4123; the 27 over are
  // taken round the order (token 0, token 1, the ones skipped): 14 from
  // token 0, 13 from token 1.
  n[0] = 1000;
  n[1] = 10;
  f = Left(n);
  EXPECT_EQ(f[0], 4012);
  EXPECT_EQ(f[1], 27);
  EXPECT_EQ(f[2], 1);
  // A tie between tokens 2 and 5 (300 each): token 2 is first in the order,
  // so it gives up one more.
  n.assign(rans::kTokenCount, 0);
  n[5] = 300;
  n[2] = 300;
  n[40] = 7;
  f = Left(n);
  EXPECT_EQ(f[2], 1997);
  EXPECT_EQ(f[5], 1998);
  EXPECT_EQ(f[40], 45);
  EXPECT_EQ(f[0], 1);
  // Counts at 2^32 - 1: 8 N + 1 and w · 4096 need 64 bits.
  n.assign(rans::kTokenCount, 0);
  n[3] = 0xFFFFFFFFu;
  f = Left(n);
  EXPECT_EQ(f[3], 4038);
  EXPECT_EQ(f[0], 1);
  for (const auto& table : {f, Left(std::vector<uint64_t>(rans::kTokenCount, 0))}) {
    uint32_t sum = 0;
    for (uint16_t v : table) sum += v;
    EXPECT_EQ(sum, rans::kProbScale);
  }
}

// Two arrays worked out by hand from the spec. The first (mode 0, tokens 0
// and 1 at 2048 each, codes 1 then 0) leaves counts of token 1 in mode 2
// context 0 and token 0 in context 1. The second, mode 3 (mode 0's one
// context) with source 1, merges them: w = 9, 9 and 57 ones, W = 75, shares
// 491, 491 and 54 each (4060), the 36 left to token 0: 527. Its one code 0
// with state x = 15917 * 4096 + 349 gives 527 * 15917 + 349 = 2^23.
TEST(TableReferences, APayloadWorkedOutByHand) {
  const std::vector<uint8_t> first = {0, 2, 0x80, 0x10, 0x80, 0x10, 0, 0, 0, 0, 0x00, 0x08, 0x00, 0x02};
  const std::vector<uint8_t> second = {3, 1, 0, 0, 0, 0, 0x5D, 0xD1, 0xE2, 0x03};
  dec::Memory memory(nullptr, uint64_t(1) << 30);
  dec::RansHistory history(memory);
  uint32_t codes[2] = {9, 9};
  ASSERT_EQ(dec::RansUnpack(first.data(), first.size(), 1, 2, memory, codes, &history), MPCA_OK);
  EXPECT_EQ(codes[0], 1u);
  EXPECT_EQ(codes[1], 0u);
  codes[0] = 9;
  ASSERT_EQ(dec::RansUnpack(second.data(), second.size(), 1, 1, memory, codes, &history), MPCA_OK);
  EXPECT_EQ(codes[0], 0u);
  // Token 0 owns slots 0 to 526 only: slot 527 (x one slot further) is
  // token 1, which does not end at 2^23.
  std::vector<uint8_t> next_slot = second;
  next_slot[6] = 0x0F;  // x + 178 = 0x03E2D20F: slot 527
  next_slot[7] = 0xD2;
  dec::RansHistory again(memory);
  ASSERT_EQ(dec::RansUnpack(first.data(), first.size(), 1, 2, memory, codes, &again), MPCA_OK);
  EXPECT_EQ(dec::RansUnpack(next_slot.data(), next_slot.size(), 1, 1, memory, codes, &again), MPCA_ERROR_ENTROPY);
}

// The ring holds 16. Arrays 0 to 16 alternate between the hand-worked
// first array (A, even) and one code 0 in a table of token 0 alone (B,
// odd); the hand-worked reuse decodes only from A's counts (from B's,
// token 0 has 558 slots, and from A's counted twice into one slot, 766).
// At count 17: source 1 is array 16 (A, in the slot array 0 had), 2 is
// array 15 (B), 15 is array 2 (A), 16 is array 1 (B, the ring's wrap),
// and 17 is ENTROPY though array 0 was decoded.
TEST(TableReferences, OnlyTheLast16ArraysCanBeSources) {
  const std::vector<uint8_t> a = {0, 2, 0x80, 0x10, 0x80, 0x10, 0, 0, 0, 0, 0x00, 0x08, 0x00, 0x02};
  const std::vector<uint8_t> b = {0, 1, 0x80, 0x20, 0, 0, 0, 0, 0x00, 0x00, 0x80, 0x00};
  dec::Memory memory(nullptr, uint64_t(1) << 30);
  dec::RansHistory history(memory);
  uint32_t codes[2];
  for (int i = 0; i < 17; ++i) {
    const std::vector<uint8_t>& p = i % 2 ? b : a;
    ASSERT_EQ(dec::RansUnpack(p.data(), p.size(), 1, i % 2 ? 1 : 2, memory, codes, &history), MPCA_OK);
  }
  for (uint8_t source : {1, 2, 15, 16, 17}) {
    dec::RansHistory copy(memory);  // each reuse decoded against the same 17 arrays
    copy.ring = memory.Array<dec::RansTableSet>(rans::kTableSources);
    ASSERT_NE(copy.ring, nullptr);
    std::memcpy(copy.ring, history.ring, sizeof(dec::RansTableSet) * rans::kTableSources);
    copy.count = history.count;
    const std::vector<uint8_t> reuse = {3, source, 0, 0, 0, 0, 0x5D, 0xD1, 0xE2, 0x03};
    const bool from_a = source == 1 || source == 15;
    EXPECT_EQ(dec::RansUnpack(reuse.data(), reuse.size(), 1, 1, memory, codes, &copy),
              from_a ? MPCA_OK : MPCA_ERROR_ENTROPY)
        << "source " << int(source);
  }
}

// A history of one array that left no counts yet (the caller sets ring[0]).
void HoldOneArray(dec::Memory& memory, dec::RansHistory* history) {
  history->ring = memory.Array<dec::RansTableSet>(rans::kTableSources);
  ASSERT_NE(history->ring, nullptr);
  std::memset(history->ring, 0, sizeof(dec::RansTableSet) * rans::kTableSources);
  history->count = 1;
}

// Mode 4 merges the mode 2 contexts c into c mod 7: a count of token 0 in
// context 7 gives mode 1's context 0 the table of 558 slots for token 0
// (x = 15033 * 4096 + 194 ends at 558 * 15033 + 194 = 2^23).
TEST(TableReferences, Mode4MergesContextsModulo7) {
  dec::Memory memory(nullptr, uint64_t(1) << 30);
  dec::RansHistory history(memory);
  ASSERT_NO_FATAL_FAILURE(HoldOneArray(memory, &history));
  history.ring[0].counts[7][0] = 1;
  const std::vector<uint8_t> payload = {4, 1, 0, 0, 0, 0, 194, 144, 171, 3};
  uint32_t code = 9;
  EXPECT_EQ(dec::RansUnpack(payload.data(), payload.size(), 1, 1, memory, &code, &history), MPCA_OK);
  EXPECT_EQ(code, 0u);
}

// Counts are merged in 64 bits: token 0 at 2^32 - 1 in all 21 contexts
// and token 1 in one give mode 0 the table 3881, 158, 1... (a 32-bit sum
// would wrap to near 2^32 and give 2019, 2020). The code 0 with x = 2161 *
// 4096 + 1767 ends at 3881 * 2161 + 1767 = 2^23.
TEST(TableReferences, CountsAreMergedIn64Bits) {
  dec::Memory memory(nullptr, uint64_t(1) << 30);
  dec::RansHistory history(memory);
  ASSERT_NO_FATAL_FAILURE(HoldOneArray(memory, &history));
  for (uint32_t c = 0; c < rans::kMaxContexts; ++c) history.ring[0].counts[c][0] = 0xFFFFFFFFu;
  history.ring[0].counts[0][1] = 0xFFFFFFFFu;
  const std::vector<uint8_t> payload = {3, 1, 0, 0, 0, 0, 231, 22, 135, 0};
  uint32_t code = 9;
  EXPECT_EQ(dec::RansUnpack(payload.data(), payload.size(), 1, 1, memory, &code, &history), MPCA_OK);
  EXPECT_EQ(code, 0u);
}

// An array coded in mode 0 still counts its tokens per mode 2 context,
// the element above included: the first payload decoded as 2 runs of 1
// (codes 1, 0) leaves token 1 in context 0 and token 0 in context 7 (its
// element above has token 1). Mode 5 then codes context 0 with token 0 at
// 61 slots (token 1 at 558): x = 137518 * 4096 + 10 ends at 2^23. Counted
// without the element above, context 0 would give token 0 527 slots.
// And what an array leaves is its own counts, not its source's.
TEST(TableReferences, EveryArrayLeavesItsOwnCountsPerMode2Context) {
  const std::vector<uint8_t> first = {0, 2, 0x80, 0x10, 0x80, 0x10, 0, 0, 0, 0, 0x00, 0x08, 0x00, 0x02};
  const std::vector<uint8_t> second = {5, 1, 0, 0, 0, 0, 10, 224, 146, 33};
  dec::Memory memory(nullptr, uint64_t(1) << 30);
  dec::RansHistory history(memory);
  uint32_t codes[2];
  // Codes 1, 0 in two runs of one, leaving token 1 in context 0 and token 0
  // in context 7 (above it, token 1), in ring entry `entry`.
  auto expect_hand_worked = [&](const std::vector<uint8_t>& payload, uint32_t entry) {
    ASSERT_EQ(dec::RansUnpack(payload.data(), payload.size(), 2, 1, memory, codes, &history), MPCA_OK);
    EXPECT_EQ(codes[0], 1u);
    EXPECT_EQ(codes[1], 0u);
    EXPECT_EQ(history.ring[entry].counts[0][1], 1u);
    EXPECT_EQ(history.ring[entry].counts[7][0], 1u);
    EXPECT_EQ(history.ring[entry].counts[0][0], 0u);
  };
  expect_hand_worked(first, 0);
  ASSERT_EQ(dec::RansUnpack(second.data(), second.size(), 1, 1, memory, codes, &history), MPCA_OK);
  EXPECT_EQ(codes[0], 0u);
  for (uint32_t c = 0; c < rans::kMaxContexts; ++c)
    for (uint32_t t = 0; t < rans::kTokenCount; ++t)
      EXPECT_EQ(history.ring[1].counts[c][t], c == 0 && t == 0 ? 1u : 0u) << "context " << c << " token " << t;
  // The first payload in mode 1, its seven contexts sharing the one table
  // (so the same stream): its counts too are per mode 2 context, the
  // element above included, though mode 1 itself never looks above.
  expect_hand_worked({1, 2, 0x80, 0x10, 0x80, 0x10, 255, 255, 255, 255, 255, 255, 0, 0, 0, 0, 0x00, 0x08, 0x00, 0x02},
                     2);
}

// A small deterministic generator (the same values on every platform).
struct Lcg {
  uint64_t x;
  uint32_t Next() { return uint32_t((x = x * 6364136223846793005ull + 1442695040888963407ull) >> 33); }
  // A code of roughly geometric size around `scale`.
  uint32_t Code(uint32_t scale) {
    uint32_t z = 0;
    while (z < 4 * scale + 40 && Next() % (scale + 1) != 0) ++z;
    return z;
  }
};

struct Shape {
  uint32_t runs, run_length;
  std::vector<uint32_t> codes;
};

// Arrays of three kinds, two of each in a row: small and alike (one table
// pays), smooth along the run (the run's previous tokens predict), and
// like the run before (the element above predicts).
std::vector<Shape> Chunk() {
  Lcg g{7};
  std::vector<Shape> out;
  for (int copy = 0; copy < 2; ++copy) {
    Shape s{1, 300, {}};
    for (uint32_t j = 0; j < s.run_length; ++j) s.codes.push_back(g.Code(2));
    out.push_back(s);
  }
  for (int copy = 0; copy < 2; ++copy) {
    Shape s{1, 6000, {}};
    uint32_t scale = 1;
    for (uint32_t j = 0; j < s.run_length; ++j) {
      if (j % 500 == 0) scale = scale == 1 ? 60 : 1;  // long stretches of small, then of large, codes
      s.codes.push_back(g.Code(scale));
    }
    out.push_back(s);
  }
  for (int copy = 0; copy < 2; ++copy) {
    Shape s{12, 1500, {}};
    std::vector<uint32_t> scale(s.run_length);
    for (uint32_t j = 0; j < s.run_length; ++j) scale[j] = g.Next() % 3 == 0 ? 80 : 0;  // per element, every run
    for (uint32_t r = 0; r < s.runs; ++r)
      for (uint32_t j = 0; j < s.run_length; ++j) s.codes.push_back(g.Code(scale[j]));
    out.push_back(s);
  }
  return out;
}

// The encoder codes a chunk of arrays with the history WriteQuantizedArray
// keeps; the decoder, with its own, gets every code back, and the second
// array of each kind reuses the first's tables, in each of modes 3, 4, 5.
TEST(TableReferences, DecoderCodesWithTheTablesEarlierArraysLeft) {
  enc::RansHistory encoder_history;
  dec::Memory memory(nullptr, uint64_t(1) << 30);
  dec::RansHistory decoder_history(memory);
  std::set<int> modes;
  size_t reused = 0;
  for (const Shape& s : Chunk()) {
    enc::RansTableSet left;
    bool referenced = false;
    const std::vector<uint8_t> packed =
        enc::RansPack(s.codes, s.runs, s.run_length, &encoder_history, &left, &referenced);
    encoder_history.sets.push_back(left);
    ASSERT_FALSE(packed.empty());
    EXPECT_EQ(referenced, packed[0] >= rans::kReferenceMode);
    modes.insert(packed[0]);
    if (referenced) {
      ++reused;
      EXPECT_LT(packed.size(), enc::RansPack(s.codes, s.runs, s.run_length).size());  // smaller than its own tables
    }
    std::vector<uint32_t> back(s.codes.size(), 0xDEADBEEFu);
    ASSERT_EQ(dec::RansUnpack(packed.data(), packed.size(), s.runs, s.run_length, memory, back.data(),
                              &decoder_history),
              MPCA_OK);
    EXPECT_EQ(back, s.codes);
  }
  EXPECT_EQ(reused, 3u);
  EXPECT_TRUE(modes.count(3) && modes.count(4) && modes.count(5)) << "modes seen: " << modes.size();
  EXPECT_EQ(decoder_history.count, 6u);
}

TEST(TableReferences, AReuseWithoutAnEarlierArrayIsEntropy) {
  const std::vector<Shape> chunk = Chunk();
  enc::RansHistory history;
  enc::RansTableSet left;
  enc::RansPack(chunk[0].codes, 1, chunk[0].run_length, &history, &left);
  history.sets.push_back(left);
  std::vector<uint8_t> packed = enc::RansPack(chunk[1].codes, 1, chunk[1].run_length, &history);
  ASSERT_EQ(packed[0], rans::kReferenceMode);
  ASSERT_EQ(packed[1], 1);
  dec::Memory memory(nullptr, uint64_t(1) << 30);
  std::vector<uint32_t> back(chunk[1].codes.size());
  auto unpack = [&](const std::vector<uint8_t>& p, dec::RansHistory* h) {
    return dec::RansUnpack(p.data(), p.size(), 1, chunk[1].run_length, memory, back.data(), h);
  };
  // Before version 7 (no history), and with nothing before it in the chunk.
  EXPECT_EQ(unpack(packed, nullptr), MPCA_ERROR_ENTROPY);
  dec::RansHistory empty(memory);
  EXPECT_EQ(unpack(packed, &empty), MPCA_ERROR_ENTROPY);
  // With the first array decoded: it opens; source 0, 2 (one array before)
  // and 17 (past the 16 kept) do not; nor does mode 6.
  const std::vector<uint8_t> first = enc::RansPack(chunk[0].codes, 1, chunk[0].run_length);
  auto with_first = [&](std::vector<uint8_t> p) {
    dec::RansHistory h(memory);
    std::vector<uint32_t> scratch(chunk[0].codes.size());
    EXPECT_EQ(dec::RansUnpack(first.data(), first.size(), 1, chunk[0].run_length, memory, scratch.data(), &h),
              MPCA_OK);
    return unpack(p, &h);
  };
  EXPECT_EQ(with_first(packed), MPCA_OK);
  EXPECT_EQ(back, chunk[1].codes);
  for (uint8_t source : {0, 2, 17}) {
    std::vector<uint8_t> bad = packed;
    bad[1] = source;
    EXPECT_EQ(with_first(bad), MPCA_ERROR_ENTROPY) << "source " << int(source);
  }
  std::vector<uint8_t> bad = packed;
  bad[0] = 6;
  EXPECT_EQ(with_first(bad), MPCA_ERROR_ENTROPY);
  EXPECT_EQ(memory.used(), 0u);
}

// A stream written directly (enc::WriteStream) of eight strips of a grid,
// each part with its own maps and arrays of like statistics: every chunk
// but PART and ALGN has arrays that reuse an earlier one's tables.
std::vector<uint8_t> ManyPartsFile(bool table_references) {
  static const uint32_t side = 40, n = side * side, frames = 120, k = 3, strips = 8;
  static const std::vector<uint32_t> triangles = corpus::GridTriangles(side);
  Lcg g{11};
  auto array = [&](uint32_t runs, uint32_t run_length, float step, uint32_t scale) {
    enc::QuantizedArray a;
    a.runs = runs;
    a.run_length = run_length;
    a.steps.assign(runs, step);
    for (size_t i = 0; i < size_t(runs) * run_length; ++i) {
      const int32_t magnitude = int32_t(g.Code(scale));
      a.values.push_back(g.Next() % 2 ? magnitude : -magnitude);
    }
    return a;
  };
  enc::StreamContents c;
  c.vertex_count = n;
  c.frame_count = frames;
  c.triangle_count = uint32_t(triangles.size() / 3);
  c.topology = enc::EncodeTopology(triangles, n).payload;
  c.multipart = true;
  c.rans = true;
  c.table_references = table_references;
  c.triangles = &triangles;
  c.parts.resize(strips);
  for (uint32_t p = 0; p < strips; ++p) {
    enc::PartStream& part = c.parts[p];
    for (uint32_t v = p * n / strips; v < (p + 1) * n / strips; ++v) part.vertices.push_back(v);
    const uint32_t m = uint32_t(part.vertices.size());
    part.weights.assign(m, 255);
    part.component_count = k;
    part.own_alignment = true;
    part.alignment = array(12, frames, 1e-3f, 3);
    for (uint32_t f = 0; f < frames; ++f)  // near the identity: 1 on the diagonal
      for (uint32_t e : {0u, 5u, 10u}) part.alignment.values[size_t(e) * frames + f] += 1000;
    // Small codes (about one bit each), where rANS beats zstd even on
    // a chunk's first array, so that the later ones can reuse.
    part.mean = array(3, m, 1e-3f, 1);
    part.bases = array(3 * k, m, 1e-3f, 1);
    part.coefficients = array(k, frames, 1e-2f, 1);
  }
  return enc::WriteStream(c);
}

// Per chunk, the mode byte of each width-8 array and where its packed
// bytes start in the chunk's payload.
struct Rans {
  uint8_t mode;
  size_t at;
};
std::map<uint32_t, std::vector<Rans>> Modes(const std::vector<uint8_t>& file) {
  std::map<uint32_t, std::vector<Rans>> out;
  const bool references = file[8] >= 6;
  for (const test::RawChunk& c : test::SplitChunks(file).chunks) {
    if (c.type != format::kChunkMean && c.type != format::kChunkBases && c.type != format::kChunkCoefficients &&
        c.type != format::kChunkPartAlignment && c.type != format::kChunkParts)
      continue;
    format::ByteReader in(c.payload.data(), c.payload.size());
    if (c.type == format::kChunkParts) in.Take(size_t(in.U32()) * 9);
    while (in.remaining() > 0) {
      if (references && c.type == format::kChunkPartAlignment) in.Take(6);
      const uint32_t runs = in.U32();
      in.U32();
      in.Take(size_t(runs) * 4);
      in.U8();
      const uint8_t width = in.U8();
      const uint32_t size = in.U32();
      const size_t at = in.position();
      const uint8_t* packed = in.Take(size);
      if (!in.ok()) break;
      if (width == format::kWidthRans) out[c.type].push_back({packed[0], at});
    }
  }
  return out;
}

// Every chunk's histories in one file: MEAN, BASE and COEF are decoded
// part by part, interleaved, each with its own; PALN has its own (in
// version 6's layout, though this file takes no map reference). The file
// decodes to the frames of the same stream without table references (a
// 5.0 file), and a source reaching before its chunk's first width-8 array
// is ENTROPY in each chunk.
TEST(TableReferences, EachChunkHasItsOwnHistory) {
  const std::vector<uint8_t> with = ManyPartsFile(true), without = ManyPartsFile(false);
  ASSERT_EQ(with[8], 7);
  ASSERT_EQ(without[8], 5);
  EXPECT_LT(with.size(), without.size());
  const auto modes = Modes(with);
  const test::RawFile raw = test::SplitChunks(with);
  for (uint32_t chunk : {format::kChunkMean, format::kChunkBases, format::kChunkCoefficients,
                         format::kChunkPartAlignment}) {
    ASSERT_TRUE(modes.count(chunk));
    const std::vector<Rans>& m = modes.at(chunk);
    EXPECT_LT(m[0].mode, rans::kReferenceMode);  // a chunk's first array has nothing to reuse
    size_t i = 1;
    while (i < m.size() && m[i].mode < rans::kReferenceMode) ++i;
    ASSERT_LT(i, m.size()) << "no reuse in chunk " << chunk;
    test::RawFile edited = raw;
    edited.chunks[size_t(test::FindChunk(raw, chunk))].payload[m[i].at + 1] = uint8_t(i + 1);
    EXPECT_EQ(test::OpenStatus(test::JoinChunks(edited)), MPCA_ERROR_ENTROPY) << "chunk " << chunk;
  }
  test::ExpectSameFrames(with, without);
  test::ExpectEveryRefusedAllocationFailsCleanly(with);
}

struct Encoded {
  std::vector<uint8_t> with, without;
};
const Encoded& Files() {
  static const Encoded files = [] {
    const Animation a = corpus::GenerateFamily(corpus::Family::kCrossing, {24, 60, 30.0});
    EncodeOptions o;
    o.target_error = 0.05;
    Encoded e;
    e.with = EncodeMotion(a, o).bytes;
    o.table_references = false;
    e.without = EncodeMotion(a, o).bytes;
    return e;
  }();
  return files;
}

TEST(TableReferences, FilesDecodeExactlyAsWithoutThemAndAreSmaller) {
  const Encoded& f = Files();
  ASSERT_EQ(f.with[8], 7);
  ASSERT_EQ(f.without[8], 6);
  EXPECT_LT(f.with.size(), f.without.size());
  // Lossless: the same integers, so the same frames, bit for bit.
  test::ExpectSameFrames(f.with, f.without);
}

mpca_status Open(const std::vector<uint8_t>& file) { return test::OpenStatus(file); }

// Offsets in the PALN payload of each entry's width-8 `packed` bytes.
std::vector<size_t> PackedOffsets(const test::RawChunk& paln) {
  std::vector<size_t> out;
  format::ByteReader in(paln.payload.data(), paln.payload.size());
  while (in.remaining() > 0) {
    in.U32();  // map reference
    in.U16();
    const uint32_t runs = in.U32();
    in.U32();
    in.Take(size_t(runs) * 4);
    in.U8();
    const uint8_t width = in.U8();
    const uint32_t size = in.U32();
    if (width == format::kWidthRans) out.push_back(in.position());
    in.Take(size);
    EXPECT_TRUE(in.ok());
    if (!in.ok()) break;
  }
  return out;
}

// In a whole file: a reuse relabelled 6.0 (modes 3 to 5 are version 7's),
// and the new byte's defects, each ENTROPY where the decoder meets them.
TEST(TableReferences, DefectsInAFileAreEntropy) {
  const Encoded& f = Files();
  ASSERT_EQ(Open(f.with), MPCA_OK);
  test::RawFile raw = test::SplitChunks(f.with);
  const int paln = test::FindChunk(raw, format::kChunkPartAlignment);
  ASSERT_GE(paln, 0);
  const std::vector<size_t> offsets = PackedOffsets(raw.chunks[size_t(paln)]);
  size_t index = 0;  // the first reuse, and how many width-8 arrays come before it
  while (index < offsets.size() && raw.chunks[size_t(paln)].payload[offsets[index]] < rans::kReferenceMode) ++index;
  ASSERT_LT(index, offsets.size()) << "no PALN array reuses tables";
  const size_t at = offsets[index];
  auto edited = [&](size_t offset, uint8_t value) {
    test::RawFile e = raw;
    e.chunks[size_t(paln)].payload[offset] = value;
    return test::JoinChunks(e);
  };
  test::RawFile six = raw;
  six.header[8] = 6;
  EXPECT_EQ(Open(test::JoinChunks(six)), MPCA_ERROR_ENTROPY);
  EXPECT_EQ(Open(edited(at + 1, 0)), MPCA_ERROR_ENTROPY);
  EXPECT_EQ(Open(edited(at + 1, uint8_t(index + 1))), MPCA_ERROR_ENTROPY);  // before the chunk's first
  EXPECT_EQ(Open(edited(at + 1, 17)), MPCA_ERROR_ENTROPY);
  EXPECT_EQ(Open(edited(at, 6)), MPCA_ERROR_ENTROPY);
  // A 6.0 file relabelled 7.0 is a 7.0 file (version 7 only adds modes).
  test::RawFile seven = test::SplitChunks(f.without);
  seven.header[8] = 7;
  EXPECT_EQ(Open(test::JoinChunks(seven)), MPCA_OK);
}

// Every allocation of opening the 7.0 conformance file refused in turn:
// each open fails cleanly with every block given back (the chunks' kept
// counts among them), and with no refusal it opens.
TEST(TableReferences, EveryRefusedAllocationFailsCleanly) {
  const std::vector<uint8_t> file =
      io::ReadFileBytes(std::string(MPCA_SOURCE_DIR) + "/corpus/conformance/crossing-r24f60-tables-v7.0.mpca");
  ASSERT_EQ(file[8], 7);
  test::ExpectEveryRefusedAllocationFailsCleanly(file);
}

}  // namespace
