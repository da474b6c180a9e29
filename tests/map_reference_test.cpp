// Version 6 map references (spec/mpca_format.md, section 4.9): a part's
// PALN runs predicted from an earlier part's. The prediction against the
// spec's formula worked by hand; what a user relies on: a 6.0 file decodes
// to exactly the frames of the same encode without references (a 5.0
// file, decoded without the new code path) and is smaller; and each
// defect of the new fields gets the spec's status code.
#include <gtest/gtest.h>

#include <climits>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "codec/common/map_reference.h"
#include "codec/dec/dec_int_stream.h"
#include "codec/dec/dec_memory.h"
#include "codec/enc/decode_animation.h"
#include "codec/enc/enc_int_stream.h"
#include "codec/enc/encoder.h"
#include "corpus/families.h"
#include "format/byte_reader.h"
#include "format/byte_writer.h"
#include "format/format_shared.h"
#include "io/file_util.h"
#include "mpca/mpca.h"
#include "tests/chunk_edit.h"
#include "tests/failing_allocator.h"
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

// The decoder's reference path on arrays built here, every expected value
// worked out by hand: runs with and without their mask bit, a rescale by
// 3 and by 1/2, a clamped prediction that then wraps, a run of step 0,
// and an array of width 0 (all stored integers 0: its values are the
// predictions alone). The integers it keeps are the final ones.
TEST(MapReferences, DecoderAddsEachReferencedRunsRescaledSource) {
  dec::Memory memory(nullptr, uint64_t(1) << 30);
  // Source: 4 runs of 3, steps 0.75, 0.5, 4 and 1.
  const std::vector<int32_t> source = {2, -3, 5, /**/ 3, -5, 0, /**/ 1 << 30, 0, -1, /**/ 7, 7, 7};
  const std::vector<float> source_steps = {0.75f, 0.5f, 4.0f, 1.0f};
  auto decode = [&](const std::vector<int32_t>& stored, const std::vector<float>& steps, uint32_t mask,
                    std::vector<int32_t>* kept) {
    enc::QuantizedArray a;
    a.runs = 4;
    a.run_length = 3;
    a.steps = steps;
    a.values = stored;
    format::ByteWriter w;
    enc::WriteQuantizedArray(w, a, 3, format::kPredictLinear, nullptr, nullptr, true);
    const std::vector<uint8_t> bytes = w.Take();
    format::ByteReader in(bytes.data(), bytes.size());
    const dec::RunReference reference{source.data(), source_steps.data(), mask};
    std::vector<float> out(12), kept_steps(4);
    kept->assign(12, 0);
    const dec::IntegerOutput integers{kept->data(), kept_steps.data()};
    EXPECT_EQ(dec::DecodeQuantizedArray(in, 4, 3, memory, out.data(), nullptr, true, &reference, &integers), MPCA_OK);
    EXPECT_EQ(kept_steps, steps);
    return out;
  };
  // Steps 0.25, 1, 1 and 0; runs 0, 1 and 2 referenced, run 3 not.
  //   run 0: P = floor(y * 0.75 / 0.25 + 0.5) = 3y            -> 6, -9, 15
  //   run 1: P = floor(y * 0.5 / 1 + 0.5): 3 -> 2, -5 -> -2, 0 -> 0
  //   run 2: 2^30 * 4 / 1 clamps to 2^31 - 1; -1 * 4 -> -4
  //   run 3: not referenced (and its step is 0)
  const std::vector<float> steps = {0.25f, 1.0f, 1.0f, 0.0f};
  const std::vector<int32_t> stored = {1, 2, -3, /**/ 0, 1, -1, /**/ 1, 0, 4, /**/ 9, -9, 3};
  std::vector<int32_t> kept;
  std::vector<float> out = decode(stored, steps, 0b0111, &kept);
  const std::vector<int32_t> values = {7, -7, 12, /**/ 2, -1, -1, /**/ INT32_MIN, 0, 0, /**/ 9, -9, 3};
  EXPECT_EQ(kept, values);  // 1 + (2^31 - 1) wraps to -2^31
  for (size_t i = 0; i < values.size(); ++i) EXPECT_EQ(out[i], float(values[i]) * steps[i / 3]) << "element " << i;
  // Width 0 (all stored values 0): each referenced value is its prediction;
  // the step-0 run predicts 0 even where referenced.
  out = decode(std::vector<int32_t>(12, 0), steps, 0b1111, &kept);
  const std::vector<int32_t> predicted = {6, -9, 15, /**/ 2, -2, 0, /**/ INT32_MAX, 0, -4, /**/ 0, 0, 0};
  EXPECT_EQ(kept, predicted);
  for (size_t i = 0; i < predicted.size(); ++i) EXPECT_EQ(out[i], float(predicted[i]) * steps[i / 3]) << "element " << i;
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
    o.table_references = false;  // a 6.0 file against a 5.0 one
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
  test::ExpectSameFrames(f.with, f.without);
}

mpca_status Open(const std::vector<uint8_t>& file) { return test::OpenStatus(file); }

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
  // A similarity part's mask has 7 bits: bit 7 is MALFORMED too.
  EXPECT_EQ(Open(WithReference(from->offset, from->source, uint16_t(1u << 7))), MPCA_ERROR_MALFORMED);
  // Every run referenced (the encoder chose fewer): still a valid file,
  // decoding to other maps.
  EXPECT_EQ(Open(WithReference(from->offset, from->source, uint16_t((1u << 7) - 1))), MPCA_OK);
  // PALN cut inside the first map reference, just after it, and inside a
  // later one: TRUNCATED.
  for (size_t length : {size_t(3), size_t(6), entries[1].offset + 3}) {
    test::RawFile cut = raw;
    cut.chunks[size_t(paln)].payload.resize(length);
    EXPECT_EQ(Open(test::JoinChunks(cut)), MPCA_ERROR_TRUNCATED) << length;
  }
  // The 6.0 file labelled 5.0 is read without the references' bytes: the
  // first array's shape is then (0, 0), not (7, M).
  std::vector<uint8_t> relabelled = f.with;
  relabelled[8] = 5;
  EXPECT_EQ(Open(relabelled), MPCA_ERROR_MALFORMED);
}

// The part table's entry of part `p`: its flags byte (spec 4.8).
uint8_t& PartFlags(test::RawFile& raw, uint32_t p) {
  return raw.chunks[size_t(test::FindChunk(raw, format::kChunkParts))].payload[4 + 9 * size_t(p) + 8];
}

// A source that has no maps of its own, or maps of the other kind, is
// MALFORMED. Built from the 6.0 file: part 0 loses its maps (its PALN
// entry dropped), or its maps become affine (a 12-run entry of zeros),
// and part 1's entry names part 0 as its source.
TEST(MapReferences, ASourceWithoutMapsOrOfAnotherKindIsMalformed) {
  const test::RawFile raw = test::SplitChunks(Files().with);
  const int paln = test::FindChunk(raw, format::kChunkPartAlignment);
  const std::vector<Entry> entries = References(raw.chunks[size_t(paln)]);
  ASSERT_GE(entries.size(), 2u);
  uint32_t frames;
  std::memcpy(&frames, raw.chunks[size_t(test::FindChunk(raw, format::kChunkHeader))].payload.data() + 4, 4);
  ASSERT_EQ(PartFlags(const_cast<test::RawFile&>(raw), 0), format::kPartFlagAligned | format::kPartFlagSimilarity);
  auto with_part1_from_part0 = [&](test::RawFile file, const std::vector<uint8_t>& entry0) {
    std::vector<uint8_t>& p = file.chunks[size_t(paln)].payload;
    std::vector<uint8_t> rest(p.begin() + long(entries[1].offset), p.end());
    format::ByteWriter w;
    w.U32(1);  // part 0
    w.U16(1);
    std::memcpy(rest.data(), w.bytes().data(), 6);
    p = entry0;
    p.insert(p.end(), rest.begin(), rest.end());
    return test::JoinChunks(file);
  };
  // Part 0 without maps of its own (so without a PALN entry).
  test::RawFile no_maps = raw;
  PartFlags(no_maps, 0) = 0;
  const std::vector<uint8_t> file = with_part1_from_part0(no_maps, {});
  EXPECT_EQ(Open(file), MPCA_ERROR_MALFORMED);
  // Part 0 with affine maps (12 runs of zeros, width 0), part 1 similarity.
  test::RawFile affine = raw;
  PartFlags(affine, 0) = format::kPartFlagAligned;
  format::ByteWriter entry0;
  entry0.U32(0);
  entry0.U16(0);
  entry0.U32(format::kAlignEntries);
  entry0.U32(frames);
  for (int e = 0; e < format::kAlignEntries; ++e) entry0.F32(1.0f);
  entry0.U8(0);
  entry0.U8(0);
  entry0.U32(0);
  const std::vector<uint8_t> mixed = with_part1_from_part0(affine, entry0.bytes());
  EXPECT_EQ(Open(mixed), MPCA_ERROR_MALFORMED);
  // The same file with part 1's reference removed opens: the refusal was
  // the kind, not the crafted entry.
  test::RawFile mixed_raw = test::SplitChunks(mixed);
  std::vector<uint8_t>& p = mixed_raw.chunks[size_t(paln)].payload;
  const size_t part1 = entry0.bytes().size();
  std::memset(p.data() + part1, 0, 6);
  EXPECT_EQ(Open(test::JoinChunks(mixed_raw)), MPCA_OK);
  // The other direction, where a missing check would read past the
  // source: part 1 affine (12 runs, mask bits up to 11) from part 0's
  // similarity maps (7 runs).
  test::RawFile wide = raw;
  PartFlags(wide, 1) = format::kPartFlagAligned;
  std::vector<uint8_t>& q = wide.chunks[size_t(paln)].payload;
  std::vector<uint8_t> rest(q.begin() + long(entries[2].offset), q.end());
  q.resize(entries[1].offset);
  format::ByteWriter entry1;
  entry1.U32(1);  // part 0
  entry1.U16(0x0FFF);
  for (size_t i = 6; i < entry0.bytes().size(); ++i) entry1.U8(entry0.bytes()[i]);  // the 12-run array of zeros
  q.insert(q.end(), entry1.bytes().begin(), entry1.bytes().end());
  q.insert(q.end(), rest.begin(), rest.end());
  EXPECT_EQ(Open(test::JoinChunks(wide)), MPCA_ERROR_MALFORMED);
}

// Every allocation of opening a 6.0 file refused in turn: each open fails
// cleanly (OUT_OF_MEMORY) with every block given back, and with no refusal
// it opens. So the map integers are drawn through the caller's allocator
// and freed on every path.
TEST(MapReferences, EveryRefusedAllocationFailsCleanly) {
  const std::vector<uint8_t> file =
      io::ReadFileBytes(std::string(MPCA_SOURCE_DIR) + "/corpus/conformance/crossing-r16f60-maps-v6.0.mpca");
  test::ExpectEveryRefusedAllocationFailsCleanly(file);
}

}  // namespace
