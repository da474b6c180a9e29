// Encode and decode speed. Run from a Release build:
//   build/bench/mpca_bench --benchmark_counters_tabular=true
// (peak encoder memory per entry: build/bench/mpca_encode_memory, one
// process per encode, since VmHWM is per process)
// Uses ../shared/corpus/chickenCrossing when present (the reference
// case), else the generated creature. Figures go to bench/results.md.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <fstream>
#include <nlohmann/json.hpp>

#include "codec/enc/enc_mesh_graph.h"
#include "codec/enc/enc_segment.h"
#include "codec/enc/encoder.h"
#include "corpus/generator.h"
#include "io/file_util.h"
#include "io/input.h"
#include "mpca/mpca.h"

namespace {

const mpca::Animation& Input() {
  static const mpca::Animation a = [] {
    const std::string chicken = std::string(MPCA_SHARED_CORPUS) + "/chickenCrossing/chickenCrossing.pc2";
    if (std::filesystem::exists(chicken)) return mpca::io::ReadAnimation(chicken, {});
    mpca::corpus::CreatureOptions o;
    o.rings = 120; o.sides = 25; o.frames = 400;
    return mpca::corpus::GenerateCreature(o);
  }();
  return a;
}

// MPCA_BENCH_FILE names an encoded file for the decode and roofline
// benchmarks instead (bench/speed_table.py passes the large-character
// stand-in this way, whose encode would dominate the run).
const char* BenchFile() {
  const char* path = std::getenv("MPCA_BENCH_FILE");
  return path && *path ? path : nullptr;
}

const std::vector<uint8_t>& Encoded() {
  static const std::vector<uint8_t> bytes = [] {
    if (!BenchFile()) return mpca::Encode(Input(), {}).bytes;
    try {
      return mpca::io::ReadFileBytes(BenchFile());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mpca_bench: MPCA_BENCH_FILE: %s\n", e.what());
      std::exit(1);
    }
  }();
  return bytes;
}

// The same input without mesh prediction: the 1.0/2.0 layout v0.3.0 wrote,
// so opening it measures what opening cost before version 4.
// Without the coding tools of issue 14: the 2.0 layout v0.3.0 wrote.
const std::vector<uint8_t>& EncodedWithoutCodingTools() {
  static const std::vector<uint8_t> bytes = [] {
    mpca::EncodeOptions o;
    o.mesh_prediction = false;
    o.rans_coding = false;
    return mpca::Encode(Input(), o).bytes;
  }();
  return bytes;
}

void BM_EncodePca(benchmark::State& state) {
  mpca::EncodeOptions o;
  o.method = mpca::Method::kPca;
  o.target_error = double(state.range(0)) / 100.0;
  size_t bytes = 0;
  for (auto _ : state) bytes = mpca::Encode(Input(), o).bytes.size();
  state.counters["bytes"] = double(bytes);
  state.counters["frames"] = Input().frame_count;
  state.counters["vertices"] = Input().vertex_count;
  state.SetLabel(Input().source);
}
BENCHMARK(BM_EncodePca)->Arg(50)->Arg(10)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The seed paper's analysis and decomposition alone (welded graph, motion
// complexity and similarity, region growing, merging, third pass): issue 3
// bounds it at twice BM_EncodePca/50.
void BM_MotionAnalysis(benchmark::State& state) {
  const mpca::Animation& a = Input();
  size_t parts = 0;
  for (auto _ : state) {
    mpca::enc::MeshGraph g = mpca::enc::BuildWeldedGraph(a);
    parts = mpca::enc::Segment(a, g, {}, 3).part_count;
  }
  state.counters["parts"] = double(parts);
}
BENCHMARK(BM_MotionAnalysis)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// An encode at the benchmark's target (range 0, in hundredths of a percent
// KG), default options otherwise, with the file's size as a counter.
void EncodeAtTarget(benchmark::State& state, mpca::EncodeResult (*encode)(const mpca::Animation&, const mpca::EncodeOptions&)) {
  mpca::EncodeOptions o;
  o.target_error = double(state.range(0)) / 100.0;
  size_t bytes = 0;
  for (auto _ : state) bytes = encode(Input(), o).bytes.size();
  state.counters["bytes"] = double(bytes);
}

// The motion encoder alone.
void BM_EncodeMotion(benchmark::State& state) { EncodeAtTarget(state, mpca::EncodeMotion); }
BENCHMARK(BM_EncodeMotion)->Arg(50)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The default encode (mpca-enc without options): the motion encoder and the
// single-pass one side by side, the smaller file kept. Issue 12 bounds it
// at twice BM_EncodePca/50.
void BM_EncodeDefault(benchmark::State& state) { EncodeAtTarget(state, mpca::Encode); }
BENCHMARK(BM_EncodeDefault)->Arg(50)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The benchmark file, opened; decoder is null (and the state skipped) if
// it does not open.
struct OpenFile {
  std::unique_ptr<mpca_decoder, void (*)(mpca_decoder*)> decoder{nullptr, mpca_decoder_destroy};
  mpca_info info{};
};

OpenFile Open(benchmark::State& state) {
  OpenFile file;
  mpca_decoder* d = nullptr;
  if (mpca_decoder_create(Encoded().data(), Encoded().size(), nullptr, nullptr, &d) != MPCA_OK) {
    state.SkipWithError("decoder_create failed");
    return file;
  }
  file.decoder.reset(d);
  mpca_decoder_info(d, &file.info);
  return file;
}

// What one frame's reconstruction must touch and compute (section 5 of the
// spec): each part reads its mean and k_p bases (3 n_p floats each), its k_p
// coefficients and a 12-float map, and, in a multi-part file, a vertex id
// and a weight per vertex; it writes 3 floats per vertex. Multiply-adds:
// 3 n_p k_p for the bases (the map's 9 per vertex are counted too).
struct FrameWork {
  double bytes = 0, madds = 0;
};
FrameWork WorkOf(const OpenFile& file) {
  FrameWork w;
  const mpca_info& info = file.info;
  for (uint32_t p = 0; p < info.part_count; ++p) {
    mpca_part_info part;
    mpca_decoder_part(file.decoder.get(), p, &part);
    const double n = part.vertex_count, k = part.component_count;
    w.bytes += 4 * (3 * n * (k + 1) + k + 12 + (info.part_count > 1 ? 2 * n : 0));
    w.madds += 3 * n * k + 9 * n;
  }
  w.bytes += 12.0 * info.vertex_count;  // the output
  return w;
}

void BM_DecodeFrame(benchmark::State& state) {
  OpenFile file = Open(state);
  if (!file.decoder) return;
  mpca_decoder* d = file.decoder.get();
  const mpca_info& info = file.info;
  std::vector<float> out(size_t(info.vertex_count) * 3);
  uint32_t frame = 0;
  for (auto _ : state) {
    mpca_decoder_decode_frame(d, frame, out.data(), 12, out.size() * 4);
    benchmark::DoNotOptimize(out.data());
    frame = (frame + 1) % info.frame_count;
  }
  state.counters["K"] = info.component_count;
  const FrameWork work = WorkOf(file);
  state.counters["bytes_touched"] = work.bytes;
  state.counters["madds"] = work.madds;
  state.counters["vertices/s"] = benchmark::Counter(double(info.vertex_count) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(out.size() * 4));
}
BENCHMARK(BM_DecodeFrame);

// IEEE half from float, round to nearest even (what an engine uploading
// half-float positions does itself; subnormal halves flush to zero, which
// positions in a mesh's range never reach).
uint16_t ToHalf(float value) {
  uint32_t bits;
  std::memcpy(&bits, &value, 4);
  const uint32_t sign = (bits >> 16) & 0x8000u;
  const int32_t exponent = int32_t((bits >> 23) & 0xffu) - 127 + 15;
  uint32_t mantissa = bits & 0x7fffffu;
  if (exponent <= 0) return uint16_t(sign);
  if (exponent >= 31) return uint16_t(sign | 0x7c00u);
  uint32_t half = sign | (uint32_t(exponent) << 10) | (mantissa >> 13);
  const uint32_t rest = mantissa & 0x1fffu;
  if (rest > 0x1000u || (rest == 0x1000u && (half & 1u))) ++half;  // carries into the exponent correctly
  return uint16_t(half);
}

// An engine that keeps half-float positions (8 bytes a vertex, padded)
// decodes floats and converts them: the conversion pass is all that a
// decoder writing halves itself could save (its sums stay in float), so
// this against BM_DecodeFrame bounds what such an API variant would gain.
void BM_DecodeFrameToHalf(benchmark::State& state) {
  OpenFile file = Open(state);
  if (!file.decoder) return;
  mpca_decoder* d = file.decoder.get();
  const mpca_info& info = file.info;
  std::vector<float> scratch(size_t(info.vertex_count) * 3);
  std::vector<uint16_t> vertices(size_t(info.vertex_count) * 4);
  uint32_t frame = 0;
  for (auto _ : state) {
    mpca_decoder_decode_frame(d, frame, scratch.data(), 12, scratch.size() * 4);
    for (uint32_t v = 0; v < info.vertex_count; ++v)
      for (int c = 0; c < 3; ++c) vertices[4 * size_t(v) + c] = ToHalf(scratch[3 * size_t(v) + c]);
    benchmark::DoNotOptimize(vertices.data());
    frame = (frame + 1) % info.frame_count;
  }
  state.counters["vertices/s"] = benchmark::Counter(double(info.vertex_count) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DecodeFrameToHalf);

// A game's update: a fractional time (two frames blended) plus normals
// into an interleaved position + normal buffer.
void BM_DecodeTimeWithNormals(benchmark::State& state) {
  OpenFile file = Open(state);
  if (!file.decoder) return;
  mpca_decoder* d = file.decoder.get();
  const mpca_info& info = file.info;
  std::vector<float> vb(size_t(info.vertex_count) * 6);
  const double step = 1.0 / 60.0, end = (info.frame_count - 1) / double(info.frames_per_second);
  double t = 0;
  for (auto _ : state) {
    mpca_decoder_decode_time(d, t, vb.data(), 24, vb.size() * 4);
    if (state.range(0)) mpca_decoder_normals(d, vb.data(), 24, vb.size() * 4, vb.data() + 3, 24, vb.size() * 4 - 12);
    benchmark::DoNotOptimize(vb.data());
    t = t + step > end ? 0 : t + step;
  }
  state.counters["vertices/s"] = benchmark::Counter(double(info.vertex_count) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DecodeTimeWithNormals)->Arg(0)->Arg(1);

// The whole sequence, frame after frame, into one buffer.
void BM_DecodeSequence(benchmark::State& state) {
  OpenFile file = Open(state);
  if (!file.decoder) return;
  mpca_decoder* d = file.decoder.get();
  const mpca_info& info = file.info;
  std::vector<float> out(size_t(info.vertex_count) * 3 * info.frame_count);
  for (auto _ : state) {
    for (uint32_t f = 0; f < info.frame_count; ++f)
      mpca_decoder_decode_frame(d, f, out.data() + size_t(f) * info.vertex_count * 3, 12, size_t(info.vertex_count) * 12);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["frames"] = info.frame_count;
  state.counters["vertices/s"] = benchmark::Counter(double(info.vertex_count) * info.frame_count * double(state.iterations()),
                                                    benchmark::Counter::kIsRate);
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(out.size() * 4));
}
BENCHMARK(BM_DecodeSequence)->Unit(benchmark::kMillisecond);

// Rooflines for one frame of the same file: a plain Eigen float product of
// the same total shape (3N x K bases times K coefficients, plus the mean),
// and a memcpy of the output size. Decode time over these is the ratio
// bench/results.md reports.
void BM_RooflineEigenProduct(benchmark::State& state) {
  OpenFile file = Open(state);
  if (!file.decoder) return;
  const mpca_info& info = file.info;
  // A part-based file's work is sum over parts of 3 n_p k_p; a single
  // product with K = total work / 3N has the same multiply-adds.
  uint64_t work = 0;
  for (uint32_t p = 0; p < info.part_count; ++p) {
    mpca_part_info part;
    mpca_decoder_part(file.decoder.get(), p, &part);
    work += uint64_t(part.vertex_count) * 3 * part.component_count;
  }
  const Eigen::Index rows = Eigen::Index(info.vertex_count) * 3;
  const Eigen::Index k = std::max<Eigen::Index>(1, Eigen::Index(work / uint64_t(rows)));
  Eigen::MatrixXf bases = Eigen::MatrixXf::Random(rows, k);
  Eigen::VectorXf mean = Eigen::VectorXf::Random(rows), c = Eigen::VectorXf::Random(k), out(rows);
  for (auto _ : state) {
    out.noalias() = mean + bases * c;
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["K"] = double(k);
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(rows * 4));
}
BENCHMARK(BM_RooflineEigenProduct);

// The machine's limits, measured here (speed_table.py divides): read
// bandwidth over a working set as large as one frame's tables (so from the
// same cache level as a decode that plays the clip), bandwidth to memory
// for writes of a whole decoded sequence's size, and the multiply-add rate
// of portable code the compiler vectorizes (64 independent accumulators).
void BM_RooflineReadFrameSet(benchmark::State& state) {
  OpenFile file = Open(state);
  if (!file.decoder) return;
  const size_t floats = size_t(WorkOf(file).bytes / 4);
  std::vector<float> data(floats, 1.0f);
  float acc[16] = {};
  for (auto _ : state) {
    for (size_t i = 0; i + 16 <= floats; i += 16)
      for (int j = 0; j < 16; ++j) acc[j] += data[i + size_t(j)];
    benchmark::DoNotOptimize(acc);
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(floats * 4));
}
BENCHMARK(BM_RooflineReadFrameSet);

void BM_RooflineWriteSequence(benchmark::State& state) {
  OpenFile file = Open(state);
  if (!file.decoder) return;
  const size_t floats = size_t(file.info.vertex_count) * 3 * file.info.frame_count;
  std::vector<float> out(floats);
  float value = 0;
  for (auto _ : state) {
    value += 1.0f;
    for (size_t i = 0; i < floats; ++i) out[i] = value;
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(floats * 4));
}
BENCHMARK(BM_RooflineWriteSequence)->Unit(benchmark::kMillisecond);

void BM_RooflineMultiplyAdd(benchmark::State& state) {
  constexpr int kLanes = 64, kSteps = 1024;  // 16 SSE vectors: enough chains to hide latency
  float acc[kLanes], x[kLanes];
  for (int j = 0; j < kLanes; ++j) acc[j] = 0.0f, x[j] = 1.0f + 1e-7f * float(j);
  for (auto _ : state) {
    for (int step = 0; step < kSteps; ++step)
      for (int j = 0; j < kLanes; ++j) acc[j] = acc[j] * 0.999f + x[j];
    benchmark::DoNotOptimize(acc);
  }
  state.counters["madds/s"] = benchmark::Counter(double(kLanes) * kSteps * double(state.iterations()),
                                                 benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RooflineMultiplyAdd);

void BM_RooflineMemcpy(benchmark::State& state) {
  OpenFile file = Open(state);
  if (!file.decoder) return;
  const size_t bytes = size_t(file.info.vertex_count) * 12;
  std::vector<char> from(bytes, 1), to(bytes);
  for (auto _ : state) {
    std::memcpy(to.data(), from.data(), bytes);
    benchmark::DoNotOptimize(to.data());
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(bytes));
}
BENCHMARK(BM_RooflineMemcpy);

// Arg 0: the default file; 1: the same input without mesh prediction and rANS.
void BM_DecoderCreate(benchmark::State& state) {
  const std::vector<uint8_t>& file = state.range(0) == 0 ? Encoded() : EncodedWithoutCodingTools();
  mpca_decoder* d = nullptr;
  if (mpca_decoder_create(file.data(), file.size(), nullptr, nullptr, &d) != MPCA_OK) {
    state.SkipWithError("the file does not open");
    return;
  }
  mpca_info info{};
  mpca_decoder_info(d, &info);
  mpca_decoder_destroy(d);
  for (auto _ : state) {
    mpca_decoder_create(file.data(), file.size(), nullptr, nullptr, &d);
    mpca_decoder_destroy(d);
  }
  state.counters["version"] = info.version_major;
  state.counters["bytes"] = double(file.size());
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(file.size()));
}
BENCHMARK(BM_DecoderCreate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Encode time of every corpus entry with each method, registered at start
// from manifest.json (none without the corpus). Filter with
// --benchmark_filter=BM_EncodeEntry.
void RegisterCorpusEncodes() {
  std::ifstream in(std::string(MPCA_SHARED_CORPUS) + "/manifest.json");
  if (!in) return;
  const nlohmann::json manifest = nlohmann::json::parse(in);
  for (const auto& entry : manifest["entries"]) {
    const std::string name = entry["name"];
    for (mpca::Method method : {mpca::Method::kPca, mpca::Method::kMotion}) {
      const std::string label = std::string("BM_EncodeEntry/") + name + (method == mpca::Method::kPca ? "/pca" : "/motion");
      benchmark::RegisterBenchmark(label.c_str(), [name, method](benchmark::State& state) {
        const mpca::Animation a =
            mpca::io::ReadAnimation(std::string(MPCA_SHARED_CORPUS) + "/" + name + "/" + name + ".pc2", {});
        mpca::EncodeOptions o;
        o.method = method;
        size_t bytes = 0;
        for (auto _ : state) bytes = mpca::Encode(a, o).bytes.size();
        state.counters["bytes"] = double(bytes);
      })->Unit(benchmark::kMillisecond)->Iterations(1);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  RegisterCorpusEncodes();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
