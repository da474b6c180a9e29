// Version 8 twins (spec/mpca_format.md, section 4.8's twins array and
// section 3's predictor 4): split copies of a vertex predicted from their
// twin exactly, every other vertex over the mesh with the copies welded.
// The decoder against values worked out by hand and against a brute-force
// transcription of the spec's rule (sets of representatives, nothing of the
// codec's lists); what a user relies on: an encode with twins decodes to
// exactly the frames of the same encode without them and is smaller where
// vertices are split; each defect of the new fields is the spec's code; the
// work bound counts the welded lists; every refused allocation fails cleanly.
#include <gtest/gtest.h>

#include <zstd.h>

#include <cmath>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "codec/dec/dec_memory.h"
#include "codec/dec/dec_model.h"
#include "codec/enc/encoder.h"
#include "codec/enc/enc_stream.h"
#include "codec/enc/enc_topology.h"
#include "corpus/families.h"
#include "format/byte_writer.h"
#include "format/container_writer.h"
#include "format/format_shared.h"
#include "io/file_util.h"
#include "io/input.h"
#include "mpca/mpca.h"
#include "tests/chunk_edit.h"
#include "tests/failing_allocator.h"
#include "tests/test_support.h"

using namespace mpca;

namespace {

// Two triangles cut apart along their shared edge, as a UV seam leaves
// them: vertices 3 and 4 are copies of 1 and 2.
const std::vector<uint32_t> kTriangles = {0, 1, 2, 3, 4, 5};
constexpr uint32_t kVertices = 6, kFrames = 2;

// Spec section 3, predictor 4, transcribed directly: representatives by
// following the offsets, then for each representative the set of
// representatives below it of the elements next to any member of its
// group. `vertex[j]` is element j's vertex; `values` one run.
std::vector<int32_t> Predictor4Residuals(const std::vector<uint32_t>& vertex, const std::vector<uint32_t>& twins,
                                         const std::vector<int32_t>& values) {
  const size_t n = vertex.size();
  std::vector<size_t> rep(n);
  // (An offset past the part's start, which a defect test writes, is taken
  // as none here: the decoder refuses the file before predicting.)
  for (size_t j = 0; j < n; ++j) rep[j] = twins[j] && twins[j] <= j ? rep[j - twins[j]] : j;
  auto neighbours = [&](uint32_t a, uint32_t b) {
    for (size_t t = 0; t < kTriangles.size(); t += 3) {
      std::set<uint32_t> corners(kTriangles.begin() + long(t), kTriangles.begin() + long(t) + 3);
      if (a != b && corners.count(a) && corners.count(b)) return true;
    }
    return false;
  };
  std::vector<int32_t> residuals(n);
  for (size_t j = 0; j < n; ++j) {
    int64_t prediction;
    if (rep[j] != j) {
      prediction = values[rep[j]];
    } else {
      std::set<size_t> welded;
      for (size_t member = 0; member < n; ++member) {
        if (rep[member] != j) continue;
        for (size_t other = 0; other < n; ++other)
          if (neighbours(vertex[member], vertex[other]) && rep[other] < j) welded.insert(rep[other]);
      }
      int64_t sum = 0;
      for (size_t r : welded) sum += values[r];
      const int64_t c = int64_t(welded.size());
      prediction = c ? int64_t(std::floor(double(sum + c / 2) / double(c))) : (j ? values[j - 1] : 0);
    }
    residuals[j] = int32_t(int64_t(values[j]) - prediction);
  }
  return residuals;
}

// A quantized array (spec section 3) of the given residuals: width 4 in
// one zstd frame, or width 0 when all are zero.
std::vector<uint8_t> Array(uint32_t runs, uint32_t length, float step, uint8_t predictor,
                           const std::vector<int32_t>& residuals) {
  format::ByteWriter w;
  w.U32(runs);
  w.U32(length);
  for (uint32_t r = 0; r < runs; ++r) w.F32(step);
  w.U8(predictor);
  bool zero = true;
  for (int32_t v : residuals) zero = zero && v == 0;
  if (zero) {
    w.U8(0);
    w.U32(0);
    return w.Take();
  }
  const size_t count = residuals.size();
  std::vector<uint8_t> planes(4 * count);
  for (size_t i = 0; i < count; ++i) {
    const uint32_t z = (uint32_t(residuals[i]) << 1) ^ uint32_t(residuals[i] >> 31);
    for (int b = 0; b < 4; ++b) planes[size_t(b) * count + i] = uint8_t(z >> (8 * b));
  }
  std::vector<uint8_t> frame(ZSTD_compressBound(planes.size()));
  frame.resize(ZSTD_compress(frame.data(), frame.size(), planes.data(), planes.size(), 1));
  w.U8(4);
  w.U32(uint32_t(frame.size()));
  w.Bytes(frame);
  return w.Take();
}

struct HandFile {
  std::vector<uint32_t> ids = {0, 1, 2, 3, 4, 5};    // element j's vertex
  std::vector<uint32_t> twins = {0, 0, 0, 2, 2, 0};  // 3 is a copy of 1, 4 of 2
  float twin_step = 1.0f;
  uint16_t major = 8;
  bool twins_array = true;
  bool byte_after_twins = false;
  uint8_t id_predictor = format::kPredictNone;
  uint8_t mean_predictor = format::kPredictWelded;
  // The mean, per coordinate, by element; copies equal their twins.
  std::vector<std::vector<int32_t>> mean = {{10, 20, 40, 20, 40, 7}, {-3, 5, 9, 5, 9, 100}, {0, -8, 2, -8, 2, -1}};
  std::vector<uint8_t> Bytes() const {
    format::ContainerWriter file(major, 0);
    format::ByteWriter head;
    head.U32(kVertices);
    head.U32(kFrames);
    head.U32(uint32_t(kTriangles.size() / 3));
    head.F32(30.0f);
    head.U8(format::kMethodParts);
    head.U8(0);
    head.U16(0);
    head.U32(0);  // K = 0: every frame is the mean
    file.AddChunk(format::kChunkHeader, true, head.bytes());
    file.AddChunk(format::kChunkTopology, true, enc::EncodeTopology(kTriangles, kVertices).payload);
    format::ByteWriter part;
    part.U32(1);
    part.U32(kVertices);
    part.U32(0);
    part.U8(0);
    part.Bytes(Array(1, kVertices, 1.0f, id_predictor, {ids.begin(), ids.end()}));
    part.Bytes(Array(1, kVertices, 1.0f, format::kPredictNone, std::vector<int32_t>(kVertices, 1)));
    if (twins_array) part.Bytes(Array(1, kVertices, twin_step, format::kPredictNone, {twins.begin(), twins.end()}));
    if (byte_after_twins) part.U8(0);
    file.AddChunk(format::kChunkParts, true, part.bytes());
    std::vector<int32_t> residuals;
    for (const auto& run : mean) {
      // Predictor 3 is predictor 4 without twins.
      const std::vector<uint32_t> none(kVertices, 0);
      const std::vector<int32_t> r =
          Predictor4Residuals(ids, mean_predictor == format::kPredictWelded ? twins : none, run);
      residuals.insert(residuals.end(), r.begin(), r.end());
    }
    file.AddChunk(format::kChunkMean, true, Array(3, kVertices, 0.5f, mean_predictor, residuals));
    file.AddChunk(format::kChunkBases, true, Array(0, kVertices, 1.0f, format::kPredictNone, {}));
    file.AddChunk(format::kChunkCoefficients, true, Array(0, kFrames, 1.0f, format::kPredictNone, {}));
    return file.Finish();
  }
};

// Frame 0 of `file` (K = 0: the mean), vertex-major x y z.
std::vector<float> FirstFrame(const std::vector<uint8_t>& file) {
  mpca_decoder* d = nullptr;
  EXPECT_EQ(mpca_decoder_create(file.data(), file.size(), nullptr, nullptr, &d), MPCA_OK);
  std::vector<float> out(3 * kVertices, NAN);
  if (d) EXPECT_EQ(mpca_decoder_decode_frame(d, 0, out.data(), 12, out.size() * sizeof(float)), MPCA_OK);
  mpca_decoder_destroy(d);
  return out;
}

void ExpectMean(const HandFile& h) {
  const std::vector<float> frame = FirstFrame(h.Bytes());
  for (uint32_t j = 0; j < kVertices; ++j)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(frame[3 * h.ids[j] + size_t(c)], float(h.mean[size_t(c)][j]) * 0.5f) << "element " << j << " axis " << c;
}

TEST(Twins, TheTranscriptionAgreesWithTheSpecWorkedByHand) {
  // Element 1's group {1, 3} meets 0 (and 2, 4, 5, none earlier): 10.
  // Element 2's group {2, 4} meets 0 and 1 (and 3, whose representative
  // is 1 again, counted once): (10 + 20 + 1) / 2 = 15. Copies 3 and 4 take
  // 20 and 40 exactly. Element 5 meets 3 and 4, that is 1 and 2:
  // (20 + 40 + 1) / 2 = 30.
  const HandFile h;
  EXPECT_EQ(Predictor4Residuals(h.ids, h.twins, h.mean[0]), (std::vector<int32_t>{10, 10, 25, 0, 0, -23}));
}

TEST(Twins, DecoderPredictsCopiesFromTheirTwinAndTheRestOverTheWeldedMesh) {
  ExpectMean(HandFile());
  // Not in input order, so the part maps vertices to elements: element j is
  // vertex 5 - j, and now 4 (vertex 1) copies 2 (vertex 3), 3 copies 1.
  HandFile reversed;
  reversed.ids = {5, 4, 3, 2, 1, 0};
  reversed.twins = {0, 0, 0, 2, 2, 0};
  reversed.mean = {{7, 40, 20, 40, 20, 10}, {100, 9, 5, 9, 5, -3}, {-1, 2, -8, 2, -8, 0}};
  ExpectMean(reversed);
  // A chain: element 4 copies 3, which copies 1 (the representative of
  // both, and what both are predicted from); 2 has no twin. The copies'
  // values differ from their twins' in some runs (their residuals code it).
  HandFile chain;
  chain.twins = {0, 0, 0, 2, 1, 0};
  chain.mean = {{10, 20, 40, 25, 30, 7}, {1, 2, 3, 2, 2, 4}, {5, 6, 7, 6, -6, 8}};
  ExpectMean(chain);
  // Welding reaches past a representative's own vertex: element j is
  // vertex {5, 0, 1, 2, 3, 4}[j], so element 2 (vertex 1) has earlier
  // neighbour 1 (vertex 0) of its own and 0 (vertex 5) through its copy 4
  // (vertex 3); element 3 (vertex 2) has 1 and 2, and 0 through its copy 5.
  HandFile welded;
  welded.ids = {5, 0, 1, 2, 3, 4};
  welded.twins = {0, 0, 0, 0, 2, 2};
  welded.mean = {{7, 10, 20, 40, 21, 40}, {100, -3, 5, 9, 5, 8}, {-1, 0, -8, 2, -8, 2}};
  ExpectMean(welded);
  // An offset of j: a copy of the part's first element.
  HandFile first;
  first.twins = {0, 0, 0, 3, 2, 0};
  first.mean = {{10, 20, 40, 10, 40, 7}, {1, 2, 3, 1, 3, 4}, {5, 6, 7, 5, 7, 8}};
  ExpectMean(first);
  // No twins: predictor 4 is predictor 3.
  HandFile none;
  none.twins = {0, 0, 0, 0, 0, 0};
  ExpectMean(none);
}

TEST(Twins, DefectsOfTheNewFieldsAreMalformed) {
  auto open = [](const HandFile& h) { return test::OpenStatus(h.Bytes()); };
  ASSERT_EQ(open(HandFile()), MPCA_OK);
  HandFile h;
  h.twins = {0, 0, 0, 4, 2, 0};  // element 3 cannot copy element -1
  EXPECT_EQ(open(h), MPCA_ERROR_MALFORMED);
  h.twins = {1, 0, 0, 0, 0, 0};  // nor element 0 anything
  EXPECT_EQ(open(h), MPCA_ERROR_MALFORMED);
  h.twins = {0, 0, 0, 2, uint32_t(-1), 0};  // negative
  EXPECT_EQ(open(h), MPCA_ERROR_MALFORMED);
  h = HandFile();
  h.twin_step = 0.5f;  // offsets 1 (0.5 · 2) and 0.5: not an integer
  h.twins = {0, 0, 0, 2, 1, 0};
  EXPECT_EQ(open(h), MPCA_ERROR_MALFORMED);
  h = HandFile();
  h.byte_after_twins = true;  // nothing may follow the twins array
  EXPECT_EQ(open(h), MPCA_ERROR_MALFORMED);
  h = HandFile();
  h.twins_array = false;  // version 8 requires it
  EXPECT_EQ(open(h), MPCA_ERROR_TRUNCATED);
  h.major = 7;  // predictor 4 is version 8's
  EXPECT_EQ(open(h), MPCA_ERROR_MALFORMED);
  h.mean_predictor = format::kPredictMesh;  // and without it, a 7.0 file that opens
  EXPECT_EQ(open(h), MPCA_OK);
  h.twins_array = true;  // a 7.0 part table ends at the weights
  EXPECT_EQ(open(h), MPCA_ERROR_MALFORMED);
  h = HandFile();
  h.id_predictor = format::kPredictWelded;  // only MEAN and BASE arrays
  EXPECT_EQ(open(h), MPCA_ERROR_MALFORMED);
}

// Spec section 6: a part with twins adds its visits again and 3(k + 1)
// times its welded pairs. Here: every vertex has degree 2 (12 visits);
// earlier pairs 1 + 2 + 1 + 2 = 6, so 3 · 6 = 18; welded pairs: element 1
// {0}, 2 {0, 1}, 5 {1, 2}, so 3 · 5 = 15. 12 + 18 + 12 + 15 = 57; without
// twins 12 + 18 = 30.
TEST(Twins, TheWorkBoundCountsTheWeldedLists) {
  auto open = test::OpenWithWorkLimit;
  const std::vector<uint8_t> with = HandFile().Bytes();
  EXPECT_EQ(open(with, 57), MPCA_OK);
  EXPECT_EQ(open(with, 56), MPCA_ERROR_LIMIT_EXCEEDED);
  // Element j is vertex {5, 0, 1, 2, 3, 4}[j], 3 copies 1 and 4 copies 2
  // (elements 4 and 5 copy 2 and 3): earlier pairs 0 + 0 + 1 + 2 + 1 + 2 =
  // 6; welded pairs: element 2 {1, 0}, 3 {1, 2, 0}, so 5 again, where
  // lists from the representatives' own vertices alone would hold 3.
  HandFile welded;
  welded.ids = {5, 0, 1, 2, 3, 4};
  welded.twins = {0, 0, 0, 0, 2, 2};
  welded.mean = {{7, 10, 20, 40, 20, 40}, {1, 2, 3, 4, 3, 4}, {0, 0, 0, 0, 0, 0}};
  EXPECT_EQ(open(welded.Bytes(), 57), MPCA_OK);
  EXPECT_EQ(open(welded.Bytes(), 56), MPCA_ERROR_LIMIT_EXCEEDED);
  HandFile none;
  none.twins = {0, 0, 0, 0, 0, 0};
  EXPECT_EQ(open(none.Bytes(), 30), MPCA_OK);
  EXPECT_EQ(open(none.Bytes(), 29), MPCA_ERROR_LIMIT_EXCEEDED);
}

TEST(Twins, EveryRefusedAllocationFailsCleanly) {
  test::ExpectEveryRefusedAllocationFailsCleanly(HandFile().Bytes());
}

// The encoder: the generated seamed biped (split where its UV charts meet)
// takes twins in a single-pass file, where its vertices stay in input order
// (chart by chart, so a copy lies far from its twin); the same encode
// without them decodes to the same frames, bit for bit, and is larger. The
// welded biped has none to take. (A file of parts lists each part's copies
// side by side, where the delta predictor already finds them: there the
// twins array does not pay for itself, and the encoder leaves it out.)
TEST(Twins, SplitCopiesCostLessAndDecodeTheSame) {
  const Animation a = corpus::GenerateFamily(corpus::Family::kSeamedBiped, {12, 40, 30.0});
  EncodeOptions o;
  const std::vector<uint8_t> with = EncodePca(a, o).bytes;
  o.twins = false;
  const std::vector<uint8_t> without = EncodePca(a, o).bytes;
  std::printf("[ twins    ] seamed biped, single pass: %zu bytes with twins, %zu without (%.3f)\n", with.size(),
              without.size(), double(with.size()) / double(without.size()));
  ASSERT_EQ(with[8], 8);
  ASSERT_LE(without[8], 7);
  EXPECT_LT(double(with.size()), 0.9 * double(without.size()));
  test::ExpectSameFrames(with, without);
  test::ExpectEveryRefusedAllocationFailsCleanly(with);
  // The default (which also tries parts) keeps the smaller.
  const std::vector<uint8_t> chosen = Encode(a, EncodeOptions()).bytes;
  EXPECT_LE(chosen.size(), with.size());
  // A file of parts, where each part's copies lie side by side and the
  // twins array does not pay for itself: the encoder leaves it out.
  EncodeOptions parts;
  const std::vector<uint8_t> motion = EncodeMotion(a, parts).bytes;
  parts.twins = false;
  const std::vector<uint8_t> motion_without = EncodeMotion(a, parts).bytes;
  EXPECT_LE(motion[8], 7);
  EXPECT_EQ(motion.size(), motion_without.size());
  const Animation welded = corpus::GenerateFamily(corpus::Family::kBiped, {12, 40, 30.0});
  EXPECT_LE(Encode(welded, EncodeOptions()).bytes[8], 7);
}

// A part with its own maps in an 8.0 file: PALN in version 6's layout (a
// map reference before each array), as in every 7.0 file. A stream written
// directly: one part of the seamed biped with affine maps near the
// identity, its mean the first frame and its basis the motion to the last.
std::vector<uint8_t> SeamedWithMaps(bool twins) {
  static const Animation a = corpus::GenerateFamily(corpus::Family::kSeamedBiped, {12, 20, 30.0});
  const uint32_t n = a.vertex_count, frames = a.frame_count;
  enc::StreamContents c;
  c.vertex_count = n;
  c.frame_count = frames;
  c.triangle_count = uint32_t(a.triangle_count());
  c.topology = enc::EncodeTopology(a.triangles, n).payload;
  c.triangles = &a.triangles;
  c.multipart = true;
  c.mesh_prediction = true;
  c.rans = true;
  c.twins = twins;
  c.parts.resize(1);
  enc::PartStream& p = c.parts[0];
  for (uint32_t v = 0; v < n; ++v) p.vertices.push_back(v);
  p.weights.assign(n, 255);
  p.component_count = 1;
  p.own_alignment = true;
  auto array = [](uint32_t runs, uint32_t length, float step) {
    enc::QuantizedArray q;
    q.runs = runs;
    q.run_length = length;
    q.steps.assign(runs, step);
    q.values.assign(size_t(runs) * length, 0);
    return q;
  };
  p.mean = array(3, n, 1e-3f);
  p.bases = array(3, n, 1e-3f);
  for (uint32_t c3 = 0; c3 < 3; ++c3)
    for (uint32_t v = 0; v < n; ++v) {
      const float first = a.Frame(0)[3 * v + c3], last = a.Frame(frames - 1)[3 * v + c3];
      p.mean.values[size_t(c3) * n + v] = int32_t(std::lround(first / 1e-3f));
      p.bases.values[size_t(c3) * n + v] = int32_t(std::lround((last - first) / 1e-3f));
    }
  p.coefficients = array(1, frames, 1e-2f);
  for (uint32_t f = 0; f < frames; ++f) p.coefficients.values[f] = int32_t(100 * f / (frames - 1));
  p.alignment = array(12, frames, 1e-3f);
  for (uint32_t f = 0; f < frames; ++f)
    for (uint32_t e : {0u, 5u, 10u}) p.alignment.values[size_t(e) * frames + f] = 1000 + int32_t(f % 3);
  return enc::WriteStream(c);
}

TEST(Twins, PartMapsInAVersion8FileHaveVersion6sLayout) {
  const std::vector<uint8_t> with = SeamedWithMaps(true), without = SeamedWithMaps(false);
  ASSERT_EQ(with[8], 8);
  ASSERT_LE(without[8], 7);
  const test::RawFile raw = test::SplitChunks(with);
  const int paln = test::FindChunk(raw, format::kChunkPartAlignment);
  ASSERT_GE(paln, 0);
  // Six bytes of map reference (source 0, mask 0), then the array's runs.
  const std::vector<uint8_t>& payload = raw.chunks[size_t(paln)].payload;
  ASSERT_GE(payload.size(), 10u);
  EXPECT_EQ(std::vector<uint8_t>(payload.begin(), payload.begin() + 6), std::vector<uint8_t>(6, 0));
  uint32_t runs = 0;
  std::memcpy(&runs, payload.data() + 6, 4);
  EXPECT_EQ(runs, 12u);
  ASSERT_EQ(test::OpenStatus(with), MPCA_OK);
  test::ExpectSameFrames(with, without);
}

// Fox, a glTF character with every triangle's corners split apart: the
// default encode with twins against the same without, at both targets.
TEST(Twins, FoxIsMuchSmallerWithTwins) {
  const std::string corpus = test::SharedCorpus();
  if (corpus.empty()) GTEST_SKIP() << "../shared/corpus is absent";
  const Animation a = io::ReadAnimation(corpus + "/Fox/Fox.pc2", io::InputOptions());
  for (double target : {0.5, 0.1}) {
    EncodeOptions o;
    o.target_error = target;
    const std::vector<uint8_t> with = Encode(a, o).bytes;
    o.twins = false;
    const std::vector<uint8_t> without = Encode(a, o).bytes;
    EXPECT_EQ(with[8], 8);
    EXPECT_LT(double(with.size()), 0.75 * double(without.size())) << target << " %";
    EncodeOptions single = o;  // the same single-pass encode with and without: the same frames
    const std::vector<uint8_t> single_without = EncodePca(a, single).bytes;
    single.twins = true;
    test::ExpectSameFrames(EncodePca(a, single).bytes, single_without);
    std::printf("[ twins    ] Fox at %.1f %%: %zu bytes with twins, %zu without (%.3f)\n", target, with.size(),
                without.size(), double(with.size()) / double(without.size()));
  }
}

}  // namespace
