// Mesh prediction of means and bases (predictor 3, version 4.0 files):
// the decoder against residuals worked out by hand from the spec's
// formula, the version rules on every array, and what a user relies on:
// version 4 files decode to the input within the target, and corpus files
// get smaller.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <set>
#include <zstd.h>

#include "codec/common/mesh_neighbours.h"
#include "codec/common/metrics.h"
#include "codec/dec/dec_int_stream.h"
#include "codec/enc/decode_animation.h"
#include "codec/enc/enc_topology.h"
#include "codec/enc/encoder.h"
#include "corpus/families.h"
#include "format/byte_reader.h"
#include "format/byte_writer.h"
#include "format/format_shared.h"
#include "io/file_util.h"
#include "io/input.h"
#include "mpca/mpca.h"
#include "tests/chunk_edit.h"
#include "tests/test_support.h"

using namespace mpca;

namespace {

// Five vertices, three triangles: 0-1-2, 1-3-2, 2-3-4.
const std::vector<uint32_t> kTriangles = {0, 1, 2, 1, 3, 2, 2, 3, 4};

struct Adjacency {
  std::vector<uint32_t> offsets, indices;
};
Adjacency Build(const std::vector<uint32_t>& triangles, uint32_t n) {
  Adjacency a;
  a.offsets.resize(n + 1);
  a.indices.resize(AdjacencySlots(triangles.size() / 3));
  std::vector<uint32_t> cursor(n);
  BuildAdjacency(triangles.data(), triangles.size() / 3, n, a.offsets.data(), a.indices.data(), cursor.data());
  a.indices.resize(a.offsets[n]);
  return a;
}

uint32_t Zigzag(int32_t v) { return (uint32_t(v) << 1) ^ uint32_t(v >> 31); }

// A one-run quantized array with predictor 3, width 4, step 1, holding
// `residuals`.
std::vector<uint8_t> MeshArray(const std::vector<int32_t>& residuals, uint8_t predictor = format::kPredictMesh) {
  const size_t n = residuals.size();
  std::vector<uint8_t> planes(4 * n);
  for (size_t i = 0; i < n; ++i)
    for (int b = 0; b < 4; ++b) planes[size_t(b) * n + i] = uint8_t(Zigzag(residuals[i]) >> (8 * b));
  std::vector<uint8_t> packed(ZSTD_compressBound(planes.size()));
  packed.resize(ZSTD_compress(packed.data(), packed.size(), planes.data(), planes.size(), 3));
  format::ByteWriter w;
  w.U32(1);
  w.U32(uint32_t(n));
  w.F32(1.0f);
  w.U8(predictor);
  w.U8(4);
  w.U32(uint32_t(packed.size()));
  w.Bytes(packed.data(), packed.size());
  return w.Take();
}

TEST(MeshPredictor, DecodesTheResidualsTheSpecDefines) {
  // Values, and each element's earlier neighbours and prediction by the
  // spec's floor((S + floor(c / 2)) / c), worked out by hand:
  //   0: none           -> 0 (no neighbour, first element)
  //   1: {0}            -> 10
  //   2: {0, 1}         -> floor((10 - 8 + 1) / 2) = 1
  //   3: {1, 2}         -> floor((-8 + 3 + 1) / 2) = -2   (the mean -2.5 rounds half up)
  //   4: {2, 3}         -> floor((3 + 100 + 1) / 2) = 52  (51.5 rounds up)
  const std::vector<int32_t> values = {10, -8, 3, 100, -2000000000};
  const std::vector<int32_t> residuals = {10, -18, 2, 102, -2000000052};
  const Adjacency adjacency = Build(kTriangles, 5);
  EXPECT_EQ(adjacency.indices, (std::vector<uint32_t>{1, 2, 0, 2, 3, 0, 1, 3, 4, 1, 2, 4, 2, 3}));
  const std::vector<uint8_t> bytes = MeshArray(residuals);
  dec::Memory memory(nullptr, uint64_t(1) << 30);
  dec::MeshLists lists{adjacency.offsets.data(), adjacency.indices.data(), nullptr, nullptr};
  std::vector<float> out(5);
  format::ByteReader in(bytes.data(), bytes.size());
  ASSERT_EQ(dec::DecodeQuantizedArray(in, 1, 5, memory, out.data(), &lists), MPCA_OK);
  for (size_t i = 0; i < values.size(); ++i) EXPECT_EQ(out[i], float(values[i])) << "element " << i;

  // The same vertices as a part listed in another order (4, 2, 3, 0): each
  // element's earlier neighbours are those earlier *in the part*, so
  // element 1 (vertex 2) is predicted by element 0 (vertex 4) alone.
  const std::vector<uint32_t> vertices = {4, 2, 3, 0};
  std::vector<uint32_t> local(5, kNotInList);
  for (uint32_t j = 0; j < 4; ++j) local[vertices[j]] = j;
  //   0 (v4): none -> 0;  1 (v2): {v4} -> 7;  2 (v3): {v4, v2} -> floor((7 + 1 + 1) / 2) = 4;
  //   3 (v0): {v2} -> 1 (vertex 1, its other neighbour, is not in the part)
  const std::vector<int32_t> part_values = {7, 1, -5, 9};
  const std::vector<int32_t> part_residuals = {7, -6, -9, 8};
  const std::vector<uint8_t> part_bytes = MeshArray(part_residuals);
  dec::MeshLists part_lists{adjacency.offsets.data(), adjacency.indices.data(), vertices.data(), local.data()};
  format::ByteReader part_in(part_bytes.data(), part_bytes.size());
  ASSERT_EQ(dec::DecodeQuantizedArray(part_in, 1, 4, memory, out.data(), &part_lists), MPCA_OK);
  for (size_t i = 0; i < part_values.size(); ++i) EXPECT_EQ(out[i], float(part_values[i])) << "part element " << i;

  // Predictor 3 where the array is not over vertices (no lists) is MALFORMED.
  format::ByteReader again(bytes.data(), bytes.size());
  EXPECT_EQ(dec::DecodeQuantizedArray(again, 1, 5, memory, out.data(), nullptr), MPCA_ERROR_MALFORMED);
  EXPECT_EQ(dec::CheckQuantizedArray(format::ByteReader(bytes.data(), bytes.size()), 1, 5), MPCA_ERROR_MALFORMED);
}

TEST(MeshPredictor, AdjacencyIgnoresTriangleOrderAndFirstCorner) {
  // TOPO keeps the triangle set and each winding, not face order or the
  // first corner: the lists must not depend on them. Repeated edges count once.
  std::vector<uint32_t> shuffled = {3, 4, 2, 2, 0, 1, 2, 1, 3, 0, 1, 2};  // reordered, rotated, one face twice
  const Adjacency a = Build(kTriangles, 5), b = Build(shuffled, 5);
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_EQ(a.indices, b.indices);
}

// Every quantized array of a file with its chunk type, in file order.
struct ArrayUse {
  uint32_t chunk;
  uint8_t predictor;
};
std::vector<ArrayUse> Arrays(const std::vector<uint8_t>& file) {
  std::vector<ArrayUse> out;
  for (const test::RawChunk& c : test::SplitChunks(file).chunks) {
    if (c.type != format::kChunkMean && c.type != format::kChunkBases && c.type != format::kChunkCoefficients &&
        c.type != format::kChunkAlignment && c.type != format::kChunkPartAlignment && c.type != format::kChunkParts)
      continue;
    format::ByteReader in(c.payload.data(), c.payload.size());
    if (c.type == format::kChunkParts) in.Take(size_t(in.U32()) * 9);  // part entries, then ids and weights
    while (in.remaining() > 0) {
      const uint32_t runs = in.U32();
      in.U32();
      in.Take(size_t(runs) * 4);
      const uint8_t predictor = in.U8();
      in.U8();
      in.Take(in.U32());
      EXPECT_TRUE(in.ok());
      if (!in.ok()) break;
      out.push_back({c.type, predictor});
    }
  }
  return out;
}

uint16_t Major(const std::vector<uint8_t>& file) { return uint16_t(file[8] | file[9] << 8); }

TEST(Versions, EveryArrayUsesOnlyWhatItsVersionAllows) {
  // 1.0: predictors 0 and 1; 2.0: 0 to 2; 4.0: 0 to 2, and 3 in MEAN and
  // BASE arrays only. Files of every version the encoder writes.
  std::vector<std::vector<uint8_t>> files;
  for (corpus::Family f : {corpus::Family::kWaves, corpus::Family::kFlag, corpus::Family::kBiped}) {
    const Animation a = corpus::GenerateFamily(f, {16, 40, 30.0});
    for (bool mesh : {true, false}) {
      EncodeOptions o;
      o.mesh_prediction = mesh;
      files.push_back(EncodeMotion(a, o).bytes);  // parts
      o.method = Method::kPca;
      files.push_back(Encode(a, o).bytes);  // one part
    }
  }
  std::set<uint16_t> majors;
  int mesh_arrays = 0;
  for (const auto& file : files) {
    const uint16_t major = Major(file);
    majors.insert(major);
    int uses = 0;
    for (const ArrayUse& u : Arrays(file)) {
      const bool vertex_array = u.chunk == format::kChunkMean || u.chunk == format::kChunkBases;
      const int allowed = major == 1 ? 1 : major == 4 && vertex_array ? 3 : 2;
      EXPECT_LE(int(u.predictor), allowed) << "version " << major;
      uses += u.predictor == format::kPredictMesh ? 1 : 0;
    }
    // A 4.0 file is written only where some array takes mesh prediction.
    if (major == 4) EXPECT_GT(uses, 0);
    mesh_arrays += uses;
  }
  EXPECT_EQ(majors, (std::set<uint16_t>{1, 2, 4}));
  EXPECT_GT(mesh_arrays, 0);
}

// What a user relies on: a version 4 file, of parts or of one part,
// decodes to the input within the target, with the input's triangles.
TEST(MeshPredictor, Version4FilesMeetTheTargetAgainstTheInput) {
  for (bool parts : {true, false}) {
    const Animation a = corpus::GenerateFamily(corpus::Family::kWaves, {16, 40, 30.0});
    EncodeOptions o;
    o.target_error = 0.2;
    const EncodeResult r = parts ? EncodeMotion(a, o) : EncodePca(a, o);
    ASSERT_EQ(Major(r.bytes), 4) << (parts ? "parts" : "one part");
    const Animation back = DecodeAnimation(r.bytes, "v4");
    EXPECT_LE(MeasureError(a, back.positions.data()).kg_percent, o.target_error);
    EXPECT_EQ(enc::CanonicalTriangles(back.triangles), enc::CanonicalTriangles(a.triangles));
    mpca_decoder* d = nullptr;
    ASSERT_EQ(mpca_decoder_create(r.bytes.data(), r.bytes.size(), nullptr, nullptr, &d), MPCA_OK);
    mpca_info info;
    mpca_decoder_info(d, &info);
    mpca_decoder_destroy(d);
    EXPECT_EQ(info.version_major, 4);
    EXPECT_EQ(info.part_count > 1, parts);
  }
}

// Version rules at the decoder: predictor 3 in a 2.0 file, or in a 4.0
// array that is not over vertices, is MALFORMED; so is a 4.0 stream inside
// a version 3 window (spec 4.10: a window is a 1.0 or 2.0 stream).
TEST(SpecRules, MeshPredictorOutsideVersion4MeanAndBaseIsMalformed) {
  const Animation a = corpus::GenerateFamily(corpus::Family::kWaves, {16, 40, 30.0});
  const std::vector<uint8_t> v4 = EncodeMotion(a, EncodeOptions()).bytes;
  ASSERT_EQ(Major(v4), 4);
  auto open = [](const std::vector<uint8_t>& bytes) {
    mpca_decoder* d = nullptr;
    const mpca_status s = mpca_decoder_create(bytes.data(), bytes.size(), nullptr, nullptr, &d);
    mpca_decoder_destroy(d);
    return s;
  };
  ASSERT_EQ(open(v4), MPCA_OK);
  std::vector<uint8_t> relabelled = v4;
  relabelled[8] = 2;
  EXPECT_EQ(open(relabelled), MPCA_ERROR_MALFORMED);
  // COEF's first array, its predictor byte set to 3.
  test::RawFile raw = test::SplitChunks(v4);
  const int coef = test::FindChunk(raw, format::kChunkCoefficients);
  ASSERT_GE(coef, 0);
  auto& payload = raw.chunks[size_t(coef)].payload;
  uint32_t runs;
  std::memcpy(&runs, payload.data(), 4);
  payload.at(8 + 4 * size_t(runs)) = format::kPredictMesh;
  EXPECT_EQ(open(test::JoinChunks(raw)), MPCA_ERROR_MALFORMED);

  test::RawFile windows = test::SplitChunks(
      io::ReadFileBytes(std::string(MPCA_SOURCE_DIR) + "/corpus/conformance/creature-medium-windows-v3.0.mpca"));
  ASSERT_EQ(open(test::JoinChunks(windows)), MPCA_OK);
  const int wind = test::FindChunk(windows, format::kChunkWindow);
  ASSERT_GE(wind, 0);
  windows.chunks[size_t(wind)].payload.at(8) = 4;  // the inner stream's major version
  EXPECT_EQ(open(test::JoinChunks(windows)), MPCA_ERROR_MALFORMED);
}

TEST(CodingTools, MeshPredictionMakesCorpusFilesSmaller) {
  MPCA_REQUIRE_CORPUS();
  // bench/results.md "Coding tools" has every entry; these two are a
  // character of parts and a single connected mesh.
  for (const char* entry : {"chickenCrossing", "horse-gallop"}) {
    const Animation a =
        io::ReadAnimation(test::SharedCorpus() + "/" + entry + "/" + entry + ".pc2", {});
    EncodeOptions o;
    const EncodeResult with = Encode(a, o);
    o.mesh_prediction = false;
    const EncodeResult without = Encode(a, o);
    ASSERT_TRUE(with.target_met && without.target_met) << entry;
    const Animation back = DecodeAnimation(with.bytes, entry);
    EXPECT_LE(MeasureError(a, back.positions.data()).kg_percent, o.target_error) << entry;
    EXPECT_EQ(Major(with.bytes), 4) << entry;
    // Measured 0.85 and 0.88 (bench/results.md); the bar leaves room.
    EXPECT_LE(double(with.bytes.size()), 0.93 * double(without.bytes.size())) << entry;
  }
}

}  // namespace
