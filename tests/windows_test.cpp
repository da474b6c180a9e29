// Time windows (version 3, issue 12): what a user of a long sequence relies
// on. The KG target holds for the whole sequence on the decoded file; the
// frames beside a window boundary are no worse than the whole-sequence
// file's; playback across a boundary is the straight-line blend; a streamed
// prefix plays its windows and takes the rest by appending; forged seek
// tables and windows are refused; the default keeps short sequences whole.
#include <cmath>
#include <cstring>
#include <memory>

#include "codec/enc/decode_animation.h"
#include "codec/enc/enc_topology.h"
#include "codec/enc/enc_windows.h"
#include "codec/enc/encoder.h"
#include "corpus/families.h"
#include "format/format_shared.h"
#include "mpca/mpca.h"
#include "tests/chunk_edit.h"
#include "tests/test_support.h"

using namespace mpca;

namespace {

// A skinned biped walking for 300 frames: three windows of 100.
const Animation& Walk() {
  static const Animation a = [] {
    corpus::FamilyOptions o;
    o.frames = 300;
    o.resolution = 16;
    return corpus::GenerateFamily(corpus::Family::kBiped, o);
  }();
  return a;
}

const std::vector<uint8_t>& Windowed() {
  static const std::vector<uint8_t> bytes = [] {
    EncodeOptions o;
    o.window = 100;
    return Encode(Walk(), o).bytes;
  }();
  return bytes;
}

using Decoder = std::unique_ptr<mpca_decoder, void (*)(mpca_decoder*)>;
Decoder Open(const std::vector<uint8_t>& bytes, mpca_status* status = nullptr) {
  mpca_decoder* d = nullptr;
  const mpca_status s = mpca_decoder_create(bytes.data(), bytes.size(), nullptr, nullptr, &d);
  if (status) *status = s;
  return Decoder(d, mpca_decoder_destroy);
}

// Rewrites WNDX's offsets and sizes from the chunks as they now are, so a
// forged window reaches the window's own checks rather than the index's.
void FixIndex(test::RawFile& f) {
  const int index = test::FindChunk(f, format::kChunkWindowIndex);
  uint64_t at = format::kFileHeaderSize;
  size_t entry = 0;
  for (const auto& c : f.chunks) {
    const uint64_t size = format::kChunkHeaderSize + c.payload.size() + format::kChunkTrailerSize;
    if (c.type == format::kChunkWindow && (entry + 1) * 24 <= f.chunks[size_t(index)].payload.size()) {
      std::memcpy(f.chunks[size_t(index)].payload.data() + entry * 24 + 8, &at, 8);
      std::memcpy(f.chunks[size_t(index)].payload.data() + entry * 24 + 16, &size, 8);
      ++entry;
    }
    at += size;
  }
}

// Largest vertex distance between decoded frame f and the input's.
double FrameMaxError(const Animation& input, const Animation& decoded, uint32_t f) {
  double worst = 0;
  for (uint32_t v = 0; v < input.vertex_count; ++v) {
    const float* p = input.Frame(f) + 3 * v;
    const float* q = decoded.Frame(f) + 3 * v;
    worst = std::max(worst, std::hypot(double(p[0]) - q[0], std::hypot(double(p[1]) - q[1], double(p[2]) - q[2])));
  }
  return worst;
}

}  // namespace

TEST(Windows, DefaultKeepsSequencesUpTo1024FramesWhole) {
  EXPECT_EQ(enc::ChooseWindow(400, -1), 0u);
  EXPECT_EQ(enc::ChooseWindow(1024, -1), 0u);
  EXPECT_EQ(enc::ChooseWindow(1025, -1), 1024u);
  EXPECT_EQ(enc::ChooseWindow(300, 0), 0u);
  EXPECT_EQ(enc::ChooseWindow(300, 300), 0u);  // one window is the whole sequence
  EXPECT_EQ(enc::WindowLengths(1025, 512), (std::vector<uint32_t>{342, 342, 341}));
  // A default encode of the 300-frame walk is not windowed (not version 3).
  const std::vector<uint8_t> whole = Encode(Walk(), {}).bytes;
  EXPECT_NE(whole[8], 3);
}

TEST(Windows, WholeSequenceMeetsTheTargetOnTheDecodedFile) {
  for (double target : {0.5, 0.1}) {
    EncodeOptions o;
    o.window = 100;
    o.target_error = target;
    const EncodeResult r = Encode(Walk(), o);
    ASSERT_TRUE(r.target_met);
    EXPECT_EQ(r.bytes[8], 3) << "version 3";
    mpca_status s;
    Decoder d = Open(r.bytes, &s);
    ASSERT_EQ(s, MPCA_OK);
    mpca_info info;
    mpca_decoder_info(d.get(), &info);
    EXPECT_EQ(info.window_count, 3u);
    EXPECT_EQ(info.frame_count, 300u);
    EXPECT_EQ(info.frames_available, 300u);
    const Animation back = DecodeAnimation(r.bytes, "windows");
    EXPECT_LE(MeasureError(Walk(), back.positions.data()).kg_percent, target);
    EXPECT_EQ(enc::CanonicalTriangles(back.triangles), enc::CanonicalTriangles(Walk().triangles));
  }
}

// The file's max-error report holds at the frames beside every boundary
// (measured here on the decoded frames), and they are no outliers: within
// twice the whole-sequence file's worst vertex (each window spends the same
// KG budget on its own frames; measured 1.2 to 1.4 times here).
TEST(Windows, FramesBesideEachBoundaryAreWithinTheMaxErrorFigures) {
  EncodeOptions o;
  o.window = 100;
  const EncodeResult windowed = Encode(Walk(), o);
  ASSERT_EQ(windowed.bytes, Windowed());
  const Animation back = DecodeAnimation(windowed.bytes, "windows");
  EncodeOptions whole;
  whole.window = 0;
  const EncodeResult reference = Encode(Walk(), whole);
  ASSERT_TRUE(reference.target_met);
  for (uint32_t boundary : {100u, 200u})
    for (uint32_t f : {boundary - 1, boundary}) {
      const double e = FrameMaxError(Walk(), back, f);
      EXPECT_LE(e, windowed.error.max_error * (1 + 1e-9)) << "frame " << f << ": the report does not cover it";
      EXPECT_LE(e, 2 * reference.error.max_error) << "frame " << f << " (whole-sequence file's max "
                                                   << reference.error.max_error << ")";
    }
}

TEST(Windows, TimeAcrossABoundaryBlendsTheTwoFrames) {
  Decoder d = Open(Windowed());
  ASSERT_TRUE(d);
  mpca_info info;
  mpca_decoder_info(d.get(), &info);
  const size_t floats = size_t(info.vertex_count) * 3;
  std::vector<float> a(floats), b(floats), mid(floats);
  ASSERT_EQ(mpca_decoder_decode_frame(d.get(), 99, a.data(), 12, floats * 4), MPCA_OK);
  ASSERT_EQ(mpca_decoder_decode_frame(d.get(), 100, b.data(), 12, floats * 4), MPCA_OK);
  for (double alpha : {0.25, 0.5, 0.75}) {
    ASSERT_EQ(mpca_decoder_decode_time(d.get(), (99 + alpha) / info.frames_per_second, mid.data(), 12, floats * 4),
              MPCA_OK);
    double worst = 0, scale = 0;
    for (size_t i = 0; i < floats; ++i) {
      const double expected = (1 - alpha) * a[i] + alpha * b[i];
      worst = std::max(worst, std::abs(mid[i] - expected));
      scale = std::max(scale, std::abs(expected));
    }
    EXPECT_LT(worst, 1e-5 * scale) << alpha;
  }
}

TEST(Windows, StreamedPrefixPlaysItsWindowsAndTakesTheRestByAppending) {
  const std::vector<uint8_t>& file = Windowed();
  // Chunk boundaries from the test's own splitter, not the decoder's index.
  const test::RawFile split = test::SplitChunks(file);
  std::vector<size_t> ends;
  size_t at = format::kFileHeaderSize;
  for (const auto& c : split.chunks) ends.push_back(at += format::kChunkHeaderSize + c.payload.size() + format::kChunkTrailerSize);
  ASSERT_GE(split.chunks.size(), 6u);  // HEAD TOPO WNDX WIND WIND WIND [META] MEND
  ASSERT_EQ(split.chunks[3].type, format::kChunkWindow);
  const size_t prefix = ends[3];  // through the first window

  mpca_decoder* raw = nullptr;
  EXPECT_EQ(mpca_decoder_create(file.data(), prefix, nullptr, nullptr, &raw), MPCA_ERROR_TRUNCATED);
  ASSERT_EQ(mpca_decoder_create_streaming(file.data(), prefix, nullptr, nullptr, &raw), MPCA_OK);
  Decoder streamed(raw, mpca_decoder_destroy);
  mpca_info info;
  mpca_decoder_info(streamed.get(), &info);
  EXPECT_EQ(info.frame_count, 300u);
  EXPECT_EQ(info.frames_available, 100u);
  const size_t floats = size_t(info.vertex_count) * 3;
  std::vector<float> got(floats), want(floats);
  Decoder whole = Open(file);
  EXPECT_EQ(mpca_decoder_decode_frame(streamed.get(), 100, got.data(), 12, floats * 4), MPCA_ERROR_NOT_YET_LOADED);
  EXPECT_EQ(mpca_decoder_decode_time(streamed.get(), 99.5 / info.frames_per_second, got.data(), 12, floats * 4),
            MPCA_ERROR_NOT_YET_LOADED);
  ASSERT_EQ(mpca_decoder_decode_frame(streamed.get(), 50, got.data(), 12, floats * 4), MPCA_OK);
  ASSERT_EQ(mpca_decoder_decode_frame(whole.get(), 50, want.data(), 12, floats * 4), MPCA_OK);
  EXPECT_EQ(got, want);
  // A damaged chunk is refused and the decoder keeps what it had.
  std::vector<uint8_t> bad(file.begin() + long(prefix), file.begin() + long(ends[4]));
  bad[bad.size() / 2] ^= 1;
  EXPECT_EQ(mpca_decoder_append(streamed.get(), bad.data(), bad.size()), MPCA_ERROR_CRC_MISMATCH);
  mpca_decoder_info(streamed.get(), &info);
  EXPECT_EQ(info.frames_available, 100u);
  // Half a chunk is refused as truncated; bytes_read says where to resume.
  EXPECT_EQ(mpca_decoder_append(streamed.get(), file.data() + prefix, (ends[4] - prefix) / 2), MPCA_ERROR_TRUNCATED);
  mpca_decoder_info(streamed.get(), &info);
  EXPECT_EQ(info.bytes_read, prefix);
  // The rest, a chunk at a time.
  for (size_t c = 4; c < ends.size(); ++c)
    ASSERT_EQ(mpca_decoder_append(streamed.get(), file.data() + ends[c - 1], ends[c] - ends[c - 1]), MPCA_OK) << c;
  mpca_decoder_info(streamed.get(), &info);
  EXPECT_EQ(info.frames_available, 300u);
  EXPECT_EQ(info.bytes_read, file.size());
  for (uint32_t f : {100u, 199u, 200u, 299u}) {
    ASSERT_EQ(mpca_decoder_decode_frame(streamed.get(), f, got.data(), 12, floats * 4), MPCA_OK);
    ASSERT_EQ(mpca_decoder_decode_frame(whole.get(), f, want.data(), 12, floats * 4), MPCA_OK);
    EXPECT_EQ(got, want) << f;
  }
  EXPECT_EQ(mpca_decoder_append(streamed.get(), file.data(), 1), MPCA_ERROR_INVALID_ARGUMENT);  // ended
}

TEST(Windows, ForgedIndexAndWindowsAreRefused) {
  const test::RawFile file = test::SplitChunks(Windowed());
  ASSERT_EQ(Open(test::JoinChunks(file)).get() != nullptr, true);
  const int index = test::FindChunk(file, format::kChunkWindowIndex);
  ASSERT_GE(index, 0);
  auto status = [](const test::RawFile& f) {
    mpca_status s;
    Open(test::JoinChunks(f), &s);
    return s;
  };
  {  // an offset one byte off
    test::RawFile bad = file;
    bad.chunks[size_t(index)].payload[8] ^= 1;
    EXPECT_EQ(status(bad), MPCA_ERROR_MALFORMED);
  }
  {  // frame counts that do not tile the sequence
    test::RawFile bad = file;
    bad.chunks[size_t(index)].payload[4] ^= 1;
    EXPECT_EQ(status(bad), MPCA_ERROR_MALFORMED);
  }
  {  // a window dropped (the next one's offset then disagrees)
    test::RawFile bad = file;
    bad.chunks.erase(bad.chunks.begin() + index + 2);
    EXPECT_EQ(status(bad), MPCA_ERROR_MALFORMED);
  }
  {  // the last window dropped and the index made to agree: one missing at MEND
    test::RawFile bad = file;
    bad.chunks.erase(bad.chunks.begin() + index + 3);
    FixIndex(bad);
    EXPECT_EQ(status(bad), MPCA_ERROR_MISSING_CHUNK);
  }
  {  // more windows than frames
    test::RawFile bad = file;
    const uint32_t many = 301;
    std::memcpy(bad.chunks[0].payload.data() + 24, &many, 4);
    EXPECT_EQ(status(bad), MPCA_ERROR_MALFORMED);
  }
  {  // HEAD's component count is not the windows' sum (checked at MEND)
    test::RawFile bad = file;
    bad.chunks[0].payload[20] ^= 1;
    EXPECT_EQ(status(bad), MPCA_ERROR_MALFORMED);
  }
  {  // the seek table twice
    test::RawFile bad = file;
    bad.chunks.insert(bad.chunks.begin() + index, bad.chunks[size_t(index)]);
    EXPECT_EQ(status(bad), MPCA_ERROR_DUPLICATE_CHUNK);
  }
  {  // no window count
    test::RawFile bad = file;
    std::memset(bad.chunks[0].payload.data() + 24, 0, 4);
    EXPECT_EQ(status(bad), MPCA_ERROR_MALFORMED);
  }
  {  // a top-level table where only windows may hold one
    test::RawFile bad = file;
    const test::RawFile inner = test::SplitChunks(bad.chunks[size_t(index) + 1].payload);
    bad.chunks.insert(bad.chunks.end() - 1, inner.chunks[size_t(test::FindChunk(inner, format::kChunkMean))]);
    EXPECT_EQ(status(bad), MPCA_ERROR_MALFORMED);
  }
  {  // the control for the two below: the index rewritten from the chunks opens
    test::RawFile same = file;
    FixIndex(same);
    EXPECT_EQ(status(same), MPCA_OK);
  }
  {  // a window that carries its own TOPO (the index made to agree)
    test::RawFile bad = file;
    test::RawFile inner = test::SplitChunks(bad.chunks[size_t(index) + 1].payload);
    inner.chunks.insert(inner.chunks.begin() + 1, file.chunks[size_t(test::FindChunk(file, format::kChunkTopology))]);
    bad.chunks[size_t(index) + 1].payload = test::JoinChunks(inner);
    FixIndex(bad);
    EXPECT_EQ(status(bad), MPCA_ERROR_MALFORMED);
  }
  {  // a window whose stream is itself version 3
    test::RawFile bad = file;
    bad.chunks[size_t(index) + 1].payload[8] = 3;
    FixIndex(bad);
    EXPECT_EQ(status(bad), MPCA_ERROR_MALFORMED);
  }
  {  // a window claiming another frame count than its entry
    test::RawFile bad = file;
    test::RawFile inner = test::SplitChunks(bad.chunks[size_t(index) + 1].payload);
    inner.chunks[0].payload[4] ^= 1;
    bad.chunks[size_t(index) + 1].payload = test::JoinChunks(inner);
    FixIndex(bad);
    EXPECT_EQ(status(bad), MPCA_ERROR_MALFORMED);
  }
}
