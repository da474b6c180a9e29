// Version 6 map references (spec/mpca_format.md, section 4.9): a part's
// PALN runs predicted from an earlier part's. The prediction against the
// spec's formula worked by hand; what a user relies on: a 6.0 file decodes
// to exactly the frames of the same encode without references (a 5.0
// file, decoded without the new code path) and is smaller; and each
// defect of the new fields gets the spec's status code.
#include <gtest/gtest.h>

#include <climits>
#include <cstring>
#include <vector>

#include "codec/common/map_reference.h"
#include "codec/enc/decode_animation.h"
#include "codec/enc/encoder.h"
#include "corpus/families.h"
#include "format/byte_reader.h"
#include "format/byte_writer.h"
#include "format/format_shared.h"
#include "mpca/mpca.h"
#include "tests/chunk_edit.h"
#include "tests/test_support.h"

using namespace mpca;

namespace {

TEST(MapReferences, PredictionFollowsTheSpecFormula) {
  // floor(y * s' / s + 0.5), each figure exact in binary64.
  EXPECT_EQ(MapReferencePrediction(7, 0.5f, 0.25f), 14);
  EXPECT_EQ(MapReferencePrediction(3, 0.5f, 1.0f), 2);    // 1.5 rounds half up
  EXPECT_EQ(MapReferencePrediction(-3, 0.5f, 1.0f), -1);  // -1.5 too: toward +infinity
  EXPECT_EQ(MapReferencePrediction(-5, 1.0f, 4.0f), -1);  // -1.25
  EXPECT_EQ(MapReferencePrediction(12, 0.0f, 1.0f), 0);   // a source step of 0
  EXPECT_EQ(MapReferencePrediction(12, 1.0f, 0.0f), 0);   // a run of step 0 is predicted by 0
  EXPECT_EQ(MapReferencePrediction(INT_MAX, 4.0f, 1.0f), INT_MAX);  // clamped
  EXPECT_EQ(MapReferencePrediction(INT_MIN, 4.0f, 1.0f), INT_MIN);
  EXPECT_EQ(MapReferencePrediction(INT_MIN, 1.0f, 1.0f), INT_MIN);  // exactly at the bound
}

struct Entry {
  size_t offset;  // of the map reference in the PALN payload
  uint32_t source;
  uint16_t mask;
};
// The map references of a 6.0 file's PALN entries, in order.
std::vector<Entry> References(const test::RawChunk& paln) {
  std::vector<Entry> out;
  format::ByteReader in(paln.payload.data(), paln.payload.size());
  while (in.remaining() > 0) {
    const size_t at = in.position();
    const uint32_t source = in.U32();
    const uint16_t mask = in.U16();
    const uint32_t runs = in.U32();
    in.U32();
    in.Take(size_t(runs) * 4);
    in.U8();
    in.U8();
    in.Take(in.U32());
    EXPECT_TRUE(in.ok());
    if (!in.ok()) break;
    out.push_back({at, source, mask});
  }
  return out;
}

struct Encoded {
  std::vector<uint8_t> with, without;
};
const Encoded& Files() {
  static const Encoded files = [] {
    const Animation a = corpus::GenerateFamily(corpus::Family::kCrossing, {16, 60, 30.0});
    EncodeOptions o;
    Encoded e;
    e.with = EncodeMotion(a, o).bytes;
    o.map_references = false;
    e.without = EncodeMotion(a, o).bytes;
    return e;
  }();
  return files;
}

TEST(MapReferences, FilesDecodeExactlyAsWithoutThemAndAreSmaller) {
  const Encoded& f = Files();
  ASSERT_EQ(f.with[8], 6);
  ASSERT_EQ(f.without[8], 5);
  const test::RawFile raw = test::SplitChunks(f.with);
  const int paln = test::FindChunk(raw, format::kChunkPartAlignment);
  ASSERT_GE(paln, 0);
  int referenced = 0;
  for (const Entry& e : References(raw.chunks[size_t(paln)])) referenced += e.source != 0;
  EXPECT_GT(referenced, 0);
  EXPECT_LT(f.with.size(), f.without.size());
  // The references are lossless: the same integers, so the same maps and
  // frames, bit for bit, as the file that codes every part's maps alone.
  const Animation x = DecodeAnimation(f.with, "with"), y = DecodeAnimation(f.without, "without");
  ASSERT_EQ(x.positions.size(), y.positions.size());
  EXPECT_EQ(std::memcmp(x.positions.data(), y.positions.data(), x.positions.size() * sizeof(float)), 0);
}

mpca_status Open(const std::vector<uint8_t>& file) {
  mpca_decoder* d = nullptr;
  const mpca_status s = mpca_decoder_create(file.data(), file.size(), nullptr, nullptr, &d);
  mpca_decoder_destroy(d);
  return s;
}

// The file with the map reference at `offset` of PALN set to (source, mask).
std::vector<uint8_t> WithReference(size_t offset, uint32_t source, uint16_t mask) {
  test::RawFile raw = test::SplitChunks(Files().with);
  std::vector<uint8_t>& p = raw.chunks[size_t(test::FindChunk(raw, format::kChunkPartAlignment))].payload;
  format::ByteWriter w;
  w.U32(source);
  w.U16(mask);
  std::memcpy(p.data() + offset, w.bytes().data(), 6);
  return test::JoinChunks(raw);
}

TEST(MapReferences, DefectsOfTheNewFieldsGetTheirCodes) {
  const Encoded& f = Files();
  ASSERT_EQ(Open(f.with), MPCA_OK);
  const test::RawFile raw = test::SplitChunks(f.with);
  const int paln = test::FindChunk(raw, format::kChunkPartAlignment);
  ASSERT_GE(paln, 0);
  const std::vector<Entry> entries = References(raw.chunks[size_t(paln)]);
  ASSERT_GE(entries.size(), 2u);
  // The first part with maps has no earlier part to refer to: itself, a
  // later part or a part past the table are MALFORMED, as is a mask
  // without a source.
  const Entry& first = entries[0];
  EXPECT_EQ(first.source, 0u);
  for (uint32_t source : {1u, 2u, 1000u}) EXPECT_EQ(Open(WithReference(first.offset, source, 1)), MPCA_ERROR_MALFORMED);
  EXPECT_EQ(Open(WithReference(first.offset, 0, 1)), MPCA_ERROR_MALFORMED);
  // A referencing entry: an empty mask, or a bit at or above R, is MALFORMED.
  const Entry* from = nullptr;
  for (const Entry& e : entries) if (e.source) { from = &e; break; }
  ASSERT_NE(from, nullptr);
  EXPECT_EQ(Open(WithReference(from->offset, from->source, 0)), MPCA_ERROR_MALFORMED);
  EXPECT_EQ(Open(WithReference(from->offset, from->source, uint16_t(1u << 12))), MPCA_ERROR_MALFORMED);
  EXPECT_EQ(Open(WithReference(from->offset, from->source, 0xFFFF)), MPCA_ERROR_MALFORMED);
  // Every run referenced (the encoder chose fewer, or all): still a valid
  // file, decoding to other maps.
  const uint16_t all = uint16_t((1u << 7) - 1);  // these parts' maps are similarities or affine: 7 bits fit both
  EXPECT_EQ(Open(WithReference(from->offset, from->source, all)), MPCA_OK);
  // PALN cut inside the first map reference: TRUNCATED.
  test::RawFile cut = raw;
  cut.chunks[size_t(paln)].payload.resize(3);
  EXPECT_EQ(Open(test::JoinChunks(cut)), MPCA_ERROR_TRUNCATED);
  // The 6.0 file labelled 5.0 is read without the references' bytes: refused.
  std::vector<uint8_t> relabelled = f.with;
  relabelled[8] = 5;
  EXPECT_NE(Open(relabelled), MPCA_OK);
}

}  // namespace
