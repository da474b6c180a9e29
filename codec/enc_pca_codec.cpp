// Single-pass PCA encoder (Alexa & Mueller 2000) with error-driven
// quantization. The derivation of every step size is in
// spec/quantization.md; in short, a total squared-error budget
// D = (target/100)^2 ||A - E(A)||^2 is shared by truncation and by uniform
// quantizers whose steps are set for equal distortion per bit.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "codec/decode_animation.h"
#include "codec/enc_align.h"
#include "codec/enc_pca.h"
#include "codec/enc_quantize.h"
#include "codec/enc_self_check.h"
#include "codec/enc_stream.h"
#include "codec/enc_topology.h"
#include "codec/encoder.h"
#include "format/format_shared.h"

namespace mpca {
namespace {

using namespace enc;

// Aim slightly under the target so one refinement round usually suffices.
constexpr double kAim = 0.95;
constexpr int kMaxAttempts = 8;

int ChooseComponents(const Eigen::MatrixXd& y, const enc::GramPca& pca, double budget, uint32_t n, uint32_t m) {
  const int rank = pca.rank;
  int lo = 0;
  while (lo < rank && pca.Residual(lo) > 0.9 * budget) ++lo;
  int hi = lo;
  while (hi < rank && pca.Residual(hi) > 0.25 * budget) ++hi;
  if (hi == lo || lo == 0) return lo;
  // Sample up to 8 K in [lo, hi] and keep the cheapest by estimated bits.
  Eigen::MatrixXd u = enc::SpatialBases(y, pca, hi);
  // Coefficients of the exact PCA: sigma_j v_j, no product with Y needed.
  Eigen::MatrixXd coeff = (pca.time.leftCols(hi) * pca.energy.head(hi).cwiseSqrt().asDiagonal()).transpose();
  int best_k = lo;
  double best_bits = INFINITY;
  const int samples = std::min(8, hi - lo + 1);
  for (int s = 0; s < samples; ++s) {
    int k = lo + int(std::lround(double(s) * (hi - lo) / std::max(1, samples - 1)));
    double delta = StepFor(budget, pca.Residual(k), k, n, m);
    double bits = enc::EstimateBits(QuantizeBases(u.leftCols(k), pca, k, delta, nullptr)) +
                  enc::EstimateBits(QuantizeCoefficients(coeff.topRows(k), delta));
    if (bits < best_bits) { best_bits = bits; best_k = k; }
  }
  return best_k;
}

}  // namespace

EncodeResult EncodePca(const Animation& a, const EncodeOptions& o) {
  Validate(a);
  if (!(o.target_error > 0 && o.target_error < 100)) throw Error("target error must be in (0, 100) percent");
  if (o.bases < 0) throw Error("--bases must be positive");
  auto say = [&](const std::string& s) { if (o.progress) o.progress(s); };
  const uint32_t n = a.vertex_count, m = a.frame_count;
  double denominator = KgDenominator(a);
  const double target_sq = (o.target_error / 100) * (o.target_error / 100);
  // A one-point "mesh" has no spatial spread: fall back to the bbox scale so
  // the budget is not zero.
  if (!(denominator > 0)) denominator = 1e-12 * n * m;
  const double budget = target_sq * denominator;

  say("coding connectivity (" + std::to_string(a.triangle_count()) + " triangles)");
  enc::TopologyChoice topology = enc::EncodeTopology(a.triangles, n);

  const bool aligned = o.align && m > 1;
  say(aligned ? "aligning frames" : "preparing frames");
  Prepared p = Prepare(a, aligned, budget);

  say("PCA of " + std::to_string(3 * size_t(n)) + " x " + std::to_string(m));
  enc::GramPca pca = enc::ComputeGramPca(p.y);
  // The PCA works in aligned space; errors there grow by the decoder's maps.
  const double pca_budget = kAim * budget * (1 - kAlignShare - kMeanShare) / p.amplification;
  if (!o.bases) say("choosing K among " + std::to_string(pca.rank) + " components");
  int k = o.bases ? std::min(o.bases, pca.rank) : ChooseComponents(p.y, pca, pca_budget, n, m);
  double delta = StepFor(pca_budget, pca.Residual(k), k, n, m);
  if (k > 0 && delta == 0) delta = StepFor(pca_budget + pca.Residual(k), pca.Residual(k), k, n, m);

  enc::StreamContents contents;
  contents.vertex_count = n;
  contents.frame_count = m;
  contents.triangle_count = uint32_t(a.triangle_count());
  contents.fps = float(a.fps);
  contents.aligned = aligned;
  contents.topology = topology.payload;
  contents.alignment = p.alignment;
  contents.parts.resize(1);
  enc::PartStream& part = contents.parts[0];
  part.mean = p.mean;
  // The search compares candidates at a fast zstd level; the error does not
  // depend on it, and only the chosen candidate is compressed at full level.
  contents.zstd_level = std::min(o.zstd_level, 3);
  contents.metadata = enc::EncoderMetadata(o.source_name, o.target_error);

  EncodeResult best, last;
  enc::StreamContents best_contents;
  Eigen::MatrixXd u;
  int u_k = -1;
  for (int attempt = 1; attempt <= kMaxAttempts; ++attempt) {
    say("quantizing K=" + std::to_string(k) + " (attempt " + std::to_string(attempt) + ")");
    if (u_k != k) { u = enc::SpatialBases(p.y, pca, k); u_k = k; }
    Eigen::MatrixXd uq;
    part.component_count = uint32_t(k);
    part.bases = QuantizeBases(u, pca, k, delta, &uq);
    // Closed loop: coefficients are fitted to the quantized bases, which
    // absorbs most of the bases' quantization error.
    Eigen::MatrixXd coeff = enc::FitCoefficients(uq, p.y);
    part.coefficients = QuantizeCoefficients(coeff, delta);
    last = EncodeResult();
    last.bytes = enc::WriteStream(contents);
    last.components = uint32_t(k);
    last.aligned = aligned;
    last.attempts = attempt;
    last.topology_bytes = topology.payload.size();
    last.topology_coder = topology.coder;
    SelfCheck(a, o.target_error, &last);
    if (last.target_met && (best.bytes.empty() || last.bytes.size() < best.bytes.size())) {
      best = last;
      best_contents = contents;
    }
    if (last.target_met && last.error.kg_percent >= 0.9 * o.target_error) break;
    // Model the measured error as truncation + q * delta^2 and solve for the
    // step that lands at kAim of the target; grow K when truncation alone
    // would use the budget.
    const double measured = (last.error.kg_percent / 100) * (last.error.kg_percent / 100) * denominator;
    const double truncation = pca.Residual(k) * p.amplification;
    const double room = kAim * budget - truncation;
    if (delta > 0 && measured > truncation && room > 0.1 * kAim * budget) {
      delta *= std::sqrt(room / (measured - truncation));
    } else if (!o.bases && k < pca.rank) {
      k = std::min(pca.rank, k + std::max(1, k / 8));
      delta = StepFor(pca_budget, pca.Residual(k), k, n, m);
    } else if (delta > 0) {
      delta *= 0.5;
    } else {
      break;  // K = rank and nothing quantized: nothing left to refine
    }
  }
  if (best.bytes.empty()) {
    best = last;
    best_contents = contents;
  }
  best.attempts = last.attempts;
  if (o.zstd_level != best_contents.zstd_level) {
    say("compressing at zstd level " + std::to_string(o.zstd_level));
    best_contents.zstd_level = o.zstd_level;
    best.bytes = enc::WriteStream(best_contents);
  }
  return best;
}

}  // namespace mpca
