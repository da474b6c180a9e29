// Residual width 8 (rANS, spec/mpca_format.md section 3.1): the decoder
// against payloads worked out by hand from the spec, the encoder against
// its input through that decoder, and every defect of a payload a clean
// ENTROPY.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "codec/common/rans_tokens.h"
#include "codec/dec/dec_memory.h"
#include "codec/dec/dec_rans.h"
#include "codec/enc/enc_rans.h"

using namespace mpca;

namespace {

struct Decoded {
  mpca_status status;
  std::vector<uint32_t> codes;
};

Decoded Unpack(const std::vector<uint8_t>& payload, uint32_t runs, uint32_t run_length) {
  dec::Memory memory(nullptr, uint64_t(1) << 30);
  Decoded d{MPCA_OK, std::vector<uint32_t>(size_t(runs) * run_length + 1, 0xDEADBEEF)};
  d.status = dec::RansUnpack(payload.data(), payload.size(), runs, run_length, memory, d.codes.data());
  d.codes.pop_back();
  EXPECT_EQ(memory.used(), 0u) << "scratch not freed";
  return d;
}

// Hand-worked from section 3.1: one table, tokens 0 and 1 at 2048 each
// (two bytes: 0x80 0x10), codes {1, 0}. Encoding last to first from
// x = 2^23: token 0 gives x = (2^23 / 2048) * 4096 = 2^24; token 1 gives
// (2^24 / 2048) * 4096 + 2048 = 2^25 + 2048, the state; no byte is
// emitted, so the stream is empty.
TEST(Rans, DecodesAPayloadWorkedOutByHand) {
  const std::vector<uint8_t> payload = {0,    2, 0x80, 0x10, 0x80, 0x10,  // mode, table
                                        0,    0, 0,    0,                 // raw_size
                                        0x00, 0x08, 0x00, 0x02};          // state 0x02000800
  const Decoded d = Unpack(payload, 1, 2);
  ASSERT_EQ(d.status, MPCA_OK);
  EXPECT_EQ(d.codes, (std::vector<uint32_t>{1, 0}));
}

// Renormalization, hand-worked: token 0 at 4095 (bytes FF 1F), token 1 at
// 1, codes {1, 1}. Last to first from x = 2^23: token 1 (x_max = 2^19)
// emits 00, x = 2^15, then x = 2^15 * 4096 + 4095; token 1 again emits FF
// then 0F, x = 2048, then x = 2048 * 4096 + 4095 = 0x00800FFF, the state.
// The stream is the emitted bytes reversed: 0F FF 00.
TEST(Rans, RenormalizationReadsTheStreamInOrder) {
  const std::vector<uint8_t> payload = {0,    2,    0xFF, 0x1F, 0x01,  // mode 0; 4095, 1
                                        0,    0,    0,    0,           // raw_size
                                        0xFF, 0x0F, 0x80, 0x00,        // state 0x00800FFF
                                        0x0F, 0xFF, 0x00};             // stream
  const Decoded d = Unpack(payload, 1, 2);
  ASSERT_EQ(d.status, MPCA_OK);
  EXPECT_EQ(d.codes, (std::vector<uint32_t>{1, 1}));
  std::vector<uint8_t> reversed = payload;
  std::swap(reversed[13], reversed[15]);
  EXPECT_EQ(Unpack(reversed, 1, 2).status, MPCA_ERROR_ENTROPY);
}

// Extra bits: code 40 has bit length 6, so token 32 and the five bits of
// 40 - 32 = 8 (01000, least significant first: raw byte 0x08). A table
// giving token 32 every slot (used = 33, 32 zero frequencies, then 4096 as
// 0x80 0x20) codes it without changing the state: state = 2^23.
TEST(Rans, ExtraBitsFollowTheTokenLeastSignificantFirst) {
  std::vector<uint8_t> payload = {0, 33};
  payload.insert(payload.end(), 32, 0);
  payload.insert(payload.end(), {0x80, 0x20});
  payload.insert(payload.end(), {1, 0, 0, 0, 0x08});    // raw_size 1, raw
  payload.insert(payload.end(), {0x00, 0x00, 0x80, 0x00});  // state 2^23
  const Decoded d = Unpack(payload, 1, 1);
  ASSERT_EQ(d.status, MPCA_OK);
  EXPECT_EQ(d.codes, (std::vector<uint32_t>{40}));
  payload[payload.size() - 5] = 0x28;  // a padding bit set
  EXPECT_EQ(Unpack(payload, 1, 1).status, MPCA_ERROR_ENTROPY);
}

// Mode 2 looks at the same position of the run before, not its neighbour:
// runs {0, 3} and {0, 0}. Context 0 holds tokens 0 and 3 at 2048 each,
// context 14 (near 0, token 3 above) token 0 at 4096. Last to first:
// 2^23 -> 2^23 -> 2^24 -> 2^25 + 2048 -> 2^26 + 4096, the state.
TEST(Rans, Mode2ReadsTheSameElementOfTheRunBefore) {
  std::vector<uint8_t> payload = {2, 4, 0x80, 0x10, 0, 0, 0x80, 0x10};  // context 0
  payload.insert(payload.end(), 13, 0);                                 // contexts 1-13
  payload.insert(payload.end(), {1, 0x80, 0x20});                       // context 14
  payload.insert(payload.end(), 6, 0);                                  // contexts 15-20
  payload.insert(payload.end(), {0, 0, 0, 0, 0x00, 0x10, 0x00, 0x04});  // raw_size, state
  const Decoded d = Unpack(payload, 2, 2);
  ASSERT_EQ(d.status, MPCA_OK);
  EXPECT_EQ(d.codes, (std::vector<uint32_t>{0, 3, 0, 0}));
}

// A shared table is the previous context's, whichever that is: context 2
// shares context 1's (token 1 in every slot), not context 0's. Codes
// {1, 1, 1}: element 0 in context 0, element 1 in 1, element 2 in 2.
TEST(Rans, ASharedTableIsThePreviousContexts) {
  std::vector<uint8_t> payload = {1, 2, 0x80, 0x10, 0x80, 0x10,  // context 0: 2048, 2048
                                  2, 0x00, 0x80, 0x20,           // context 1: 0, 4096
                                  255, 0, 0, 0, 0,               // context 2 shares; 3-6 unused
                                  0, 0, 0, 0, 0x00, 0x08, 0x00, 0x01};  // raw_size, state 2^24 + 2048
  const Decoded d = Unpack(payload, 1, 3);
  ASSERT_EQ(d.status, MPCA_OK);
  EXPECT_EQ(d.codes, (std::vector<uint32_t>{1, 1, 1}));
}

// Mode 2, hand-worked: two runs of one element, codes {1} and {0}. The
// second element's context is 0 + 7 (token 1 above it), so context 0
// gives token 1 every slot and context 7 token 0; every frequency is 4096,
// the state stays at 2^23 and the stream is empty. A decoder that ignored
// the run above would decode the second element in context 0, as 1.
TEST(Rans, Mode2ContextsLookAtTheRunBefore) {
  std::vector<uint8_t> payload = {2, 2, 0x00, 0x80, 0x20};  // mode 2; context 0: token 1 at 4096
  payload.insert(payload.end(), 6, 0);                       // contexts 1-6 unused
  payload.insert(payload.end(), {1, 0x80, 0x20});            // context 7: token 0 at 4096
  payload.insert(payload.end(), 13, 0);                      // contexts 8-20 unused
  payload.insert(payload.end(), {0, 0, 0, 0, 0x00, 0x00, 0x80, 0x00});  // raw_size 0, state 2^23
  const Decoded d = Unpack(payload, 2, 1);
  ASSERT_EQ(d.status, MPCA_OK);
  EXPECT_EQ(d.codes, (std::vector<uint32_t>{1, 0}));
}

// Magnitudes that repeat from run to run at the same positions, not along
// a run: mode 2 is chosen and codes them well under mode 1's best.
TEST(Rans, TheRunBeforePaysWhereMagnitudesRepeatAcrossRuns) {
  std::mt19937 random(5);
  const uint32_t runs = 12, length = 3000;
  std::vector<bool> busy(length);
  for (uint32_t j = 0; j < length; ++j) busy[j] = random() % 2;
  std::vector<uint32_t> codes(size_t(runs) * length);
  for (uint32_t r = 0; r < runs; ++r)
    for (uint32_t j = 0; j < length; ++j) codes[size_t(r) * length + j] = busy[j] ? 4 + random() % 8 : 0;
  const std::vector<uint8_t> payload = enc::RansPack(codes, runs, length);
  EXPECT_EQ(payload[0], 2) << "mode 2 expected";
  // Knowing busy from the run above: 3 bits for a busy element, ~0 for a
  // quiet one, so about 1.5 bits; without it about 2.5 (1 + half of 3).
  EXPECT_LT(double(payload.size()) * 8 / double(codes.size()), 1.9);
  const Decoded d = Unpack(payload, runs, length);
  ASSERT_EQ(d.status, MPCA_OK);
  EXPECT_EQ(d.codes, codes);
}

TEST(Rans, TokensAndContextsAreThoseOfTheSpec) {
  EXPECT_EQ(rans::TokenOf(31), 31u);
  EXPECT_EQ(rans::TokenOf(32), 32u);  // bit length 6
  EXPECT_EQ(rans::TokenOf(63), 32u);
  EXPECT_EQ(rans::TokenOf(64), 33u);
  EXPECT_EQ(rans::TokenOf(0xFFFFFFFFu), 58u);  // bit length 32
  EXPECT_EQ(rans::CodeOf(58, 0x7FFFFFFFu), 0xFFFFFFFFu);
  // s = min(t1, 15) + min(t2, 15): 0, 1, 2 | 3-4 | 5-7 | 8-11 | 12+
  const uint32_t expected[31] = {0, 1, 2, 3, 3, 4, 4, 4, 5, 5, 5, 5, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6};
  for (uint32_t s = 0; s <= 30; ++s) EXPECT_EQ(rans::ContextOf(1, s / 2, s - s / 2, 0), expected[s]) << s;
  for (uint32_t s = 0; s <= 30; ++s) EXPECT_EQ(rans::ContextOf(1, s / 2, s - s / 2, 9), expected[s]) << s;
  EXPECT_EQ(rans::ContextOf(1, 58, 58, 0), 6u);
  EXPECT_EQ(rans::ContextOf(0, 9, 9, 9), 0u);
  // Mode 2: near + 7 x (0 for a token 0 above, 1 for 1-2, 2 for more).
  EXPECT_EQ(rans::ContextOf(2, 0, 0, 0), 0u);
  EXPECT_EQ(rans::ContextOf(2, 0, 0, 1), 7u);
  EXPECT_EQ(rans::ContextOf(2, 0, 0, 2), 7u);
  EXPECT_EQ(rans::ContextOf(2, 0, 0, 3), 14u);
  EXPECT_EQ(rans::ContextOf(2, 15, 15, 58), 20u);
}

// The encoder's payload decodes to its input, for the shapes and value
// ranges arrays have: Laplacian-like small codes, runs of zeros, the
// largest codes, one element, one value repeated.
TEST(Rans, EncoderPayloadsDecodeToTheirInput) {
  std::mt19937 random(7);
  struct Case {
    uint32_t runs, run_length;
    int kind;
  };
  // Kind 2 on 1 to 12 elements: raw extra bits of 4 to 48 bytes, so that
  // reads near raw's end (fewer than five bytes left) and away from it
  // both occur, at every bit offset.
  std::vector<Case> cases = {Case{3, 1000, 0}, Case{1, 1, 0}, Case{5, 300, 1}, Case{2, 4000, 2}, Case{4, 50, 3},
                             Case{1, 20000, 0}};
  for (uint32_t n = 1; n <= 12; ++n) cases.push_back(Case{1, n, 2});
  for (const Case c : cases) {
    std::vector<uint32_t> codes(size_t(c.runs) * c.run_length);
    std::geometric_distribution<uint32_t> small(0.3);
    for (size_t i = 0; i < codes.size(); ++i) {
      switch (c.kind) {
        case 0: codes[i] = small(random); break;                                 // mostly small
        case 1: codes[i] = i % 97 < 80 ? 0 : small(random) * 1000; break;        // zeros, then large
        case 2: codes[i] = uint32_t(random()) | (i % 3 == 0 ? 0x80000000u : 0); break;  // full range
        case 3: codes[i] = 5; break;                                             // one token
      }
    }
    const std::vector<uint8_t> payload = enc::RansPack(codes, c.runs, c.run_length);
    const Decoded d = Unpack(payload, c.runs, c.run_length);
    ASSERT_EQ(d.status, MPCA_OK) << c.kind;
    EXPECT_EQ(d.codes, codes) << c.kind;
  }
}

// Small codes whose size depends on the neighbours' (the case contexts
// are for): the seven-context mode is chosen and codes them smaller than
// their zero-order entropy alone would allow.
TEST(Rans, ContextsPayWhereMagnitudeFollowsTheNeighbours) {
  std::mt19937 random(3);
  std::vector<uint32_t> codes(40000);
  for (size_t i = 0; i < codes.size(); ++i) {
    const bool busy = (i / 500) % 2 == 1;  // alternating quiet and busy stretches
    codes[i] = busy ? 8 + random() % 16 : random() % 2;
  }
  const std::vector<uint8_t> payload = enc::RansPack(codes, 1, uint32_t(codes.size()));
  EXPECT_EQ(payload[0], 1) << "mode 1 (seven contexts) expected";
  // Zero-order entropy of these codes: half 0/1 (1 bit + 1 for the half),
  // half uniform over 16 values (4 bits + 1): 3.5 bits per value.
  EXPECT_LT(double(payload.size()) * 8 / double(codes.size()), 3.0);
  const Decoded d = Unpack(payload, 1, uint32_t(codes.size()));
  ASSERT_EQ(d.status, MPCA_OK);
  EXPECT_EQ(d.codes, codes);
}

// Every cut of a payload, and every bit of its header flipped, is a clean
// status (ENTROPY for a cut), never a read outside the payload (the
// sanitizer builds run this too).
TEST(Rans, DamagedPayloadsAreCleanErrors) {
  std::mt19937 random(11);
  std::geometric_distribution<uint32_t> small(0.2);
  std::vector<uint32_t> codes(2000);
  for (uint32_t& z : codes) z = small(random) * (random() % 50 == 0 ? 997 : 1);
  const std::vector<uint8_t> payload = enc::RansPack(codes, 4, 500);
  ASSERT_EQ(Unpack(payload, 4, 500).codes, codes);
  for (size_t cut = 0; cut < payload.size(); ++cut) {
    const std::vector<uint8_t> prefix(payload.begin(), payload.begin() + long(cut));
    EXPECT_EQ(Unpack(prefix, 4, 500).status, MPCA_ERROR_ENTROPY) << "cut at " << cut;
  }
  std::vector<uint8_t> longer = payload;
  longer.push_back(0);
  EXPECT_EQ(Unpack(longer, 4, 500).status, MPCA_ERROR_ENTROPY) << "a byte after the stream";
  for (size_t at = 0; at < payload.size(); ++at) {
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<uint8_t> damaged = payload;
      damaged[at] ^= uint8_t(1 << bit);
      const mpca_status s = Unpack(damaged, 4, 500).status;
      EXPECT_TRUE(s == MPCA_OK || s == MPCA_ERROR_ENTROPY) << at << ":" << bit;
    }
  }
}

TEST(Rans, TableAndStateRulesAreEnforced) {
  // The hand-worked payload of the first test, then one defect at a time.
  const std::vector<uint8_t> good = {0, 2, 0x80, 0x10, 0x80, 0x10, 0, 0, 0, 0, 0x00, 0x08, 0x00, 0x02};
  ASSERT_EQ(Unpack(good, 1, 2).status, MPCA_OK);
  auto with = [&](size_t at, uint8_t value) {
    std::vector<uint8_t> p = good;
    p[at] = value;
    return Unpack(p, 1, 2).status;
  };
  EXPECT_EQ(with(0, 2), MPCA_ERROR_ENTROPY) << "mode 2";
  EXPECT_EQ(with(1, 60), MPCA_ERROR_ENTROPY) << "60 tokens";
  EXPECT_EQ(with(3, 0x0F), MPCA_ERROR_ENTROPY) << "frequencies summing to 4096 - 128";
  EXPECT_EQ(with(5, 0x11), MPCA_ERROR_ENTROPY) << "frequencies over 4096";
  EXPECT_EQ(with(3, 0x90), MPCA_ERROR_ENTROPY) << "a frequency over two bytes";
  EXPECT_EQ(with(13, 0x00), MPCA_ERROR_ENTROPY) << "state under 2^23";
  EXPECT_EQ(with(13, 0x80), MPCA_ERROR_ENTROPY) << "state of 2^31 or more";
  EXPECT_EQ(with(11, 0x09), MPCA_ERROR_ENTROPY) << "a state that does not end at 2^23";
  // raw_size 1 with a zero byte where no extra bits are needed.
  std::vector<uint8_t> extra = {0, 2, 0x80, 0x10, 0x80, 0x10, 1, 0, 0, 0, 0, 0x00, 0x08, 0x00, 0x02};
  EXPECT_EQ(Unpack(extra, 1, 2).status, MPCA_ERROR_ENTROPY) << "raw bytes no extra bit needs";
  // A frequency of 0 below `used`, and the two-byte form of a small value,
  // are accepted: token 0 at 0 (two bytes, 80 00), token 1 at 4096.
  std::vector<uint8_t> zero = {0, 2, 0x80, 0x00, 0x80, 0x20, 0, 0, 0, 0, 0x00, 0x00, 0x80, 0x00};
  const Decoded z = Unpack(zero, 1, 1);
  EXPECT_EQ(z.status, MPCA_OK);
  EXPECT_EQ(z.codes, (std::vector<uint32_t>{1}));
  // Mode 1 with only context 0's table: the second element of a run whose
  // first is token 1 is in context 1, which has none.
  std::vector<uint8_t> one_table = {1, 2, 0x80, 0x10, 0x80, 0x10, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x00, 0x08, 0x00, 0x02};
  EXPECT_EQ(Unpack(one_table, 1, 2).status, MPCA_ERROR_ENTROPY);
  // The same with contexts 1-6 sharing context 0's table (used = 255): the
  // second element, in context 1, decodes with it (the first test's codes).
  std::vector<uint8_t> shared = {1, 2, 0x80, 0x10, 0x80, 0x10, 255, 255, 255, 255, 255, 255,
                                 0, 0, 0, 0, 0x00, 0x08, 0x00, 0x02};
  const Decoded d = Unpack(shared, 1, 2);
  ASSERT_EQ(d.status, MPCA_OK);
  EXPECT_EQ(d.codes, (std::vector<uint32_t>{1, 0}));
  shared[1] = 255;  // context 0 has no table before it to share
  EXPECT_EQ(Unpack(shared, 1, 2).status, MPCA_ERROR_ENTROPY);
}

// Contexts whose tables would not pay share their predecessor's. Codes
// whose magnitude follows the neighbours (quiet stretches of 0 and 1, busy
// ones of 8 to 23) make contexts 0 and 6 worth a table each, while the few
// elements at the stretches' edges land in the contexts between: there the
// encoder writes 255 instead of a table.
TEST(Rans, ContextsThatDoNotPayShareATable) {
  std::mt19937 random(9);
  std::vector<uint32_t> codes(20000);
  for (size_t i = 0; i < codes.size(); ++i) codes[i] = (i / 400) % 2 ? 8 + random() % 16 : random() % 2;
  const std::vector<uint8_t> payload = enc::RansPack(codes, 1, uint32_t(codes.size()));
  const Decoded d = Unpack(payload, 1, uint32_t(codes.size()));
  ASSERT_EQ(d.status, MPCA_OK);
  EXPECT_EQ(d.codes, codes);
  ASSERT_NE(payload[0], 0) << "a mode with contexts expected";
  size_t at = 1, shared = 0;
  for (uint32_t c = 0; c < rans::ContextCount(payload[0]); ++c) {
    const uint8_t used = payload.at(at++);
    if (used == rans::kSharedTable) { ++shared; continue; }
    for (uint32_t t = 0; t < used; ++t) at += payload.at(at) >= 0x80 ? 2 : 1;
  }
  EXPECT_GT(shared, 0u);
}

}  // namespace
