#include "codec/enc/enc_allocation.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include "codec/enc/enc_int_stream.h"
#include "codec/enc/enc_parallel.h"

namespace mpca::enc {
namespace {

// Estimated bits of component j of a part at step delta: its basis (three
// planar runs, step delta / sigma_j) and its coefficient run (step delta).
double ComponentBits(const PartCandidate& p, int j, uint32_t frames, double delta) {
  const double sigma = std::sqrt(p.pca->energy(j));
  // Per thread, reused: the allocation estimates components by the ten
  // thousand (chickenCrossing's default encode: 32 000), each into fresh
  // arrays before.
  thread_local QuantizedArray basis, coefficient;
  basis.runs = 3;
  basis.run_length = p.vertex_count;
  basis.steps.assign(3, float(delta / sigma));
  basis.values.resize(size_t(3) * p.vertex_count);
  for (uint32_t i = 0; i < p.vertex_count; ++i)
    for (uint32_t c = 0; c < 3; ++c)
      basis.values[size_t(c) * p.vertex_count + i] = QuantizeValue((*p.bases)(3 * i + c, j), basis.steps[0]);
  coefficient.runs = 1;
  coefficient.run_length = frames;
  coefficient.steps = {float(delta)};
  coefficient.values.resize(frames);
  for (uint32_t f = 0; f < frames; ++f)
    coefficient.values[f] = QuantizeValue(sigma * p.pca->time(f, j), delta);
  return EstimateBits(basis) + EstimateBits(coefficient);
}

}  // namespace

Allocation AllocateAtStep(const std::vector<PartCandidate>& parts, uint32_t frames, double budget, double delta) {
  Allocation a;
  a.delta = delta;
  a.k.assign(parts.size(), 0);
  for (const auto& p : parts) {
    a.distortion += p.amplification * p.pca->Residual(0);
    if (p.fixed_step > 0) {
      a.distortion += p.fixed_values * delta * delta / 12;
      a.bits += std::max(0.0, p.fixed_bits + p.fixed_values * std::log2(p.fixed_step / delta));
    } else {
      a.distortion += p.fixed_distortion;
      a.bits += p.fixed_bits;
    }
  }
  struct Next {
    double ratio, gain, bits;
    size_t part;
    bool operator<(const Next& o) const { return ratio < o.ratio; }
  };
  auto next_of = [&](size_t p) -> Next {
    const PartCandidate& c = parts[p];
    const int j = a.k[p];
    const double noise = double(3 * c.vertex_count + frames) * delta * delta / 12;
    const double gain = c.amplification * (c.pca->energy(j) - noise);
    const double bits = std::max(1.0, ComponentBits(c, j, frames, delta));
    return {gain / bits, gain, bits, p};
  };
  std::priority_queue<Next> queue;
  for (size_t p = 0; p < parts.size(); ++p)
    if (parts[p].kmax > 0) queue.push(next_of(p));
  while (a.distortion > budget && !queue.empty()) {
    Next best = queue.top();
    queue.pop();
    if (best.gain <= 0) break;  // adding anything now only adds noise
    a.distortion -= best.gain;
    a.bits += best.bits;
    if (++a.k[best.part] < parts[best.part].kmax) queue.push(next_of(best.part));
  }
  a.feasible = a.distortion <= budget;
  return a;
}

Allocation AllocateComponents(const std::vector<PartCandidate>& parts, uint32_t frames, double budget, int threads) {
  // The largest useful step spends the whole budget on one component's
  // noise per part; smaller steps trade noise for rate.
  double entries = 0;
  for (const auto& p : parts) entries += 3.0 * p.vertex_count + frames;
  constexpr int kSteps = 14;
  double deltas[kSteps + 1];
  deltas[0] = std::sqrt(12 * budget / entries);
  for (int step = 1; step <= kSteps; ++step) deltas[step] = deltas[step - 1] / 1.35;
  // The steps are independent: side by side, then taken in order (the
  // same choice for any thread count).
  std::vector<Allocation> at(kSteps);
  ParallelFor(kSteps, threads, [&](size_t step) { at[step] = AllocateAtStep(parts, frames, budget, deltas[step]); });
  Allocation best;
  best.bits = INFINITY;
  for (const Allocation& a : at)
    if (a.feasible && a.bits < best.bits) best = a;
  const double delta = deltas[kSteps];
  if (!best.feasible) {
    // Not reachable by estimate: keep every component at the finest step.
    best = AllocateAtStep(parts, frames, 0, delta);
  }
  return best;
}

}  // namespace mpca::enc
