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
#include "codec/enc_stream.h"
#include "codec/enc_topology.h"
#include "codec/encoder.h"
#include "format/format_shared.h"

namespace mpca {
namespace {

using enc::QuantizedArray;

// Shares of the budget given to tables quantized before the PCA is known.
constexpr double kAlignShare = 0.02;
constexpr double kMeanShare = 0.02;
// Aim slightly under the target so one refinement round usually suffices.
constexpr double kAim = 0.95;
constexpr int kMaxAttempts = 8;

float Dequantize(int32_t q, float step) { return float(q) * step; }  // exactly as the decoder

struct Prepared {
  Eigen::MatrixXd y;           // aligned, mean-removed frames, 3N x M
  QuantizedArray alignment, mean;
  double amplification = 1;    // mean squared gain of the decoder's linear maps
};

Prepared Prepare(const Animation& a, bool aligned, double budget) {
  const uint32_t n = a.vertex_count, m = a.frame_count;
  Prepared p;
  p.y.resize(Eigen::Index(3) * n, m);
  if (aligned) {
    std::vector<enc::AffineMap> maps = enc::FitAlignment(a);
    // Weights of each column of [L | t]: the energy of the coordinate it
    // multiplies (aligned frame 0, which is centred), and N for t.
    double w[4] = {0, 0, 0, double(n)};
    std::vector<double> aligned0(size_t(3) * n);
    enc::AffineMap inv0;
    if (!enc::InvertMap(maps[0], &inv0)) inv0 = enc::IdentityMap();
    enc::ApplyMap(inv0, a.Frame(0), n, aligned0.data());
    for (uint32_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) w[c] += aligned0[3 * i + uint32_t(c)] * aligned0[3 * i + uint32_t(c)];
    const double floor = 1e-12 * (w[0] + w[1] + w[2]) + 1e-30;
    p.alignment.runs = format::kAlignEntries;
    p.alignment.run_length = m;
    p.alignment.steps.resize(format::kAlignEntries);
    p.alignment.values.resize(size_t(format::kAlignEntries) * m);
    const double per_entry = kAlignShare * budget / format::kAlignEntries;
    // L's entries are O(1): a step over 1e-4 could make a planar frame's map
    // singular after quantization, whatever the budget says.
    for (int e = 0; e < format::kAlignEntries; ++e) {
      double step = std::sqrt(12 * per_entry / (m * std::max(w[e % 4], floor)));
      p.alignment.steps[size_t(e)] = float(e % 4 == 3 ? step : std::min(step, 1e-4));
    }
    double gain = 0;
    std::vector<double> frame(size_t(3) * n);
    for (uint32_t f = 0; f < m; ++f) {
      enc::AffineMap dq;
      for (int e = 0; e < format::kAlignEntries; ++e) {
        float step = p.alignment.steps[size_t(e)];
        int32_t q = enc::QuantizeValue(maps[f][size_t(e)], step);
        p.alignment.values[size_t(e) * m + f] = q;
        dq[size_t(e)] = Dequantize(q, step);
      }
      enc::AffineMap inverse;
      if (!enc::InvertMap(dq, &inverse)) throw Error(a.source + ": alignment of frame " + std::to_string(f) + " is singular");
      enc::ApplyMap(inverse, a.Frame(f), n, frame.data());
      p.y.col(f) = Eigen::Map<Eigen::VectorXd>(frame.data(), Eigen::Index(frame.size()));
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) gain += dq[size_t(4 * r + c)] * dq[size_t(4 * r + c)];
    }
    p.amplification = std::max(1.0, gain / (3.0 * m));
  } else {
    for (uint32_t f = 0; f < m; ++f)
      p.y.col(f) = Eigen::Map<const Eigen::VectorXf>(a.Frame(f), Eigen::Index(3) * n).cast<double>();
  }
  // Mean: quantized first, so the PCA models what the decoder will add to it.
  Eigen::VectorXd mean = p.y.rowwise().mean();
  const float step = float(std::sqrt(12 * kMeanShare * budget / (double(m) * 3 * n)));
  p.mean.runs = 3;
  p.mean.run_length = n;
  p.mean.steps.assign(3, step);
  p.mean.values.resize(size_t(3) * n);
  Eigen::VectorXd mean_q(mean.size());
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t c = 0; c < 3; ++c) {
      int32_t q = enc::QuantizeValue(mean(3 * i + c), step);
      p.mean.values[size_t(c) * n + i] = q;
      mean_q(3 * i + c) = Dequantize(q, step);
    }
  p.y.colwise() -= mean_q;
  return p;
}

// Bases in the stream's planar layout, component j with step `delta / sigma_j`
// so that each component adds the same distortion per unit step.
QuantizedArray QuantizeBases(const Eigen::MatrixXd& u, const enc::GramPca& pca, int k, double delta,
                             Eigen::MatrixXd* dequantized) {
  const uint32_t n = uint32_t(u.rows() / 3);
  QuantizedArray q;
  q.runs = uint32_t(3 * k);
  q.run_length = n;
  q.values.resize(size_t(q.runs) * n);
  if (dequantized) dequantized->resize(u.rows(), k);
  for (int j = 0; j < k; ++j) {
    const float step = float(delta / std::sqrt(pca.energy(j)));
    for (uint32_t c = 0; c < 3; ++c) {
      q.steps.push_back(step);
      for (uint32_t i = 0; i < n; ++i) {
        int32_t v = enc::QuantizeValue(u(3 * i + c, j), step);
        q.values[(size_t(3) * j + c) * n + i] = v;
        if (dequantized) (*dequantized)(3 * i + c, j) = Dequantize(v, step);
      }
    }
  }
  return q;
}

QuantizedArray QuantizeCoefficients(const Eigen::MatrixXd& c, double delta) {
  QuantizedArray q;
  q.runs = uint32_t(c.rows());
  q.run_length = uint32_t(c.cols());
  q.steps.assign(q.runs, float(delta));
  q.values.resize(size_t(c.size()));
  for (Eigen::Index j = 0; j < c.rows(); ++j)
    for (Eigen::Index f = 0; f < c.cols(); ++f)
      q.values[size_t(j) * q.run_length + size_t(f)] = enc::QuantizeValue(c(j, f), q.steps[size_t(j)]);
  return q;
}

// Step that spends what truncation leaves of the budget on quantization:
// 3NK basis entries and MK coefficients, each adding delta^2 / 12.
double StepFor(double budget, double residual, int k, uint32_t n, uint32_t m) {
  const double entries = double(k) * (3.0 * n + m);
  if (k == 0 || budget <= residual) return 0;
  return std::sqrt(12 * (budget - residual) / entries);
}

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

EncodeResult Encode(const Animation& a, const EncodeOptions& o) {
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
  if (!o.source_name.empty()) contents.metadata.push_back({"source", o.source_name});
  contents.metadata.push_back({"encoder", "mpca 0.1.0"});
  char target_text[32];
  std::snprintf(target_text, sizeof target_text, "%g", o.target_error);
  contents.metadata.push_back({"target_kg_percent", target_text});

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
    // Normal equations: the quantized bases stay nearly orthonormal, so the
    // K x K system is well conditioned and far cheaper than a QR of 3N x K.
    Eigen::MatrixXd coeff = k ? Eigen::MatrixXd((uq.transpose() * uq).ldlt().solve(uq.transpose() * p.y))
                              : Eigen::MatrixXd(0, m);
    part.coefficients = QuantizeCoefficients(coeff, delta);
    last = EncodeResult();
    last.bytes = enc::WriteStream(contents);
    last.components = uint32_t(k);
    last.aligned = aligned;
    last.attempts = attempt;
    last.topology_bytes = topology.payload.size();
    last.topology_coder = topology.coder;
    Animation decoded = DecodeAnimation(last.bytes, "encoder self-check");
    last.error = MeasureError(a, decoded.positions.data());
    last.target_met = last.error.kg_percent <= o.target_error;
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
