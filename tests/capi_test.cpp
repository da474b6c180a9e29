// The runtime decoder's C API as a game engine uses it: fractional-time
// playback, frame ranges, normals, argument checks and decoding from many
// threads at once.
#include <algorithm>
#define ZSTD_STATIC_LINKING_ONLY  // ZSTD_estimateDCtxSize
#include <zstd.h>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <thread>
#include <vector>

#include "codec/enc/encoder.h"
#include "io/file_util.h"
#include "mpca/mpca.h"
#include "format/format_shared.h"
#include "tests/chunk_edit.h"
#include "tests/test_support.h"

using namespace mpca;

namespace {

// A multi-part file (blended borders) and a single-part one, encoded once.
const std::vector<uint8_t>& MotionFile() {
  static const std::vector<uint8_t> bytes = Encode(test::MediumCreature(), {}).bytes;
  return bytes;
}
const std::vector<uint8_t>& PcaFile() {
  static const std::vector<uint8_t> bytes = [] {
    EncodeOptions o;
    o.method = Method::kPca;
    return Encode(test::SmallCreature(), o).bytes;
  }();
  return bytes;
}

struct Decoder {
  explicit Decoder(const std::vector<uint8_t>& bytes) {
    EXPECT_EQ(mpca_decoder_create(bytes.data(), bytes.size(), nullptr, nullptr, &d), MPCA_OK);
    mpca_decoder_info(d, &info);
  }
  ~Decoder() { mpca_decoder_destroy(d); }
  std::vector<float> Frame(uint32_t f) const {
    std::vector<float> out(size_t(info.vertex_count) * 3);
    EXPECT_EQ(mpca_decoder_decode_frame(d, f, out.data(), 12, out.size() * 4), MPCA_OK);
    return out;
  }
  std::vector<float> Time(double t) const {
    std::vector<float> out(size_t(info.vertex_count) * 3);
    EXPECT_EQ(mpca_decoder_decode_time(d, t, out.data(), 12, out.size() * 4), MPCA_OK);
    return out;
  }
  mpca_decoder* d = nullptr;
  mpca_info info{};
};

// A version 4.0 file of parts with mesh-predicted means and bases.
const std::vector<uint8_t>& MeshPredictedFile() {
  static const std::vector<uint8_t> bytes =
      io::ReadFileBytes(std::string(MPCA_SOURCE_DIR) + "/corpus/conformance/waves-parts-v4.0.mpca");
  return bytes;
}

class BothFiles : public ::testing::TestWithParam<int> {
 protected:
  const std::vector<uint8_t>& File() const {
    return GetParam() == 2 ? MeshPredictedFile() : GetParam() ? MotionFile() : PcaFile();
  }
};

}  // namespace

TEST_P(BothFiles, TimeAtAFrameIsThatFrame) {
  Decoder dec(File());
  ASSERT_GT(dec.info.frames_per_second, 0);
  for (uint32_t f = 0; f < dec.info.frame_count; f += 3)
    EXPECT_EQ(dec.Time(f / double(dec.info.frames_per_second)), dec.Frame(f)) << "frame " << f;
  const uint32_t last = dec.info.frame_count - 1;
  EXPECT_EQ(dec.Time(last / double(dec.info.frames_per_second)), dec.Frame(last));
}

TEST_P(BothFiles, TimeBetweenFramesBlendsPositionsLinearly) {
  Decoder dec(File());
  const double fps = dec.info.frames_per_second;
  for (uint32_t f : {0u, 5u, dec.info.frame_count - 2}) {
    const std::vector<float> a = dec.Frame(f), b = dec.Frame(f + 1);
    for (double alpha : {0.25, 0.5, 0.9}) {
      const std::vector<float> mid = dec.Time((f + alpha) / fps);
      double worst = 0, scale = 0;
      for (size_t i = 0; i < a.size(); ++i) {
        const double expected = (1 - alpha) * a[i] + alpha * b[i];
        worst = std::max(worst, std::abs(mid[i] - expected));
        scale = std::max(scale, std::abs(expected));
      }
      EXPECT_LT(worst, 1e-5 * scale) << "frame " << f << " + " << alpha;
    }
  }
}

TEST_P(BothFiles, TimesOutsideTheSequenceAreRefused) {
  Decoder dec(File());
  std::vector<float> out(size_t(dec.info.vertex_count) * 3);
  const double end = (dec.info.frame_count - 1) / double(dec.info.frames_per_second);
  const size_t bytes = out.size() * 4;
  EXPECT_EQ(mpca_decoder_decode_time(dec.d, -0.1, out.data(), 12, bytes), MPCA_ERROR_OUT_OF_RANGE);
  EXPECT_EQ(mpca_decoder_decode_time(dec.d, end + 0.1, out.data(), 12, bytes),
            MPCA_ERROR_OUT_OF_RANGE);
  EXPECT_EQ(mpca_decoder_decode_time(dec.d, NAN, out.data(), 12, bytes),
            MPCA_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(mpca_decoder_decode_time(dec.d, 0, out.data(), 12, bytes - 4),
            MPCA_ERROR_BUFFER_TOO_SMALL);
  EXPECT_EQ(mpca_decoder_decode_time(dec.d, 0, out.data(), 10, bytes), MPCA_ERROR_INVALID_ARGUMENT);
  // Rounding of t = f / fps at the very end is absorbed, not refused.
  EXPECT_EQ(mpca_decoder_decode_time(dec.d, end * (1 + 1e-9), out.data(), 12, bytes), MPCA_OK);
}

TEST_P(BothFiles, FrameRangeEqualsSingleFrames) {
  Decoder dec(File());
  const uint32_t n = dec.info.vertex_count, first = 2, count = 5;
  const size_t stride = 16, frame_stride = size_t(n) * stride + 8;
  std::vector<float> all(frame_stride / 4 * count, -1.0f);
  ASSERT_EQ(mpca_decoder_decode_frames(dec.d, first, count, all.data(), stride, frame_stride,
                                       all.size() * 4),
            MPCA_OK);
  for (uint32_t j = 0; j < count; ++j) {
    const std::vector<float> one = dec.Frame(first + j);
    for (uint32_t v = 0; v < n; ++v)
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(all[j * frame_stride / 4 + v * 4 + c], one[3 * v + c]) << j << " " << v;
  }
  EXPECT_EQ(all[3], -1.0f);  // the padding float in the stride is left alone
  EXPECT_EQ(mpca_decoder_decode_frames(dec.d, dec.info.frame_count - 1, 2, all.data(), stride,
                                       frame_stride, all.size() * 4),
            MPCA_ERROR_OUT_OF_RANGE);
  // The span mpca.h documents: the last frame's last vertex ends the buffer.
  // Checked against a buffer of exactly that many bytes followed by
  // sentinels, so an over-write shows whatever the code computes (and under
  // ASan the exact-size copy traps it).
  const size_t need = (count - 1) * frame_stride + (n - 1) * stride + 12;
  std::vector<float> exact(need / 4 + 16, 7.0f);
  EXPECT_EQ(mpca_decoder_decode_frames(dec.d, first, count, exact.data(), stride, frame_stride, need), MPCA_OK);
  for (size_t i = need / 4; i < exact.size(); ++i) ASSERT_EQ(exact[i], 7.0f) << "wrote past the span at float " << i;
  const std::vector<float> last = dec.Frame(first + count - 1);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(exact[need / 4 - 3 + size_t(c)], last[3 * (n - 1) + size_t(c)]);
  std::vector<uint8_t> heap(need);  // exact size: an overrun is a heap-buffer-overflow under ASan
  EXPECT_EQ(mpca_decoder_decode_frames(dec.d, 0, count, reinterpret_cast<float*>(heap.data()), stride, frame_stride,
                                       heap.size()),
            MPCA_OK);
  EXPECT_EQ(mpca_decoder_decode_frames(dec.d, 0, count, all.data(), stride, frame_stride,
                                       need - 1),
            MPCA_ERROR_BUFFER_TOO_SMALL);
  EXPECT_EQ(mpca_decoder_decode_frames(dec.d, 0, 2, all.data(), stride, 12, all.size() * 4),
            MPCA_ERROR_INVALID_ARGUMENT);  // frames would overlap
}

TEST_P(BothFiles, NormalsAreUnitAreaWeightedAndInterleave) {
  Decoder dec(File());
  const uint32_t n = dec.info.vertex_count;
  std::vector<uint32_t> tris(size_t(dec.info.triangle_count) * 3);
  ASSERT_EQ(mpca_decoder_triangles(dec.d, tris.data(), tris.size()), MPCA_OK);
  // Interleaved position + normal, as a vertex buffer holds them.
  std::vector<float> vb(size_t(n) * 6);
  ASSERT_EQ(mpca_decoder_decode_frame(dec.d, 7, vb.data(), 24, vb.size() * 4), MPCA_OK);
  ASSERT_EQ(mpca_decoder_normals(dec.d, vb.data(), 24, vb.size() * 4, vb.data() + 3, 24,
                                 vb.size() * 4 - 12),
            MPCA_OK);
  // Reference in double precision from the same positions.
  std::vector<double> ref(size_t(n) * 3, 0.0);
  for (size_t t = 0; t < tris.size(); t += 3) {
    const float* p[3] = {&vb[6 * tris[t]], &vb[6 * tris[t + 1]], &vb[6 * tris[t + 2]]};
    double u[3], w[3];
    for (int c = 0; c < 3; ++c) u[c] = p[1][c] - p[0][c], w[c] = p[2][c] - p[0][c];
    const double cr[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                          u[0] * w[1] - u[1] * w[0]};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) ref[3 * tris[t + k] + c] += cr[c];
  }
  const std::vector<float> positions = dec.Frame(7);
  for (uint32_t v = 0; v < n; ++v) {
    const float* got = &vb[6 * v + 3];
    const double len = std::sqrt(ref[3 * v] * ref[3 * v] + ref[3 * v + 1] * ref[3 * v + 1] +
                                 ref[3 * v + 2] * ref[3 * v + 2]);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(got[c], len > 0 ? ref[3 * v + c] / len : 0.0, 1e-4) << "vertex " << v;
      EXPECT_EQ(vb[6 * v + c], positions[3 * v + c]);  // positions untouched
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Files, BothFiles, ::testing::Values(0, 1, 2), [](const auto& info) {
  return std::string(info.param == 2 ? "mesh_predicted_v4" : info.param ? "motion" : "pca");
});

TEST(CApi, MotionFileHasSeveralParts) {
  Decoder dec(MotionFile());
  EXPECT_GT(dec.info.part_count, 1u);  // else the blend paths above go untested
}

// One decoder, many threads, each decoding its own frames and times: the
// results equal a single-threaded decode bit for bit.
TEST(CApi, OneDecoderServesManyThreads) {
  Decoder dec(MotionFile());
  const uint32_t frames = dec.info.frame_count;
  const double fps = dec.info.frames_per_second;
  std::vector<std::vector<float>> serial(frames), timed(frames);
  for (uint32_t f = 0; f < frames; ++f) {
    serial[f] = dec.Frame(f);
    timed[f] = dec.Time((f + 0.37 * (f + 1 < frames)) / fps);
  }
  const unsigned threads = 8;
  std::vector<int> mismatches(threads, 0);
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      std::vector<float> out(serial[0].size()), normals(out.size());
      for (int round = 0; round < 20; ++round)
        for (uint32_t f = (t + round) % frames; f < frames; f += threads) {
          if (mpca_decoder_decode_frame(dec.d, f, out.data(), 12, out.size() * 4) != MPCA_OK ||
              out != serial[f])
            ++mismatches[t];
          if (mpca_decoder_decode_time(dec.d, (f + 0.37 * (f + 1 < frames)) / fps, out.data(), 12,
                                       out.size() * 4) != MPCA_OK ||
              out != timed[f])
            ++mismatches[t];
          mpca_decoder_normals(dec.d, out.data(), 12, out.size() * 4, normals.data(), 12,
                               normals.size() * 4);
        }
    });
  for (std::thread& th : pool) th.join();
  for (unsigned t = 0; t < threads; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

TEST(CApi, VersionMatchesTheHeader) {
  EXPECT_EQ(mpca_version(),
            MPCA_VERSION_MAJOR * 10000u + MPCA_VERSION_MINOR * 100u + MPCA_VERSION_PATCH);
}

// Strides near SIZE_MAX: the span (vertices - 1) * stride + 12 wraps 64
// bits, and a wrapped span would pass the buffer check and write out of
// bounds. Every entry point must refuse and leave the buffer untouched.
TEST_P(BothFiles, AbsurdStridesAreRefusedWithoutWriting) {
  Decoder dec(File());
  ASSERT_GT(dec.info.vertex_count, 2u);
  std::vector<float> buffer(size_t(dec.info.vertex_count) * 3, -7.0f);
  const size_t bytes = buffer.size() * 4;
  // (n - 1) * stride + 12 for this stride wraps to a few bytes.
  const uint64_t n1 = dec.info.vertex_count - 1;
  // The smallest multiple of 4 whose product with n - 1 reaches 2^64.
  const size_t wrapping = size_t(((UINT64_MAX / n1) + 1 + 3) & ~uint64_t(3));
  ASSERT_LT(n1 * uint64_t(wrapping) + 12, uint64_t(bytes)) << "the stride must wrap to a span the buffer holds";
  for (size_t stride : {SIZE_MAX - 3, wrapping, SIZE_MAX / 2 & ~size_t(3)}) {
    SCOPED_TRACE(stride);
    EXPECT_EQ(mpca_decoder_decode_frame(dec.d, 0, buffer.data(), stride, bytes), MPCA_ERROR_BUFFER_TOO_SMALL);
    EXPECT_EQ(mpca_decoder_decode_time(dec.d, 0.0, buffer.data(), stride, bytes), MPCA_ERROR_BUFFER_TOO_SMALL);
    EXPECT_EQ(mpca_decoder_decode_frames(dec.d, 0, 2, buffer.data(), 12, stride, bytes), MPCA_ERROR_BUFFER_TOO_SMALL);
    std::vector<float> normals(buffer.size());
    EXPECT_EQ(mpca_decoder_normals(dec.d, buffer.data(), 12, bytes, normals.data(), stride, bytes),
              MPCA_ERROR_BUFFER_TOO_SMALL);
    for (float x : buffer) ASSERT_EQ(x, -7.0f);
  }
}

// The memory limit holds the bytes live at once, as mpca.h says: freed
// scratch stops counting. A file opens with the limit set exactly to the
// peak its allocator saw, and fails one byte under it.
struct Peak {
  size_t live = 0, peak = 0;
  std::vector<std::pair<void*, size_t>> blocks;
};
void* PeakAlloc(void* opaque, size_t size) {
  auto* p = static_cast<Peak*>(opaque);
  void* block = std::malloc(size);
  p->blocks.push_back({block, size});
  p->live += size;
  p->peak = std::max(p->peak, p->live);
  return block;
}
void PeakFree(void* opaque, void* block) {
  auto* p = static_cast<Peak*>(opaque);
  for (auto& b : p->blocks)
    if (b.first == block) {
      p->live -= b.second;
      b = {nullptr, 0};
      break;
    }
  std::free(block);
}

TEST_P(BothFiles, MemoryLimitCountsLiveBytesExactly) {
  const std::vector<uint8_t>& bytes = File();
  Peak unlimited;
  mpca_allocator hook{&unlimited, PeakAlloc, PeakFree};
  mpca_decoder* d = nullptr;
  ASSERT_EQ(mpca_decoder_create(bytes.data(), bytes.size(), &hook, nullptr, &d), MPCA_OK);
  mpca_decoder_destroy(d);
  EXPECT_EQ(unlimited.live, 0u) << "every block is freed";
  const uint64_t peak = unlimited.peak;
  ASSERT_GT(peak, 0u);
  for (uint64_t limit : {peak, peak - 1}) {
    Peak seen;
    mpca_allocator counted{&seen, PeakAlloc, PeakFree};
    mpca_limits limits{0, 0, limit, 0, 0};
    d = nullptr;
    const mpca_status s = mpca_decoder_create(bytes.data(), bytes.size(), &counted, &limits, &d);
    EXPECT_EQ(s, limit == peak ? MPCA_OK : MPCA_ERROR_LIMIT_EXCEEDED) << limit << " of peak " << peak;
    EXPECT_LE(seen.peak, limit);
    mpca_decoder_destroy(d);
  }
}

// mpca_info.aligned says whether any maps are applied: with every part on
// its own maps there is no global ALGN, and the file is still aligned.
TEST_P(BothFiles, TriangleLimitIsCheckedBeforeDraco) {
  const std::vector<uint8_t>& bytes = File();
  Decoder open(bytes);
  const uint32_t t = open.info.triangle_count;
  ASSERT_GT(t, 1u);
  mpca_limits limits{};
  mpca_decoder* d = nullptr;
  limits.max_triangles = t;
  EXPECT_EQ(mpca_decoder_create(bytes.data(), bytes.size(), nullptr, &limits, &d), MPCA_OK);
  mpca_decoder_destroy(d);
  d = nullptr;
  limits.max_triangles = t - 1;
  EXPECT_EQ(mpca_decoder_create(bytes.data(), bytes.size(), nullptr, &limits, &d), MPCA_ERROR_LIMIT_EXCEEDED);
  EXPECT_EQ(d, nullptr);
  // Checked before Draco runs: with garbage in TOPO the limit still names
  // the refusal (Draco would give TOPOLOGY).
  test::RawFile garbage = test::SplitChunks(bytes);
  std::vector<uint8_t>& topo = garbage.chunks[size_t(test::FindChunk(garbage, format::kChunkTopology))].payload;
  for (size_t i = 5; i < topo.size(); ++i) topo[i] = uint8_t(i * 131);
  const std::vector<uint8_t> forged = test::JoinChunks(garbage);
  EXPECT_EQ(mpca_decoder_create(forged.data(), forged.size(), nullptr, nullptr, &d), MPCA_ERROR_TOPOLOGY);
  EXPECT_EQ(mpca_decoder_create(forged.data(), forged.size(), nullptr, &limits, &d), MPCA_ERROR_LIMIT_EXCEEDED);
  limits = {};
  limits.reserved = 1;  // a field this version does not know: refused, not ignored
  EXPECT_EQ(mpca_decoder_create(bytes.data(), bytes.size(), nullptr, &limits, &d), MPCA_ERROR_INVALID_ARGUMENT);
}

TEST(CApi, AlignedCountsPartMaps) {
  Animation a = test::MediumCreature();
  EncodeOptions o;
  o.method = Method::kPca;
  o.align = Alignment::kSimilarity;  // one part, its own maps, no ALGN
  const std::vector<uint8_t> own = Encode(a, o).bytes;
  Decoder dec(own);
  mpca_part_info part;
  ASSERT_EQ(mpca_decoder_part(dec.d, 0, &part), MPCA_OK);
  ASSERT_EQ(part.own_alignment, 1);
  EXPECT_EQ(dec.info.aligned, 1);
  o.align = Alignment::kNone;
  Decoder none(Encode(a, o).bytes);
  EXPECT_EQ(none.info.aligned, 0);
}

// zstd's decompression context is allocated through the caller's hook and
// counted against the limit: the peak a hook sees while opening even a
// small file includes it (before, zstd called malloc behind the hook).
TEST(CApi, ZstdAllocatesThroughTheHook) {
  const std::vector<uint8_t>& bytes = PcaFile();
  Peak seen;
  mpca_allocator hook{&seen, PeakAlloc, PeakFree};
  mpca_decoder* d = nullptr;
  ASSERT_EQ(mpca_decoder_create(bytes.data(), bytes.size(), &hook, nullptr, &d), MPCA_OK);
  mpca_decoder_destroy(d);
  EXPECT_GE(seen.peak, ZSTD_estimateDCtxSize());
  // And a limit too small for that context refuses the file cleanly.
  mpca_limits limits{0, 0, ZSTD_estimateDCtxSize() / 2, 0, 0};
  EXPECT_EQ(mpca_decoder_create(bytes.data(), bytes.size(), nullptr, &limits, &d), MPCA_ERROR_LIMIT_EXCEEDED);
  EXPECT_EQ(d, nullptr);
}
