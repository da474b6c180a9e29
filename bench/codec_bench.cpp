// Encode and decode speed. Run from a Release build:
//   build/bench/mpca_bench --benchmark_counters_tabular=true
// Uses ../shared/corpus/chickenCrossing when present (the reference
// case), else the generated creature. Figures go to bench/results.md.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "codec/enc_mesh_graph.h"
#include "codec/enc_segment.h"
#include "codec/encoder.h"
#include "corpus/generator.h"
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

const std::vector<uint8_t>& Encoded() {
  static const std::vector<uint8_t> bytes = mpca::Encode(Input(), {}).bytes;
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
    mpca::enc::MeshGraph g = mpca::enc::BuildMeshGraph(a, 1e-5 * mpca::enc::BoundingDiagonal(a));
    parts = mpca::enc::Segment(a, g, {}, 3).part_count;
  }
  state.counters["parts"] = double(parts);
}
BENCHMARK(BM_MotionAnalysis)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_EncodeMotion(benchmark::State& state) {
  mpca::EncodeOptions o;
  o.target_error = double(state.range(0)) / 100.0;
  size_t bytes = 0;
  for (auto _ : state) bytes = mpca::EncodeMotion(Input(), o).bytes.size();
  state.counters["bytes"] = double(bytes);
}
BENCHMARK(BM_EncodeMotion)->Arg(50)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_DecodeFrame(benchmark::State& state) {
  mpca_decoder* d = nullptr;
  if (mpca_decoder_create(Encoded().data(), Encoded().size(), nullptr, nullptr, &d) != MPCA_OK) {
    state.SkipWithError("decoder_create failed");
    return;
  }
  mpca_info info;
  mpca_decoder_info(d, &info);
  std::vector<float> out(size_t(info.vertex_count) * 3);
  uint32_t frame = 0;
  for (auto _ : state) {
    mpca_decoder_decode_frame(d, frame, out.data(), 12, out.size() * 4);
    benchmark::DoNotOptimize(out.data());
    frame = (frame + 1) % info.frame_count;
  }
  state.counters["K"] = info.component_count;
  state.counters["vertices/s"] = benchmark::Counter(double(info.vertex_count) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(out.size() * 4));
  mpca_decoder_destroy(d);
}
BENCHMARK(BM_DecodeFrame);

void BM_DecoderCreate(benchmark::State& state) {
  for (auto _ : state) {
    mpca_decoder* d = nullptr;
    mpca_decoder_create(Encoded().data(), Encoded().size(), nullptr, nullptr, &d);
    mpca_decoder_destroy(d);
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(Encoded().size()));
}
BENCHMARK(BM_DecoderCreate)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
