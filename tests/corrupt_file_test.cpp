// The corrupt-file suite: every way a file can be damaged or forged that
// the issue tracker lists, on a released file of each version. Each case
// must end in a status code; a sanitizer build (scripts/hardening-tests.sh)
// turns any out-of-bounds access or undefined behaviour into a failure.
// Counts of cases run are printed so bench/results.md can report them.
#include <algorithm>
#include <cstring>
#include <random>
#include <set>

#include "codec/dec/dec_model.h"
#include "codec/enc/enc_topology.h"
#include "codec/enc/encoder.h"
#include "format/format_shared.h"
#include "io/file_util.h"
#include "mpca/mpca.h"
#include "tests/chunk_edit.h"
#include "tests/test_support.h"

using namespace mpca;
using test::FindChunk;
using test::JoinChunks;
using test::RawFile;
using test::SplitChunks;
using test::TrackingAllocator;

namespace {

std::vector<uint8_t> Released(const char* name) {
  return io::ReadFileBytes(std::string(MPCA_SOURCE_DIR) + "/corpus/conformance/" + name);
}

// Opens through the C API; a file that opens must decode every frame.
mpca_status Open(const std::vector<uint8_t>& bytes, const mpca_limits* limits = nullptr,
                 TrackingAllocator* tracking = nullptr) {
  mpca_allocator hook{};
  if (tracking) hook = tracking->hook();
  mpca_decoder* d = nullptr;
  const mpca_status s = mpca_decoder_create(bytes.data(), bytes.size(), tracking ? &hook : nullptr, limits, &d);
  if (s == MPCA_OK) {
    mpca_info info;
    mpca_decoder_info(d, &info);
    std::vector<float> frame(size_t(info.vertex_count) * 3);
    for (uint32_t f = 0; f < info.frame_count; ++f)
      EXPECT_EQ(mpca_decoder_decode_frame(d, f, frame.data(), 12, frame.size() * 4), MPCA_OK);
  } else {
    EXPECT_EQ(d, nullptr);
  }
  mpca_decoder_destroy(d);
  if (tracking) EXPECT_EQ(tracking->current, 0u) << "the decoder leaked through its allocator";
  return s;
}

// The test-only switch: parse with CRC checks off, so that damage reaches
// the payload parsers; a model that opens is reconstructed at every frame.
mpca_status OpenWithoutCrc(const std::vector<uint8_t>& bytes) {
  dec::OpenOptions options;
  options.verify_crc = false;
  dec::Memory memory(nullptr, uint64_t(1) << 30);
  dec::Model model;
  mpca_status s = dec::OpenModel(bytes.data(), bytes.size(), options, memory, &model);
  if (s == MPCA_OK) {
    std::vector<float> frame(size_t(model.vertex_count) * 3);
    for (uint32_t f = 0; f < model.frame_count; ++f) dec::ReconstructFrame(model, f, frame.data(), 3);
  }
  dec::FreeModel(memory, &model);
  return s;
}

// A status the API documents (OK included: a flip without CRC checks may
// land in quantized data and still make a valid file).
bool IsKnownStatus(mpca_status s) { return std::string(mpca_status_string(s)) != "unknown status"; }
// A refusal with a documented code.
bool IsKnownError(mpca_status s) { return s != MPCA_OK && IsKnownStatus(s); }

class EachFile : public ::testing::TestWithParam<const char*> {
 protected:
  std::vector<uint8_t> File() const { return Released(GetParam()); }
};

}  // namespace

TEST_P(EachFile, EveryBitFlipIsRefusedWithCrcChecking) {
  const std::vector<uint8_t> file = File();
  bool has_part_maps = false;
  for (const test::RawChunk& c : test::SplitChunks(file).chunks) has_part_maps |= c.type == format::kChunkPartAlignment;
  size_t cases = 0;
  for (size_t i = 0; i < file.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<uint8_t> bad = file;
      bad[i] ^= uint8_t(1u << bit);
      const mpca_status s = Open(bad);
      ++cases;
      // Only the minor version (bytes 10-11) is outside every check: a
      // newer minor version must decode.
      if (i == 10 || i == 11) continue;
      // A 4.0 file relabelled 5.0 is a valid 5.0 file: version 5 only adds
      // width 8 to version 4 (spec section 2). So is a 4.0 or 5.0 file
      // without PALN relabelled 6.0: version 6 changes only PALN; and a 6.0
      // file, or a 5.0 file without PALN, relabelled 7.0: version 7 only
      // adds width-8 modes 3 to 5 to version 6.
      if (i == 8 && file[8] == 4 && bad[8] == 5) {
        EXPECT_EQ(s, MPCA_OK);
        continue;
      }
      if (i == 8 && (file[8] == 4 || file[8] == 5) && bad[8] == 6 && !has_part_maps) {
        EXPECT_EQ(s, MPCA_OK);
        continue;
      }
      if (i == 8 && bad[8] == 7 && (file[8] == 6 || (file[8] == 5 && !has_part_maps))) {
        EXPECT_EQ(s, MPCA_OK);
        continue;
      }
      ASSERT_NE(s, MPCA_OK) << "byte " << i << " bit " << bit;
    }
  std::printf("[ cases    ] %zu single-bit flips, CRC on\n", cases);
}

TEST_P(EachFile, EveryByteFlippedReachesTheParsersWithoutCrc) {
  const std::vector<uint8_t> file = File();
  // Every bit of every byte on the small file; one bit per byte, in turn,
  // on the larger one (each open there decodes Draco and every table).
  const int bits = file.size() < 4096 ? 8 : 1;
  size_t cases = 0, refused = 0;
  for (size_t i = format::kFileHeaderSize; i < file.size(); ++i)
    for (int b = 0; b < bits; ++b) {
      const int bit = bits == 8 ? b : int(i % 8);
      std::vector<uint8_t> bad = file;
      bad[i] ^= uint8_t(1u << bit);
      const mpca_status s = OpenWithoutCrc(bad);
      ASSERT_TRUE(IsKnownStatus(s));
      refused += s != MPCA_OK;
      ++cases;
    }
  std::printf("[ cases    ] %zu single-bit flips, CRC off, %zu refused by the parsers\n", cases, refused);
  EXPECT_GT(refused, cases / 4);  // the parsers, not just the CRC, catch damage
}

// Offsets of the part table's counts: the part count, then each entry's
// vertex and component counts (entries of 9 bytes after the count).
std::vector<size_t> PartCountOffsets(const std::vector<uint8_t>& payload) {
  uint32_t parts;
  std::memcpy(&parts, payload.data(), 4);
  std::vector<size_t> offsets = {0};
  for (uint32_t p = 0; p < parts; ++p) offsets.insert(offsets.end(), {4 + 9 * size_t(p), 8 + 9 * size_t(p)});
  return offsets;
}

TEST_P(EachFile, HugeCountsStayWithinTheCallersMemoryLimit) {
  const RawFile file = SplitChunks(File());
  ASSERT_EQ(file.chunks[0].type, format::kChunkHeader);
  mpca_limits limits{};
  limits.max_memory = uint64_t(64) << 20;
  size_t cases = 0;
  // HEAD: vertices, frames, triangles at 0, 4, 8; components at 20.
  for (size_t offset : {0, 4, 8, 20})
    for (uint32_t value : {0xFFFFFFFFu, 0x80000000u, 1u << 24, 1u << 22, 1u << 16}) {
      RawFile bomb = file;
      std::memcpy(bomb.chunks[0].payload.data() + offset, &value, 4);
      const mpca_limits* tight = &limits;
      for (const mpca_limits* l : {static_cast<const mpca_limits*>(nullptr), tight}) {
        TrackingAllocator tracking;
        const mpca_status s = Open(JoinChunks(bomb), l, &tracking);
        EXPECT_NE(s, MPCA_OK) << "offset " << offset << " value " << value;
        // Refused before the tables are allocated: nothing near the limit.
        EXPECT_LE(tracking.peak, size_t(4) << 20) << "offset " << offset << " value " << value;
        ++cases;
      }
    }
  // PART (version 2): the part count and each part's vertex and component counts.
  const int part = FindChunk(file, format::kChunkParts);
  if (part >= 0)
    for (size_t offset : PartCountOffsets(file.chunks[size_t(part)].payload)) {
      RawFile bomb = file;
      // A count the limits allow (the file's own vertex count), so only the
      // check against the chunk sizes can refuse it before allocating.
      uint32_t value, stored;
      std::memcpy(&value, file.chunks[0].payload.data(), 4);
      std::memcpy(&stored, file.chunks[size_t(part)].payload.data() + offset, 4);
      if (stored == value) continue;  // a part of every vertex already holds that count: nothing forged
      std::memcpy(bomb.chunks[size_t(part)].payload.data() + offset, &value, 4);
      TrackingAllocator tracking;
      EXPECT_NE(Open(JoinChunks(bomb), &limits, &tracking), MPCA_OK) << "PART offset " << offset;
      // The allocator refuses past the limit anyway; what is asserted is
      // that the forged count is refused before anything near it is held.
      EXPECT_LE(tracking.peak, size_t(4) << 20) << "PART offset " << offset;
      ++cases;
    }
  std::printf("[ cases    ] %zu forged counts\n", cases);
}

TEST_P(EachFile, EmptiedDuplicatedAndReorderedChunks) {
  const RawFile file = SplitChunks(File());
  size_t cases = 0;
  for (size_t i = 0; i < file.chunks.size(); ++i) {
    const bool ancillary = (file.chunks[i].flags & format::kChunkFlagCritical) == 0;
    const bool end = file.chunks[i].type == format::kChunkEnd;
    {  // zero-length payload
      RawFile bad = file;
      bad.chunks[i].payload.clear();
      const mpca_status s = Open(JoinChunks(bad));
      if (!ancillary && !end) EXPECT_NE(s, MPCA_OK) << "empty chunk " << i;
      ++cases;
    }
    {  // the chunk twice
      RawFile bad = file;
      bad.chunks.insert(bad.chunks.begin() + long(i), bad.chunks[i]);
      const mpca_status s = Open(JoinChunks(bad));
      if (!ancillary) EXPECT_TRUE(s == MPCA_ERROR_DUPLICATE_CHUNK || s == MPCA_ERROR_TRAILING_DATA) << i;
      ++cases;
    }
    if (i + 1 < file.chunks.size()) {  // swapped with the next one
      RawFile bad = file;
      std::swap(bad.chunks[i], bad.chunks[i + 1]);
      const mpca_status s = Open(JoinChunks(bad));
      // The order between HEAD and MEND is free (spec 2.2): only moving
      // those two is an error.
      if (i == 0 || i + 2 == file.chunks.size()) EXPECT_NE(s, MPCA_OK) << "swap " << i;
      else EXPECT_EQ(s, MPCA_OK) << "swap " << i;
      ++cases;
    }
    {  // dropped
      RawFile bad = file;
      bad.chunks.erase(bad.chunks.begin() + long(i));
      const mpca_status s = Open(JoinChunks(bad));
      if (!ancillary) EXPECT_NE(s, MPCA_OK) << "dropped " << i;
      ++cases;
    }
  }
  std::printf("[ cases    ] %zu emptied, duplicated, swapped or dropped chunks\n", cases);
}

TEST_P(EachFile, ChunkLengthsPastTheEnd) {
  const std::vector<uint8_t> file = File();
  const RawFile split = SplitChunks(file);
  size_t at = format::kFileHeaderSize, cases = 0;
  for (const auto& c : split.chunks) {
    for (uint32_t length : {uint32_t(file.size() - at), uint32_t(file.size()), 0xFFFFFFFFu, 0x7FFFFFF0u}) {
      std::vector<uint8_t> bad = file;
      std::memcpy(bad.data() + at + 4, &length, 4);
      EXPECT_NE(Open(bad), MPCA_OK) << "chunk at " << at;
      EXPECT_NE(OpenWithoutCrc(bad), MPCA_OK) << "chunk at " << at;
      ++cases;
    }
    at += format::kChunkHeaderSize + c.payload.size() + format::kChunkTrailerSize;
  }
  std::printf("[ cases    ] %zu chunk lengths past the end\n", cases);
}

TEST_P(EachFile, GarbageInTheDracoPayload) {
  const RawFile file = SplitChunks(File());
  const int topo = FindChunk(file, format::kChunkTopology);
  ASSERT_GE(topo, 0);
  std::mt19937 random(7);
  size_t cases = 0;
  const std::vector<uint8_t>& payload = file.chunks[size_t(topo)].payload;
  for (int trial = 0; trial < 300; ++trial) {
    RawFile bad = file;
    std::vector<uint8_t>& p = bad.chunks[size_t(topo)].payload;
    // Damage inside the Draco bitstream (after the coder byte and
    // draco_size, which is rewritten to fit), so Draco itself meets it.
    constexpr size_t kDraco = 5;
    switch (trial % 3) {
      case 0:  // random bytes
        for (size_t i = kDraco; i < p.size(); ++i) p[i] = uint8_t(random());
        break;
      case 1:  // a few bytes changed
        for (int k = 0; k < 4; ++k) p[kDraco + random() % (p.size() - kDraco)] ^= uint8_t(1 + random() % 255);
        break;
      default:  // cut short
        p.resize(kDraco + random() % (payload.size() - kDraco));
    }
    const uint32_t draco_size = uint32_t(p.size() - kDraco);
    std::memcpy(p.data() + 1, &draco_size, 4);
    const mpca_status s = Open(JoinChunks(bad));
    // Random or cut-short bytes never make a valid mesh of T faces; a few
    // changed bytes may (Draco has no checksum), so those may open.
    if (trial % 3 == 1) EXPECT_TRUE(IsKnownStatus(s)) << "trial " << trial;
    else EXPECT_TRUE(IsKnownError(s)) << "trial " << trial;
    ++cases;
  }
  std::printf("[ cases    ] %zu damaged Draco payloads\n", cases);
}

// A triangle strip over vertices [first, first + count).
std::vector<uint32_t> Strip(uint32_t first, uint32_t count) {
  std::vector<uint32_t> triangles;
  for (uint32_t v = first; v + 2 < first + count; ++v) triangles.insert(triangles.end(), {v, v + 1, v + 2});
  return triangles;
}

// Faces that name vertex N (one past the last) are refused by the index
// check itself: the header's triangle count is set to the forged mesh's, so
// Draco's face count agrees, and the same strip one vertex lower opens, so
// nothing but the index differs.
TEST(CorruptFile, TriangleIndicesOutOfRange) {
  const RawFile file = SplitChunks(Released("creature-v1.0.mpca"));
  uint32_t n;
  std::memcpy(&n, file.chunks[0].payload.data(), 4);
  const size_t topo = size_t(FindChunk(file, format::kChunkTopology));
  std::set<uint8_t> coders;
  // The strip alone goes to Edgebreaker; with a degenerate face added
  // Edgebreaker is refused (it would drop the face) and the sequential
  // coder carries it: both coders' index paths are reached.
  for (bool degenerate : {false, true})
    for (uint32_t first : {0u, 1u}) {
      std::vector<uint32_t> triangles = Strip(first, n);
      if (degenerate) triangles.insert(triangles.end(), {first, first, first + 1});
      const enc::TopologyChoice choice = enc::EncodeTopology(triangles, first + n);
      coders.insert(choice.coder);
      RawFile forged = file;
      const uint32_t faces = uint32_t(triangles.size() / 3);
      std::memcpy(forged.chunks[0].payload.data() + 8, &faces, 4);  // HEAD triangle_count
      forged.chunks[topo].payload = choice.payload;
      EXPECT_EQ(Open(JoinChunks(forged)), first == 0 ? MPCA_OK : MPCA_ERROR_TOPOLOGY)
          << "coder " << int(choice.coder) << (degenerate ? " with a degenerate face" : "");
    }
  EXPECT_EQ(coders, (std::set<uint8_t>{format::kTopologyDracoSequential, format::kTopologyDracoEdgebreaker}));
}

INSTANTIATE_TEST_SUITE_P(Released, EachFile,
                         ::testing::Values("creature-v1.0.mpca", "creature-medium-v2.0.mpca", "flag-v4.0.mpca",
                                           "waves-parts-v4.0.mpca", "quadruped-r12f40-v5.0.mpca", "biped-r16f60-maps-v5.0.mpca",
                                           "crossing-r16f60-maps-v6.0.mpca", "crossing-r24f60-tables-v7.0.mpca",
                                           "seamed-biped-r12f40-v8.0.mpca"),
                         [](const auto& info) {
                           const std::string name = info.param;
                           const std::string v = name.substr(name.rfind("-v") + 2, 1);
                           return "v" + v + (v == "1" || v == "2" ? ""
                                             : name.find("parts") != std::string::npos ? "_parts" : name.find("maps") != std::string::npos ? "_maps"
                                             : name.find("tables") != std::string::npos ? "_tables" : "_one_part");
                         });

// Where spec and decoder disagreed (issue 11), the spec's rule, each case
// built from a released file so that the check itself is what is reached.
TEST(SpecRules, PalnInAVersion1FileIsMalformed) {
  RawFile v1 = SplitChunks(Released("creature-v1.0.mpca"));
  const RawFile v2 = SplitChunks(Released("creature-medium-v2.0.mpca"));
  const int paln = FindChunk(v2, format::kChunkPartAlignment);
  ASSERT_GE(paln, 0);
  ASSERT_EQ(Open(JoinChunks(v1)), MPCA_OK);
  v1.chunks.insert(v1.chunks.end() - 1, v2.chunks[size_t(paln)]);  // before MEND
  EXPECT_EQ(Open(JoinChunks(v1)), MPCA_ERROR_MALFORMED);
}

TEST(SpecRules, DuplicateMetadataIsRefused) {
  for (const char* name : {"creature-v1.0.mpca", "creature-medium-v2.0.mpca"}) {
    RawFile f = SplitChunks(Released(name));
    const int meta = FindChunk(f, format::kChunkMetadata);
    ASSERT_GE(meta, 0) << name;
    f.chunks.insert(f.chunks.begin() + meta, f.chunks[size_t(meta)]);
    EXPECT_EQ(Open(JoinChunks(f)), MPCA_ERROR_DUPLICATE_CHUNK) << name;
  }
}

TEST(SpecRules, SimilarityFlagWithoutOwnMapsIsMalformed) {
  // Parts on the global maps only: every part's flags are 0.
  EncodeOptions o;
  o.method = Method::kMotion;
  o.align = Alignment::kAffine;
  o.part_alignment = false;
  const EncodeResult r = EncodeMotion(test::MediumCreature(), o);
  ASSERT_EQ(r.method, Method::kMotion);
  RawFile f = SplitChunks(r.bytes);
  ASSERT_EQ(Open(JoinChunks(f)), MPCA_OK);
  const int part = FindChunk(f, format::kChunkParts);
  ASSERT_GE(part, 0);
  std::vector<uint8_t>& table = f.chunks[size_t(part)].payload;
  uint32_t count;
  std::memcpy(&count, table.data(), 4);
  int plain = -1;  // a part without its own maps
  for (uint32_t p = 0; p < count && plain < 0; ++p)
    if (table[4 + 9 * p + 8] == 0) plain = int(p);
  ASSERT_GE(plain, 0) << "the released file has a part on the global maps";
  table[4 + 9 * size_t(plain) + 8] = 2;  // bit 1 alone
  EXPECT_EQ(Open(JoinChunks(f)), MPCA_ERROR_MALFORMED);
}
