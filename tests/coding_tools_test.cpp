// Mesh prediction of means and bases (predictor 3, version 4.0 files):
// the decoder against residuals worked out by hand from the spec's
// formula, the version rules on every array, and what a user relies on:
// version 4 files decode to the input within the target, and corpus files
// get smaller.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <zstd.h>

#include "codec/common/mesh_neighbours.h"
#include "codec/common/metrics.h"
#include "codec/dec/dec_int_stream.h"
#include "codec/dec/dec_model.h"
#include "codec/enc/enc_rans.h"
#include "codec/enc/enc_stream.h"
#include "codec/enc/decode_animation.h"
#include "codec/enc/enc_topology.h"
#include "codec/enc/encoder.h"
#include "corpus/families.h"
#include "corpus/generator.h"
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
// The earlier-neighbour lists of a part (vertices null: every vertex in order).
Adjacency Lists(const Adjacency& mesh, const std::vector<uint32_t>* vertices, uint32_t n) {
  std::vector<uint32_t> local;
  if (vertices) {
    local.assign(n, kNotInList);
    for (uint32_t j = 0; j < vertices->size(); ++j) local[(*vertices)[j]] = j;
  }
  const uint32_t count = vertices ? uint32_t(vertices->size()) : n;
  Adjacency l;
  l.offsets.resize(count + 1);
  const uint32_t* ids = vertices ? vertices->data() : nullptr;
  const uint32_t* map = vertices ? local.data() : nullptr;
  BuildEarlierNeighbours(mesh.offsets.data(), mesh.indices.data(), ids, map, count, l.offsets.data(), nullptr);
  l.indices.resize(l.offsets[count]);
  BuildEarlierNeighbours(mesh.offsets.data(), mesh.indices.data(), ids, map, count, l.offsets.data(), l.indices.data());
  return l;
}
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
  // Six vertices: the five of kTriangles and vertex 5, joined to 1, 3 and 4.
  std::vector<uint32_t> triangles = kTriangles;
  triangles.insert(triangles.end(), {3, 4, 5, 1, 3, 5});
  // Values, and each element's earlier neighbours and prediction by the
  // spec's floor((S + floor(c / 2)) / c), worked out by hand:
  //   0: none           -> 0 (no neighbour, first element)
  //   1: {0}            -> 10
  //   2: {0, 1}         -> floor((10 - 8 + 1) / 2) = 1
  //   3: {1, 2}         -> floor((-8 + 3 + 1) / 2) = -2   (the mean -2.5 rounds half up)
  //   4: {2, 3}         -> floor((3 + 100 + 1) / 2) = 52  (51.5 rounds up)
  //   5: {1, 3, 4}      -> floor((-8 + 100 - 97 + 1) / 3) = floor(-4/3) = -2 (toward minus infinity, not -1)
  const std::vector<int32_t> values = {10, -8, 3, 100, -97, 7};
  const std::vector<int32_t> residuals = {10, -18, 2, 102, -149, 9};
  const Adjacency adjacency = Build(triangles, 6);
  EXPECT_EQ(adjacency.indices, (std::vector<uint32_t>{1, 2, 0, 2, 3, 5, 0, 1, 3, 4, 1, 2, 4, 5, 2, 3, 5, 1, 3, 4}));
  const Adjacency all = Lists(adjacency, nullptr, 6);
  EXPECT_EQ(all.indices, (std::vector<uint32_t>{0, 0, 1, 1, 2, 2, 3, 1, 3, 4}));
  dec::Memory memory(nullptr, uint64_t(1) << 30);
  auto decode = [&](const std::vector<int32_t>& stored, const Adjacency& lists, uint32_t n) {
    const std::vector<uint8_t> bytes = MeshArray(stored);
    const dec::MeshLists mesh{lists.offsets.data(), lists.indices.data()};
    std::vector<float> out(n);
    format::ByteReader in(bytes.data(), bytes.size());
    EXPECT_EQ(dec::DecodeQuantizedArray(in, 1, n, memory, out.data(), &mesh), MPCA_OK);
    return out;
  };
  std::vector<float> out = decode(residuals, all, 6);
  for (size_t i = 0; i < values.size(); ++i) EXPECT_EQ(out[i], float(values[i])) << "element " << i;

  // 32-bit wrapping: INT32_MIN after a prediction of 10 is stored as the
  // residual INT32_MIN - 10 (mod 2^32) = 2147483638, and comes back.
  const Adjacency two = Lists(Build({0, 1, 1}, 2), nullptr, 2);  // a degenerate face: 0 and 1 are neighbours
  out = decode({10, 2147483638}, two, 2);
  EXPECT_EQ(out[1], float(INT32_MIN));

  // The same vertices as a part listed in another order (4, 2, 3, 0): each
  // element's earlier neighbours are those earlier *in the part*, so
  // element 1 (vertex 2) is predicted by element 0 (vertex 4) alone.
  const std::vector<uint32_t> vertices = {4, 2, 3, 0};
  //   0 (v4): none -> 0;  1 (v2): {v4} -> 7;  2 (v3): {v4, v2} -> floor((7 + 1 + 1) / 2) = 4;
  //   3 (v0): {v2} -> 1 (vertex 1, its other neighbour, is not in the part)
  const std::vector<int32_t> part_values = {7, 1, -5, 9};
  const std::vector<int32_t> part_residuals = {7, -6, -9, 8};
  out = decode(part_residuals, Lists(adjacency, &vertices, 6), 4);
  for (size_t i = 0; i < part_values.size(); ++i) EXPECT_EQ(out[i], float(part_values[i])) << "part element " << i;

  // Predictor 3 where the array is not over vertices (no lists) is MALFORMED.
  const std::vector<uint8_t> bytes = MeshArray(residuals);
  format::ByteReader again(bytes.data(), bytes.size());
  EXPECT_EQ(dec::DecodeQuantizedArray(again, 1, 6, memory, out.data(), nullptr), MPCA_ERROR_MALFORMED);
  EXPECT_EQ(dec::CheckQuantizedArray(format::ByteReader(bytes.data(), bytes.size()), 1, 6), MPCA_ERROR_MALFORMED);
  // Predictor 4 only where version 8's rules allow it (welded), even where 3 is allowed.
  const std::vector<uint8_t> four = MeshArray(residuals, 4);
  EXPECT_EQ(dec::CheckQuantizedArray(format::ByteReader(four.data(), four.size()), 1, 6, {true, true}), MPCA_ERROR_MALFORMED);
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
  uint8_t predictor, width;
  uint32_t reference_source = 0;  // version 6 PALN entries: their map reference
  uint8_t rans_mode = 0;           // width 8: the payload's mode byte (3 to 5: an earlier array's tables)
};
uint16_t Major(const std::vector<uint8_t>& file) { return uint16_t(file[8] | file[9] << 8); }

std::vector<ArrayUse> Arrays(const std::vector<uint8_t>& file) {
  std::vector<ArrayUse> out;
  const bool references = Major(file) >= 6;  // each PALN array behind six bytes (spec 4.9)
  for (const test::RawChunk& c : test::SplitChunks(file).chunks) {
    if (c.type != format::kChunkMean && c.type != format::kChunkBases && c.type != format::kChunkCoefficients &&
        c.type != format::kChunkAlignment && c.type != format::kChunkPartAlignment && c.type != format::kChunkParts)
      continue;
    format::ByteReader in(c.payload.data(), c.payload.size());
    if (c.type == format::kChunkParts) in.Take(size_t(in.U32()) * 9);  // part entries, then ids and weights
    while (in.remaining() > 0) {
      uint32_t source = 0;
      if (references && c.type == format::kChunkPartAlignment) {
        source = in.U32();
        in.U16();
      }
      const uint32_t runs = in.U32();
      in.U32();
      in.Take(size_t(runs) * 4);
      const uint8_t predictor = in.U8();
      const uint8_t width = in.U8();
      const uint32_t size = in.U32();
      const uint8_t* packed = in.Take(size);
      EXPECT_TRUE(in.ok());
      if (!in.ok()) break;
      out.push_back({c.type, predictor, width, source, width == format::kWidthRans && size ? packed[0] : uint8_t(0)});
    }
  }
  return out;
}


TEST(Versions, EveryArrayUsesOnlyWhatItsVersionAllows) {
  // 1.0: predictors 0 and 1; 2.0: 0 to 2; 4.0: 0 to 2, and 3 in MEAN and
  // BASE arrays only; 5.0: as 4.0, and width 8 in any array; 6.0: as 5.0,
  // and map references in PALN; 7.0: as 6.0, and width-8 modes 3 to 5;
  // 8.0: as 7.0, and predictor 4 in MEAN and BASE arrays (with PART's
  // twins array). Widths 0, 1, 2 and 4 everywhere. Files of every version
  // the encoder writes.
  std::vector<std::vector<uint8_t>> files;
  for (corpus::Family f : {corpus::Family::kWaves, corpus::Family::kFlag, corpus::Family::kBiped}) {
    const Animation a = corpus::GenerateFamily(f, {16, 40, 30.0});
    for (bool mesh : {true, false})
      for (bool rans : {true, false}) {
        EncodeOptions o;
        o.mesh_prediction = mesh;
        o.rans_coding = rans;
        o.table_references = false;
        o.twins = false;
        files.push_back(EncodeMotion(a, o).bytes);  // parts
        o.method = Method::kPca;
        files.push_back(Encode(a, o).bytes);  // one part
      }
    files.push_back(EncodeMotion(a, EncodeOptions()).bytes);  // the defaults: 7.0 where tables are reused
  }
  // A creature whose trial once took width 8 on its bases where the final
  // zstd level then won: it was labelled 4.0 with no array needing it.
  files.push_back(EncodeMotion(corpus::GenerateCreature({40, 16, 60, 30.0}), EncodeOptions()).bytes);
  EncodeOptions six;
  six.table_references = false;
  files.push_back(EncodeMotion(corpus::GenerateFamily(corpus::Family::kCrossing, {16, 60, 30.0}), six).bytes);  // 6.0
  files.push_back(EncodeMotion(corpus::GenerateFamily(corpus::Family::kCrossing, {16, 60, 30.0}), EncodeOptions()).bytes);  // 7.0
  files.push_back(Encode(corpus::GenerateFamily(corpus::Family::kSeamedBiped, {12, 40, 30.0}), EncodeOptions()).bytes);  // 8.0
  std::set<uint16_t> majors;
  int mesh_arrays = 0, rans_arrays = 0;
  for (const auto& file : files) {
    const uint16_t major = Major(file);
    majors.insert(major);
    int uses = 0, coded = 0, referenced = 0, reused = 0, welded = 0;
    for (const ArrayUse& u : Arrays(file)) {
      const bool vertex_array = u.chunk == format::kChunkMean || u.chunk == format::kChunkBases;
      const int allowed = major == 1 ? 1 : major >= 8 && vertex_array ? 4 : major >= 4 && vertex_array ? 3 : 2;
      EXPECT_LE(int(u.predictor), allowed) << "version " << major;
      const bool width_ok = u.width == 0 || u.width == 1 || u.width == 2 || u.width == 4 ||
                            (major >= 5 && u.width == format::kWidthRans);
      EXPECT_TRUE(width_ok) << "width " << int(u.width) << " in version " << major;
      if (u.width == format::kWidthRans) EXPECT_LE(int(u.rans_mode), major >= 7 ? 5 : 2) << "version " << major;
      reused += u.width == format::kWidthRans && u.rans_mode >= 3 ? 1 : 0;
      uses += u.predictor == format::kPredictMesh ? 1 : 0;
      welded += u.predictor == format::kPredictWelded ? 1 : 0;
      coded += u.width == format::kWidthRans ? 1 : 0;
      referenced += u.reference_source != 0 ? 1 : 0;
    }
    // An 8.0 file is written only where some array takes predictor 4; a
    // 7.0 file only where some array reuses tables; a 6.0
    // file only where some part's maps take a reference; a 5.0 file only
    // where some array takes width 8 (and none a reference); a 4.0 file
    // only where some array takes mesh prediction and none width 8.
    EXPECT_LE(major, 8);
    if (major == 8) EXPECT_GT(welded, 0);
    if (major == 7) EXPECT_GT(reused, 0);
    if (major == 6) EXPECT_GT(referenced, 0);
    if (major == 5) EXPECT_GT(coded, 0);
    if (major == 4) EXPECT_GT(uses, 0);
    mesh_arrays += uses;
    rans_arrays += coded;
  }
  EXPECT_EQ(majors, (std::set<uint16_t>{1, 2, 4, 5, 6, 7, 8}));
  EXPECT_GT(mesh_arrays, 0);
  EXPECT_GT(rans_arrays, 0);
}

// A 4.0 file with every array of widths 1, 2 and 4 recoded as width 8:
// its zstd planes unpacked here (libzstd, not the decoder), the codes
// packed by the encoder's rANS, and the file relabelled 5.0.
std::vector<uint8_t> RecodedAsRans(const std::vector<uint8_t>& v4, int* recoded) {
  test::RawFile raw = test::SplitChunks(v4);
  *recoded = 0;
  for (test::RawChunk& c : raw.chunks) {
    if (c.type != format::kChunkMean && c.type != format::kChunkBases && c.type != format::kChunkCoefficients &&
        c.type != format::kChunkAlignment && c.type != format::kChunkPartAlignment && c.type != format::kChunkParts)
      continue;
    format::ByteReader in(c.payload.data(), c.payload.size());
    format::ByteWriter out;
    if (c.type == format::kChunkParts) {
      const uint32_t count = in.U32();
      out.U32(count);
      const uint8_t* entries = in.Take(size_t(count) * 9);
      out.Bytes(entries, size_t(count) * 9);
    }
    while (in.remaining() > 0) {
      const uint32_t runs = in.U32(), run_length = in.U32();
      out.U32(runs);
      out.U32(run_length);
      out.Bytes(in.Take(size_t(runs) * 4), size_t(runs) * 4);
      const uint8_t predictor = in.U8(), width = in.U8();
      const uint32_t size = in.U32();
      const uint8_t* packed = in.Take(size);
      EXPECT_TRUE(in.ok());
      if (!in.ok()) return {};
      out.U8(predictor);
      if (width == 0) {
        out.U8(0);
        out.U32(0);
        continue;
      }
      const size_t count = size_t(runs) * run_length;
      std::vector<uint8_t> planes(count * width);
      EXPECT_EQ(ZSTD_decompress(planes.data(), planes.size(), packed, size), planes.size());
      std::vector<uint32_t> codes(count, 0);
      for (size_t i = 0; i < count; ++i)
        for (uint32_t b = 0; b < width; ++b) codes[i] |= uint32_t(planes[b * count + i]) << (8 * b);
      const std::vector<uint8_t> rans = enc::RansPack(codes, runs, run_length);
      out.U8(format::kWidthRans);
      out.U32(uint32_t(rans.size()));
      out.Bytes(rans.data(), rans.size());
      ++*recoded;
    }
    c.payload = out.Take();
  }
  raw.header[8] = 5;
  return test::JoinChunks(raw);
}

// Width 8 codes the same integers as zstd: a 4.0 file whose arrays are all
// recoded as width 8 decodes to bit-identical frames (the zstd file is the
// reference), for a single-part and a parts file with every array kind
// (global and part maps, part table, predictors 1 to 3).
TEST(Rans, RecodedFilesDecodeExactlyAsTheirZstdOriginals) {
  const Animation a = corpus::GenerateFamily(corpus::Family::kFlag, {16, 40, 30.0});
  std::set<uint32_t> chunks;
  for (bool parts : {false, true}) {
    SCOPED_TRACE(parts ? "parts" : "one part");
    EncodeOptions o;
    o.align = parts ? Alignment::kSimilarity : Alignment::kAffine;
    o.rans_coding = false;
    const std::vector<uint8_t> zstd = (parts ? EncodeMotion(a, o) : EncodePca(a, o)).bytes;
    ASSERT_EQ(Major(zstd), 4);
    int recoded = 0;
    const std::vector<uint8_t> rans = RecodedAsRans(zstd, &recoded);
    for (const ArrayUse& u : Arrays(rans))
      if (u.width == format::kWidthRans) chunks.insert(u.chunk);
    EXPECT_GE(recoded, 5);
    const Animation x = DecodeAnimation(zstd, "zstd"), y = DecodeAnimation(rans, "rans");
    ASSERT_EQ(x.positions.size(), y.positions.size());
    EXPECT_EQ(std::memcmp(x.positions.data(), y.positions.data(), x.positions.size() * sizeof(float)), 0);
    // Relabelled 4.0, the recoded file is refused: width 8 is version 5's.
    std::vector<uint8_t> relabelled = rans;
    relabelled[8] = 4;
    mpca_decoder* d = nullptr;
    EXPECT_EQ(mpca_decoder_create(relabelled.data(), relabelled.size(), nullptr, nullptr, &d), MPCA_ERROR_MALFORMED);
    mpca_decoder_destroy(d);
  }
  EXPECT_EQ(chunks, (std::set<uint32_t>{format::kChunkMean, format::kChunkBases, format::kChunkCoefficients,
                                        format::kChunkAlignment, format::kChunkPartAlignment, format::kChunkParts}));
}

// What a user relies on: a version 4 or 5 file, of parts or of one part,
// decodes to the input within the target, with the input's triangles.
TEST(MeshPredictor, Version4And5FilesMeetTheTargetAgainstTheInput) {
  for (bool parts : {true, false})
  for (bool rans : {false, true}) {
    SCOPED_TRACE(std::string(parts ? "parts" : "one part") + (rans ? ", rANS" : ""));
    const Animation a = corpus::GenerateFamily(corpus::Family::kWaves, {16, 40, 30.0});
    EncodeOptions o;
    o.target_error = 0.2;
    o.rans_coding = rans;
    o.table_references = false;  // version 7: table_reference_test
    const EncodeResult r = parts ? EncodeMotion(a, o) : EncodePca(a, o);
    const int major = rans ? 5 : 4;
    ASSERT_EQ(Major(r.bytes), major);
    const Animation back = DecodeAnimation(r.bytes, "v4");
    EXPECT_LE(MeasureError(a, back.positions.data()).kg_percent, o.target_error);
    EXPECT_EQ(enc::CanonicalTriangles(back.triangles), enc::CanonicalTriangles(a.triangles));
    mpca_decoder* d = nullptr;
    ASSERT_EQ(mpca_decoder_create(r.bytes.data(), r.bytes.size(), nullptr, nullptr, &d), MPCA_OK);
    mpca_info info;
    mpca_decoder_info(d, &info);
    mpca_decoder_destroy(d);
    EXPECT_EQ(info.version_major, major);
    EXPECT_EQ(info.part_count > 1, parts);
  }
}

// Version rules at the decoder: predictor 3 in a 2.0 file, or in a 4.0
// array that is not over vertices, is MALFORMED; so is a 4.0 stream inside
// a version 3 window (spec 4.10: a window is a 1.0 or 2.0 stream).
TEST(SpecRules, MeshPredictorOutsideVersion4MeanAndBaseIsMalformed) {
  const Animation a = corpus::GenerateFamily(corpus::Family::kWaves, {16, 40, 30.0});
  EncodeOptions no_rans;
  no_rans.rans_coding = false;
  const std::vector<uint8_t> v4 = EncodeMotion(a, no_rans).bytes;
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
  // The predictor byte of the first array of a chunk (after `skip` bytes)
  // set to 3: COEF's, and PART's ids (after the part count and 9 bytes per
  // part), neither over a part's vertices.
  auto forged = [&](uint32_t type, bool part_table) {
    test::RawFile raw = test::SplitChunks(v4);
    const int chunk = test::FindChunk(raw, type);
    EXPECT_GE(chunk, 0);
    auto& payload = raw.chunks[size_t(chunk)].payload;
    uint32_t parts = 0, runs = 0;
    if (part_table) std::memcpy(&parts, payload.data(), 4);
    const size_t array = part_table ? 4 + 9 * size_t(parts) : 0;
    std::memcpy(&runs, payload.data() + array, 4);
    payload.at(array + 8 + 4 * size_t(runs)) = format::kPredictMesh;
    return test::JoinChunks(raw);
  };
  EXPECT_EQ(open(forged(format::kChunkCoefficients, false)), MPCA_ERROR_MALFORMED);
  EXPECT_EQ(open(forged(format::kChunkParts, true)), MPCA_ERROR_MALFORMED);

  test::RawFile windows = test::SplitChunks(
      io::ReadFileBytes(std::string(MPCA_SOURCE_DIR) + "/corpus/conformance/creature-medium-windows-v3.0.mpca"));
  ASSERT_EQ(open(test::JoinChunks(windows)), MPCA_OK);
  const int wind = test::FindChunk(windows, format::kChunkWindow);
  ASSERT_GE(wind, 0);
  windows.chunks[size_t(wind)].payload.at(8) = 4;  // the inner stream's major version
  EXPECT_EQ(open(test::JoinChunks(windows)), MPCA_ERROR_MALFORMED);
  windows.chunks[size_t(wind)].payload.at(8) = 5;  // nor a 5.0 stream
  EXPECT_EQ(open(test::JoinChunks(windows)), MPCA_ERROR_MALFORMED);
}

// Spec section 6: a decoder spends at most kMaxMeshPredictionWork neighbour
// visits on predictor 3. The bound is found exactly for a released file
// (it opens at its own work and is refused one visit under it), and that
// work is a small multiple of the file's arrays times the mesh's edges, as
// the spec's count says (lists built once per part, read once per run).
TEST(MeshPredictor, PredictionWorkIsBounded) {
  const std::vector<uint8_t> bytes =
      io::ReadFileBytes(std::string(MPCA_SOURCE_DIR) + "/corpus/conformance/waves-parts-v4.0.mpca");
  auto open = [&](uint64_t limit) { return test::OpenWithWorkLimit(bytes, limit); };
  ASSERT_EQ(open(kMaxMeshPredictionWork), MPCA_OK);
  uint64_t lo = 0, hi = kMaxMeshPredictionWork;  // open(hi) is OK, open(lo) is refused
  ASSERT_EQ(open(lo), MPCA_ERROR_LIMIT_EXCEEDED);
  while (hi - lo > 1) {
    const uint64_t mid = lo + (hi - lo) / 2;
    (open(mid) == MPCA_OK ? hi : lo) = mid;
  }
  mpca_decoder* d = nullptr;
  ASSERT_EQ(mpca_decoder_create(bytes.data(), bytes.size(), nullptr, nullptr, &d), MPCA_OK);
  mpca_info info;
  mpca_decoder_info(d, &info);
  // Upper bound of the spec's count: every membership's degree (at most the
  // mesh's 6T over all parts when parts barely overlap) plus, per part,
  // 3 (k_p + 1) runs over at most 3T earlier-neighbour entries.
  uint64_t memberships = 0, runs = 0;
  for (uint32_t p = 0; p < info.part_count; ++p) {
    mpca_part_info part;
    mpca_decoder_part(d, p, &part);
    memberships += part.vertex_count;
    runs += 3 * (uint64_t(part.component_count) + 1);
  }
  mpca_decoder_destroy(d);
  const uint64_t t = info.triangle_count;
  EXPECT_GT(hi, runs);  // every run visits something
  EXPECT_LE(hi, 2 * 6 * t * memberships / info.vertex_count + runs * 3 * t);
  std::printf("[ work     ] %llu neighbour visits for %u parts, %llu runs, %llu triangles\n",
              static_cast<unsigned long long>(hi), info.part_count, static_cast<unsigned long long>(runs),
              static_cast<unsigned long long>(t));
}

// A 4.0 file of one part whose ids are not in input order: each element
// goes back to its own vertex (only a part of every vertex *in order*
// takes the decoder's single-part path). The mean is built so that mesh
// prediction leaves sparse residuals: the encoder must choose it.
TEST(MeshPredictor, OnePartInAnotherOrderDecodesToItsVertices) {
  const uint32_t side = 8, n = side * side;
  const std::vector<uint32_t> triangles = corpus::GridTriangles(side);
  std::vector<uint32_t> order(n);
  for (uint32_t j = 0; j < n; ++j) order[j] = (j * 37 + 11) % n;  // 37 is prime to 64: a permutation
  const Adjacency lists_of = Lists(Build(triangles, n), &order, n);
  const std::vector<uint32_t>& list_offsets = lists_of.offsets;
  const std::vector<uint32_t>& lists = lists_of.indices;
  enc::StreamContents c;
  c.vertex_count = n;
  c.frame_count = 2;
  c.triangle_count = uint32_t(triangles.size() / 3);
  c.topology = enc::EncodeTopology(triangles, n).payload;
  c.multipart = true;
  c.mesh_prediction = true;
  c.triangles = &triangles;
  c.parts.resize(1);
  enc::PartStream& p = c.parts[0];
  p.vertices = order;
  p.weights.assign(n, 255);
  p.mean.runs = 3;
  p.mean.run_length = n;
  p.mean.steps.assign(3, 0.5f);
  for (uint32_t r = 0; r < 3; ++r) {
    int32_t* values = nullptr;
    p.mean.values.resize(size_t(3) * n);
    values = p.mean.values.data() + size_t(r) * n;
    uint32_t previous = 0;
    for (uint32_t j = 0; j < n; ++j) {
      const int32_t spike = (j * 7 + r) % 9 == 0 ? int32_t(40 + j) : 0;  // sparse residuals
      values[j] = int32_t(MeshPrediction(values, lists.data() + list_offsets[j], list_offsets[j + 1] - list_offsets[j],
                                         previous) + uint32_t(spike));
      previous = uint32_t(values[j]);
    }
  }
  p.bases.runs = 0;
  p.bases.run_length = n;
  p.coefficients.runs = 0;
  p.coefficients.run_length = 2;
  const std::vector<uint8_t> bytes = enc::WriteStream(c);
  ASSERT_EQ(Major(bytes), 4);
  mpca_decoder* d = nullptr;
  ASSERT_EQ(mpca_decoder_create(bytes.data(), bytes.size(), nullptr, nullptr, &d), MPCA_OK);
  std::vector<float> frame(3 * size_t(n));
  ASSERT_EQ(mpca_decoder_decode_frame(d, 1, frame.data(), 12, frame.size() * 4), MPCA_OK);
  mpca_decoder_destroy(d);
  for (uint32_t j = 0; j < n; ++j)
    for (uint32_t r = 0; r < 3; ++r)
      ASSERT_EQ(frame[3 * size_t(order[j]) + r], float(p.mean.values[size_t(r) * n + j]) * 0.5f)
          << "element " << j << " (vertex " << order[j] << ")";
}

// Encodes two corpus entries (a character of parts, a single connected
// mesh) with `base` options, then with `off` applied too, and checks that
// the first file is a `major` file that meets the target on the input and
// is at most `bar` of the second's size.
void ExpectSmallerWith(EncodeOptions base, void (*off)(EncodeOptions*), int major, double bar) {
  for (const char* entry : {"chickenCrossing", "horse-gallop"}) {
    const Animation a = io::ReadAnimation(test::SharedCorpus() + "/" + entry + "/" + entry + ".pc2", {});
    const EncodeResult with = Encode(a, base);
    EncodeOptions without_tool = base;
    off(&without_tool);
    const EncodeResult without = Encode(a, without_tool);
    ASSERT_TRUE(with.target_met && without.target_met) << entry;
    const Animation back = DecodeAnimation(with.bytes, entry);
    EXPECT_LE(MeasureError(a, back.positions.data()).kg_percent, base.target_error) << entry;
    EXPECT_EQ(Major(with.bytes), major) << entry;
    EXPECT_LE(double(with.bytes.size()), bar * double(without.bytes.size())) << entry;
  }
}

TEST(CodingTools, MeshPredictionMakesCorpusFilesSmaller) {
  MPCA_REQUIRE_CORPUS();
  // bench/results.md "Coding tools" has every entry. Mesh prediction alone
  // (rANS off in both): measured 0.93 and 0.88 (chickenCrossing was 0.85
  // in 12 parts; its 24 parts with their own maps now spend more on maps,
  // which mesh prediction does not touch); the bar leaves room.
  EncodeOptions o;
  o.rans_coding = false;
  o.map_references = false;
  ExpectSmallerWith(o, [](EncodeOptions* x) { x->mesh_prediction = false; }, 4, 0.95);
}

TEST(CodingTools, RansMakesCorpusFilesSmaller) {
  MPCA_REQUIRE_CORPUS();
  // At 0.1 %, where the residuals are widest: 0.944 and 0.942 in
  // bench/results.md "Coding tools"; the bar leaves room for the step
  // search's landing jitter.
  EncodeOptions o;
  o.target_error = 0.1;
  o.map_references = false;
  o.table_references = false;
  ExpectSmallerWith(o, [](EncodeOptions* x) { x->rans_coding = false; }, 5, 0.98);
}

TEST(CodingTools, MapReferencesMakeChickenCrossingSmaller) {
  MPCA_REQUIRE_CORPUS();
  // Its 24 parts' maps all carry the walk across the road: 0.941 of the
  // size without references at 0.1 % (bench/results.md "Coding tools"),
  // the same frames (map_reference_test), a 6.0 file. The bar leaves room.
  const Animation a = io::ReadAnimation(test::SharedCorpus() + "/chickenCrossing/chickenCrossing.pc2", {});
  EncodeOptions o;
  o.target_error = 0.1;
  o.table_references = false;  // a 6.0 file
  const EncodeResult with = Encode(a, o);
  o.map_references = false;
  const EncodeResult without = Encode(a, o);
  ASSERT_TRUE(with.target_met && without.target_met);
  EXPECT_EQ(Major(with.bytes), 6);
  EXPECT_LE(double(with.bytes.size()), 0.96 * double(without.bytes.size()));
  const Animation back = DecodeAnimation(with.bytes, "chickenCrossing");
  EXPECT_LE(MeasureError(a, back.positions.data()).kg_percent, 0.1);
}

TEST(CodingTools, TableReferencesBringChickenCrossingToIssue14sGoal) {
  MPCA_REQUIRE_CORPUS();
  // Its 24 parts' arrays of each chunk share their statistics: reusing the
  // tables an earlier array left measured 0.933 of the size without at
  // 0.1 % (bench/results.md "Coding tools"), a 7.0 file, and the default
  // file at 0.549 bits per vertex per frame, issue 14's goal being 0.55.
  // Lossless: table_reference_test checks the frames are the same.
  const Animation a = io::ReadAnimation(test::SharedCorpus() + "/chickenCrossing/chickenCrossing.pc2", {});
  EncodeOptions o;
  o.target_error = 0.1;
  const EncodeResult with = Encode(a, o);
  o.table_references = false;
  const EncodeResult without = Encode(a, o);
  ASSERT_TRUE(with.target_met && without.target_met);
  EXPECT_EQ(Major(with.bytes), 7);
  EXPECT_LE(double(with.bytes.size()), 0.96 * double(without.bytes.size()));
  const double bpvf = 8.0 * double(with.bytes.size()) / (double(a.vertex_count) * a.frame_count);
  EXPECT_LE(bpvf, 0.55);
  const Animation back = DecodeAnimation(with.bytes, "chickenCrossing");
  EXPECT_LE(MeasureError(a, back.positions.data()).kg_percent, 0.1);
}

// What a user relies on when leaving the defaults alone: no file is larger
// than with a coding tool switched off. The encoder's trials could miss the
// smallest coding of an array (zero-order entropy ranks predictors; zstd's
// long matches can reverse the ranking), which made the default file 1.028
// of the --no-mesh-prediction one and 1.011 of the --no-rans one on this
// generated family, and 1.016 of the --no-rans one on MorphStressTest. The
// reference is the encoder with a tool off, which shares the trial: the
// margin is the step search's landing jitter, under all three.
void ExpectNoLargerThanWithToolsOff(const Animation& a, const std::string& name) {
  EncodeOptions o;
  const EncodeResult with = Encode(a, o);
  ASSERT_TRUE(with.target_met) << name;
  EncodeOptions no_rans = o, no_mesh = o, no_references = o, no_tables = o;
  no_rans.rans_coding = false;
  no_mesh.mesh_prediction = false;
  no_references.map_references = false;
  no_tables.table_references = false;
  for (const EncodeOptions& off : {no_rans, no_mesh, no_references, no_tables}) {
    const EncodeResult without = Encode(a, off);
    ASSERT_TRUE(without.target_met) << name;
    EXPECT_LE(double(with.bytes.size()), 1.005 * double(without.bytes.size()))
        << name << (!off.rans_coding        ? " without rANS"
                    : !off.mesh_prediction  ? " without mesh prediction"
                    : !off.map_references   ? " without map references"
                                            : " without table references");
  }
}

TEST(CodingTools, TheDefaultIsNoLargerThanWithAToolOff) {
  ExpectNoLargerThanWithToolsOff(corpus::GenerateFamily(corpus::Family::kRigidPieces, {48, 200, 30}),
                                 "rigid-pieces 48 x 200");
}

TEST(CodingTools, TheDefaultIsNoLargerThanWithAToolOffOnMorphTargets) {
  MPCA_REQUIRE_CORPUS();
  ExpectNoLargerThanWithToolsOff(
      io::ReadAnimation(test::SharedCorpus() + "/MorphStressTest/MorphStressTest.pc2", {}), "MorphStressTest");
}

}  // namespace
