// The container and bitstream as specified in spec/mpca_format.md: bytes
// as written, and every malformed input refused with a status code.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <set>
#include <zstd.h>

#include "codec/enc/decode_animation.h"
#include "codec/dec/dec_int_stream.h"
#include "codec/dec/dec_model.h"
#include "codec/enc/encoder.h"
#include "codec/enc/enc_topology.h"
#include "corpus/families.h"
#include "format/container_reader.h"
#include "format/container_writer.h"
#include "format/crc32.h"
#include "format/byte_reader.h"
#include "format/byte_writer.h"
#include "format/format_shared.h"
#include "format/metadata.h"
#include "io/file_util.h"
#include "mpca/mpca.h"
#include "tests/chunk_edit.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using namespace mpca;

namespace {

struct Chunk {
  uint32_t type;
  uint8_t flags;
  std::vector<uint8_t> payload;
  size_t offset;
};

std::vector<Chunk> Chunks(const std::vector<uint8_t>& file) {
  std::vector<Chunk> chunks;
  format::WalkOptions walk;
  walk.stop_on_bad_crc = false;
  format::WalkContainer(file.data(), file.size(), walk, nullptr,
                        [](void* ctx, const format::ChunkView& c) {
                          static_cast<std::vector<Chunk>*>(ctx)->push_back(
                              {c.type, c.flags, std::vector<uint8_t>(c.payload, c.payload + c.length), c.offset});
                          return MPCA_OK;
                        },
                        &chunks);
  return chunks;
}

// Rebuilds a file from chunks (valid CRCs); the end chunk is added by Finish.
std::vector<uint8_t> Build(const std::vector<Chunk>& chunks, uint16_t major = 1) {
  format::ContainerWriter w(major, format::kVersionMinor);
  for (const auto& c : chunks)
    if (c.type != format::kChunkEnd) w.AddChunk(c.type, c.flags & format::kChunkFlagCritical, c.payload);
  return w.Finish();
}

mpca_status Open(const std::vector<uint8_t>& bytes) {
  mpca_decoder* d = nullptr;
  mpca_status s = mpca_decoder_create(bytes.data(), bytes.size(), nullptr, nullptr, &d);
  if (s == MPCA_OK) EXPECT_NE(d, nullptr); else EXPECT_EQ(d, nullptr);
  mpca_decoder_destroy(d);
  return s;
}

const std::vector<uint8_t>& SmallFile() {
  static const std::vector<uint8_t> bytes = [] {
    EncodeOptions o;
    o.source_name = "creature";
    o.method = Method::kPca;  // a version 1.0 file
    o.align = Alignment::kAffine;  // with an ALGN chunk, which the structural tests remove
    return Encode(test::SmallCreature(), o).bytes;
  }();
  return bytes;
}

// A released version 2.0 file with parts, shared vertices and part maps.
const std::vector<uint8_t>& PartsFile() {
  static const std::vector<uint8_t> bytes =
      io::ReadFileBytes(std::string(MPCA_SOURCE_DIR) + "/corpus/conformance/creature-medium-v2.0.mpca");
  return bytes;
}

// A released version 3.0 file: three time windows of the demo creature.
const std::vector<uint8_t>& WindowsFile() {
  static const std::vector<uint8_t> bytes =
      io::ReadFileBytes(std::string(MPCA_SOURCE_DIR) + "/corpus/conformance/creature-medium-windows-v3.0.mpca");
  return bytes;
}

// Robustness tests run on a file of each version.
class EachVersion : public ::testing::TestWithParam<int> {
 protected:
  const std::vector<uint8_t>& File() const {
    return GetParam() == 1 ? SmallFile() : GetParam() == 2 ? PartsFile() : WindowsFile();
  }
};
INSTANTIATE_TEST_SUITE_P(Versions, EachVersion, ::testing::Values(1, 2, 3),
                         [](const auto& info) { return "v" + std::to_string(info.param); });

}  // namespace

TEST(Crc32, MatchesTheIsoHdlcCheckValue) {
  const char* text = "123456789";
  EXPECT_EQ(format::Crc32(reinterpret_cast<const uint8_t*>(text), 9), 0xCBF43926u);
  // Computing over pieces gives the same value.
  uint32_t part = format::Crc32(reinterpret_cast<const uint8_t*>(text), 4);
  EXPECT_EQ(format::Crc32(reinterpret_cast<const uint8_t*>(text) + 4, 5, part), 0xCBF43926u);
}

TEST(Container, LayoutIsAsSpecified) {
  const auto& file = SmallFile();
  ASSERT_GE(file.size(), format::kFileHeaderSize);
  EXPECT_EQ(0, std::memcmp(file.data(), format::kMagic, 8));
  EXPECT_EQ(file[8] | file[9] << 8, 1);  // one part: written as 1.0 for 1.0 decoders
  EXPECT_EQ(file[10] | file[11] << 8, 0);
  auto chunks = Chunks(file);
  ASSERT_GE(chunks.size(), 6u);
  EXPECT_EQ(chunks.front().type, format::kChunkHeader);
  EXPECT_EQ(chunks.front().offset, format::kFileHeaderSize);
  EXPECT_EQ(chunks.back().type, format::kChunkEnd);
  EXPECT_TRUE(chunks.back().payload.empty());
  // Each chunk: type, length, flags, payload, CRC over all of them.
  for (const auto& c : chunks) {
    const uint8_t* at = file.data() + c.offset;
    uint32_t type, length, crc;
    std::memcpy(&type, at, 4);
    std::memcpy(&length, at + 4, 4);
    std::memcpy(&crc, at + 9 + length, 4);
    EXPECT_EQ(type, c.type);
    EXPECT_EQ(length, c.payload.size());
    EXPECT_EQ(crc, format::Crc32(at, 9 + length));
  }
  // HEAD carries the counts.
  const auto& head = chunks.front().payload;
  ASSERT_EQ(head.size(), format::kHeaderPayloadSize);
  uint32_t n, m;
  std::memcpy(&n, head.data(), 4);
  std::memcpy(&m, head.data() + 4, 4);
  Animation a = test::SmallCreature();
  EXPECT_EQ(n, a.vertex_count);
  EXPECT_EQ(m, a.frame_count);
}

TEST_P(EachVersion, EveryPrefixIsRefusedCleanly) {
  const auto& file = File();
  ASSERT_EQ(file[8], GetParam());
  ASSERT_EQ(Open(file), MPCA_OK);
  for (size_t n = 0; n < file.size(); ++n) {
    std::vector<uint8_t> prefix(file.begin(), file.begin() + std::ptrdiff_t(n));
    mpca_status s = Open(prefix);
    ASSERT_NE(s, MPCA_OK) << "prefix of " << n << " bytes decoded";
    ASSERT_TRUE(s == MPCA_ERROR_TRUNCATED || s == MPCA_ERROR_NOT_MPCA) << n << ": " << mpca_status_string(s);
  }
}

TEST_P(EachVersion, AFlippedByteInAnyChunkIsACrcError) {
  const auto& file = File();
  for (const auto& c : Chunks(file)) {
    // One byte in the payload (or in the header when the payload is empty).
    size_t at = c.offset + format::kChunkHeaderSize + c.payload.size() / 2;
    if (c.payload.empty()) at = c.offset + 8;  // flags byte
    std::vector<uint8_t> bad = file;
    bad[at] ^= 0x10;
    char name[5];
    format::FourCCName(c.type, name);
    EXPECT_EQ(Open(bad), MPCA_ERROR_CRC_MISMATCH) << "chunk " << name;
  }
}

TEST(Container, UnknownAncillaryChunkIsSkipped) {
  auto chunks = Chunks(SmallFile());
  chunks.insert(chunks.begin() + 1, Chunk{format::FourCC('X', 'T', 'R', 'A'), 0, {1, 2, 3, 4, 5}, 0});
  std::vector<uint8_t> file = Build(chunks);
  ASSERT_EQ(Open(file), MPCA_OK);
  Animation with = DecodeAnimation(file, "with");
  Animation without = DecodeAnimation(SmallFile(), "without");
  EXPECT_EQ(with.positions, without.positions);
}

TEST(Container, UnknownCriticalChunkIsRejected) {
  auto chunks = Chunks(SmallFile());
  chunks.insert(chunks.begin() + 1, Chunk{format::FourCC('X', 'T', 'R', 'A'), format::kChunkFlagCritical, {1}, 0});
  EXPECT_EQ(Open(Build(chunks)), MPCA_ERROR_UNKNOWN_CRITICAL_CHUNK);
}

TEST(Container, NewerMajorVersionIsRejected) {
  EXPECT_EQ(Open(Build(Chunks(SmallFile()), format::kVersionMajor + 1)), MPCA_ERROR_UNSUPPORTED_VERSION);
}

TEST(Container, NewerMinorVersionDecodes) {
  std::vector<uint8_t> file = SmallFile();
  file[10] = 7;  // the version is outside every CRC
  EXPECT_EQ(Open(file), MPCA_OK);
}

TEST(Container, StructuralErrorsAreNamed) {
  auto chunks = Chunks(SmallFile());
  {  // duplicated chunk
    auto dup = chunks;
    dup.insert(dup.begin() + 2, dup[1]);
    EXPECT_EQ(Open(Build(dup)), MPCA_ERROR_DUPLICATE_CHUNK);
  }
  {  // header not first
    auto swapped = chunks;
    std::swap(swapped[0], swapped[1]);
    EXPECT_EQ(Open(Build(swapped)), MPCA_ERROR_MISSING_CHUNK);
  }
  for (uint32_t required : {format::kChunkTopology, format::kChunkMean, format::kChunkBases,
                            format::kChunkCoefficients, format::kChunkAlignment}) {
    auto missing = chunks;
    missing.erase(std::remove_if(missing.begin(), missing.end(), [&](const Chunk& c) { return c.type == required; }),
                  missing.end());
    EXPECT_EQ(Open(Build(missing)), MPCA_ERROR_MISSING_CHUNK);
  }
  {  // bytes after the end chunk
    std::vector<uint8_t> file = SmallFile();
    file.push_back(0);
    EXPECT_EQ(Open(file), MPCA_ERROR_TRAILING_DATA);
  }
  {  // a header count over the caller's limit
    mpca_limits limits{};
    limits.max_vertices = 10;
    mpca_decoder* d = nullptr;
    EXPECT_EQ(mpca_decoder_create(SmallFile().data(), SmallFile().size(), nullptr, &limits, &d),
              MPCA_ERROR_LIMIT_EXCEEDED);
  }
  {  // not an mpca file at all
    std::vector<uint8_t> text(64, 'a');
    EXPECT_EQ(Open(text), MPCA_ERROR_NOT_MPCA);
  }
}

TEST(Container, HugeHeaderCountsAreRefusedBeforeAllocating) {
  auto chunks = Chunks(SmallFile());
  for (int field : {0, 1, 2, 5}) {  // vertices, frames, triangles, components
    auto bomb = chunks;
    // Within the default limits (2^24 vertices and frames), so the limit
    // check cannot be what refuses it: tables of 2^20 would need megabytes.
    uint32_t huge = 1u << 20;
    std::memcpy(bomb[0].payload.data() + (field == 5 ? 20 : 4 * field), &huge, 4);
    const std::vector<uint8_t> bytes = Build(bomb);
    test::TrackingAllocator tracking;
    const mpca_allocator hook = tracking.hook();
    mpca_decoder* d = nullptr;
    EXPECT_NE(mpca_decoder_create(bytes.data(), bytes.size(), &hook, nullptr, &d), MPCA_OK) << "field " << field;
    EXPECT_EQ(d, nullptr);
    // "Before allocating": the real file needs a few kilobytes; tables
    // sized by a forged count would need gigabytes.
    EXPECT_LE(tracking.peak, size_t(1) << 20) << "field " << field;
    EXPECT_EQ(tracking.current, 0u);
  }
}

TEST_P(EachVersion, PayloadParsersSurviveBitFlipsWithoutCrc) {
  // With CRC checking off, every single-bit flip reaches the payload
  // parsers: each must return a status (or decode), never crash, and a
  // file that still opens must reconstruct every frame.
  const auto& file = File();
  dec::OpenOptions options;
  options.verify_crc = false;
  size_t refused = 0;
  for (size_t i = format::kFileHeaderSize; i < file.size(); i += 7) {
    std::vector<uint8_t> bad = file;
    bad[i] ^= uint8_t(1u << (i % 8));
    dec::Memory memory(nullptr, uint64_t(1) << 30);
    dec::Model model;
    if (dec::OpenModel(bad.data(), bad.size(), options, memory, &model) != MPCA_OK) {
      ++refused;
    } else {
      std::vector<float> frame(size_t(model.vertex_count) * 3);
      for (uint32_t f = 0; f < model.frame_count; f += 13) dec::ReconstructFrame(model, f, frame.data(), 3);
    }
    dec::FreeModel(memory, &model);
  }
  EXPECT_GT(refused, 0u);
}

// The encoder's output for each method, pinned byte for byte. Regenerate
// only on purpose, and say why in the commit:
//   MPCA_UPDATE_GOLDEN=1 build/tests/format_test --gtest_filter=Golden.*
class Golden : public ::testing::TestWithParam<Method> {};

TEST_P(Golden, EncoderOutputIsByteExact) {
  const bool pca = GetParam() == Method::kPca;
  const fs::path golden = fs::path(MPCA_SOURCE_DIR) / (pca ? "corpus/golden/creature-pca.mpca" : "corpus/golden/creature-motion.mpca");
  EncodeOptions o;
  o.source_name = "creature";
  o.method = GetParam();
  const std::vector<uint8_t> bytes = Encode(pca ? test::SmallCreature() : test::MediumCreature(), o).bytes;
  if (std::getenv("MPCA_UPDATE_GOLDEN")) {
    fs::create_directories(golden.parent_path());
    io::WriteFileAtomically(golden.string(), bytes);
    // Regenerating is never a pass: the run that rewrites the file fails,
    // so a golden file cannot be refreshed silently by a green CI run.
    FAIL() << golden << " regenerated; run again without MPCA_UPDATE_GOLDEN";
  }
  ASSERT_TRUE(fs::exists(golden)) << golden;
  // The pinned bytes are every chunk but META: the encoder's version string
  // (and other metadata) may change without the coded payload changing.
  auto without_metadata = [](const std::vector<uint8_t>& file) {
    test::RawFile raw = test::SplitChunks(file);
    std::vector<test::RawChunk> kept;
    for (const test::RawChunk& c : raw.chunks)
      if (c.type != format::kChunkMetadata) kept.push_back(c);
    raw.chunks = kept;
    return test::JoinChunks(raw);
  };
  const std::vector<uint8_t> pinned = io::ReadFileBytes(golden.string());
  EXPECT_TRUE(without_metadata(pinned) == without_metadata(bytes))
      << "the encoder's coded output changed: if intended, regenerate with MPCA_UPDATE_GOLDEN=1";
  EXPECT_TRUE(test::SplitChunks(pinned).tail.empty());
}
INSTANTIATE_TEST_SUITE_P(Methods, Golden, ::testing::Values(Method::kPca, Method::kMotion),
                         [](const auto& info) { return std::string(info.param == Method::kPca ? "pca" : "motion"); });

TEST(Conformance, ReleasedFilesKeepDecoding) {
  // Every file in corpus/conformance/ (written by a released encoder and
  // never regenerated) decodes and meets the target it was written for
  // against the generator's animation.
  const fs::path dir = fs::path(MPCA_SOURCE_DIR) / "corpus/conformance";
  int checked = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".mpca") continue;
    // creature*: the test creatures; otherwise the file name starts with the
    // generator family it was written from, at mpca-gen's defaults, or at
    // `--resolution R --frames F` where the next field is rRfF.
    const std::string name = entry.path().filename().string();
    const bool medium = name.find("medium") != std::string::npos;
    corpus::FamilyOptions options;
    // The family is the longest family name the file name starts with,
    // followed by a dash (names such as seamed-biped hold one too).
    size_t dash = name.find('-');
    for (corpus::Family f : corpus::AllFamilies()) {
      const std::string family = corpus::FamilyName(f) + "-";
      if (name.rfind(family, 0) == 0 && family.size() - 1 > dash) dash = family.size() - 1;
    }
    unsigned resolution = 0, frames = 0;
    if (std::sscanf(name.c_str() + dash, "-r%uf%u-", &resolution, &frames) == 2) {
      options.resolution = resolution;
      options.frames = frames;
    }
    const Animation original = name.rfind("creature", 0) == 0
                                   ? (medium ? test::MediumCreature() : test::SmallCreature())
                                   : corpus::GenerateFamily(corpus::FamilyFromName(name.substr(0, dash)), options);
    const std::vector<uint8_t> bytes = io::ReadFileBytes(entry.path().string());
    Animation decoded = DecodeAnimation(bytes, entry.path().string());
    ASSERT_EQ(decoded.vertex_count, original.vertex_count);
    ASSERT_EQ(decoded.frame_count, original.frame_count);
    // The target each file was written for, from its own metadata.
    double target = 0;
    const test::RawFile raw = test::SplitChunks(bytes);
    const int meta = test::FindChunk(raw, format::kChunkMetadata);
    ASSERT_GE(meta, 0) << entry.path();
    std::vector<std::pair<std::string, std::string>> entries;
    const auto& payload = raw.chunks[size_t(meta)].payload;
    format::ParseMetadata(payload.data(), uint32_t(payload.size()), &entries);
    for (const auto& [key, value] : entries)
      if (key == "target_kg_percent") target = std::stod(value);
    ASSERT_GT(target, 0) << entry.path() << " has no target_kg_percent";
    EXPECT_LE(MeasureError(original, decoded.positions.data()).kg_percent, target) << entry.path();
    EXPECT_EQ(enc::CanonicalTriangles(decoded.triangles), enc::CanonicalTriangles(original.triangles));
    ++checked;
  }
  EXPECT_GE(checked, 5);
}

// Reference vectors: each released file decodes to exactly the frames whose
// SHA-256 corpus/conformance/vectors.txt records (written once per release
// by scripts/conformance-vectors.sh; spec section 8), through the C API.
TEST(Conformance, DecodedFramesMatchTheReferenceVectors) {
  const fs::path dir = fs::path(MPCA_SOURCE_DIR) / "corpus/conformance";
  std::ifstream in(dir / "vectors.txt");
  ASSERT_TRUE(in) << "corpus/conformance/vectors.txt is missing";
  const std::string work = test::TempDir("vectors");
  int checked = 0;
  std::set<std::string> listed;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string digest, name;
    uint32_t vertices = 0, frames = 0;
    fields >> digest >> vertices >> frames >> name;
    listed.insert(name);
    SCOPED_TRACE(name);
    const std::vector<uint8_t> bytes = io::ReadFileBytes((dir / name).string());
    mpca_decoder* d = nullptr;
    ASSERT_EQ(mpca_decoder_create(bytes.data(), bytes.size(), nullptr, nullptr, &d), MPCA_OK);
    mpca_info info;
    mpca_decoder_info(d, &info);
    ASSERT_EQ(info.vertex_count, vertices);
    ASSERT_EQ(info.frame_count, frames);
    std::vector<float> all(size_t(vertices) * 3 * frames);
    ASSERT_EQ(mpca_decoder_decode_frames(d, 0, frames, all.data(), 12, size_t(vertices) * 12, all.size() * 4), MPCA_OK);
    mpca_decoder_destroy(d);
    std::vector<uint8_t> le(all.size() * 4);
    for (size_t i = 0; i < all.size(); ++i) {
      uint32_t u;
      std::memcpy(&u, &all[i], 4);
      for (int b = 0; b < 4; ++b) le[4 * i + size_t(b)] = uint8_t(u >> (8 * b));
    }
    io::WriteFileAtomically(work + "/frames.bin", le);
    const std::string cmd = "sha256sum " + work + "/frames.bin > " + work + "/sum";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    std::ifstream sum(work + "/sum");
    std::string got;
    sum >> got;
    EXPECT_EQ(got, digest);
    ++checked;
  }
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".mpca")
      EXPECT_TRUE(listed.count(entry.path().filename().string())) << entry.path() << " has no reference vector";
  EXPECT_GE(checked, 5);
}

// spec 4.1: `packed` is exactly one zstd frame that declares its content
// size. A frame without the size, or a skippable frame after it, is
// MALFORMED; bytes that are no frame at all are ENTROPY.
TEST(QuantizedArray, PackedIsExactlyOneFrameWithItsSize) {
  const uint32_t runs = 1, length = 64;
  std::vector<uint8_t> raw(length, 7);  // width 1: one byte per value
  auto array = [&](const std::vector<uint8_t>& packed) {
    format::ByteWriter w;
    w.U32(runs);
    w.U32(length);
    w.F32(1.0f);
    w.U8(0);  // predictor none
    w.U8(1);  // width
    w.U32(uint32_t(packed.size()));
    w.Bytes(packed.data(), packed.size());
    return w.bytes();
  };
  auto frame = [&](bool with_size) {
    ZSTD_CCtx* c = ZSTD_createCCtx();
    ZSTD_CCtx_setParameter(c, ZSTD_c_contentSizeFlag, with_size ? 1 : 0);
    std::vector<uint8_t> out(ZSTD_compressBound(raw.size()));
    // Streaming end-of-frame without a pledged size leaves the size out.
    ZSTD_inBuffer in{raw.data(), raw.size(), 0};
    ZSTD_outBuffer o{out.data(), out.size(), 0};
    if (with_size) ZSTD_CCtx_setPledgedSrcSize(c, raw.size());
    ZSTD_compressStream2(c, &o, &in, ZSTD_e_end);
    ZSTD_freeCCtx(c);
    out.resize(o.pos);
    return out;
  };
  auto check = [&](const std::vector<uint8_t>& bytes) {
    return dec::CheckQuantizedArray(format::ByteReader(bytes.data(), bytes.size()), runs, length);
  };
  EXPECT_EQ(check(array(frame(true))), MPCA_OK);
  EXPECT_EQ(check(array(frame(false))), MPCA_ERROR_MALFORMED);
  std::vector<uint8_t> trailing = frame(true);
  const uint8_t skippable[8] = {0x50, 0x2A, 0x4D, 0x18, 0, 0, 0, 0};  // an empty skippable frame
  trailing.insert(trailing.end(), skippable, skippable + 8);
  EXPECT_EQ(check(array(trailing)), MPCA_ERROR_MALFORMED);
  EXPECT_EQ(check(array(std::vector<uint8_t>(16, 0xAB))), MPCA_ERROR_ENTROPY);
}

// spec 3 and 9: predictor 2 is a 2.0 feature. Every array of every 1.0 file
// the encoder writes uses predictor 0 or 1 (so 0.1.0-era decoders read it);
// the released 0.1.0-era file does too and keeps decoding.
TEST(Versions, Version1FilesUseOnlyVersion1Predictors) {
  auto predictors = [](const std::vector<uint8_t>& file, uint16_t* major) {
    std::vector<int> out;
    std::memcpy(major, file.data() + 8, 2);
    const test::RawFile raw = test::SplitChunks(file);
    for (const test::RawChunk& c : raw.chunks) {
      if (c.type != format::kChunkMean && c.type != format::kChunkBases && c.type != format::kChunkCoefficients &&
          c.type != format::kChunkAlignment)
        continue;
      // A 1.0 chunk holds one array: runs, run length, a step per run, then the predictor.
      uint32_t runs;
      std::memcpy(&runs, c.payload.data(), 4);
      out.push_back(c.payload.at(8 + 4 * size_t(runs)));
    }
    return out;
  };
  std::vector<std::vector<uint8_t>> files = {io::ReadFileBytes(std::string(MPCA_SOURCE_DIR) +
                                                               "/corpus/conformance/creature-v1.0.mpca")};
  for (corpus::Family f : corpus::AllFamilies())
    for (Alignment align : {Alignment::kNone, Alignment::kAffine}) {
      EncodeOptions o;
      o.method = Method::kPca;
      o.align = align;
      o.mesh_prediction = false;  // else a 4.0 or 5.0 file wherever mesh prediction or rANS is smaller
      o.rans_coding = false;
      files.push_back(Encode(corpus::GenerateFamily(f, {10, 30, 30.0}), o).bytes);
    }
  int arrays = 0;
  for (const auto& file : files) {
    uint16_t major = 0;
    const std::vector<int> used = predictors(file, &major);
    ASSERT_EQ(major, 1);
    for (int p : used) EXPECT_LE(p, 1);
    arrays += int(used.size());
  }
  EXPECT_GE(arrays, 3 * int(files.size()));
}
