#include "codec/enc/enc_quantize.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "codec/enc/enc_align.h"
#include "codec/enc/enc_memory.h"
#include "codec/enc/enc_parallel.h"
#include "codec/common/similarity_map.h"
#include "format/format_shared.h"

namespace mpca::enc {
namespace {
double Determinant(const AffineMap& m) {
  return m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
         m[2] * (m[4] * m[9] - m[5] * m[8]);
}
// Similarity maps: rotation vector, translation and ln scale per frame.
// An error d in a rotation component or in ln scale moves each point by
// about d |x|, so those steps use W = sum |x|^2 (2/3 of it for rotations,
// averaged over axes); translations use W = n.
void PrepareSimilarity(const Animation& a, double budget, double noise_step, Prepared* p) {
  const uint32_t n = a.vertex_count, m = a.frame_count;
  std::vector<SimilarityParams> params = FitSimilarity(a);
  double spread = 0;
  const float* ref = a.Frame(0);
  Eigen::Vector3d c0 = Eigen::Vector3d::Zero();
  for (uint32_t i = 0; i < n; ++i) c0 += Eigen::Vector3d(ref[3 * i], ref[3 * i + 1], ref[3 * i + 2]);
  c0 /= double(n);
  for (uint32_t i = 0; i < n; ++i) spread += (Eigen::Vector3d(ref[3 * i], ref[3 * i + 1], ref[3 * i + 2]) - c0).squaredNorm();
  spread = std::max(spread, std::numeric_limits<double>::min());
  const double weight[kSimilarityEntries] = {2 * spread / 3, 2 * spread / 3, 2 * spread / 3, double(n), double(n),
                                             double(n), spread};
  p->alignment.runs = kSimilarityEntries;
  p->alignment.run_length = m;
  p->alignment.steps.resize(kSimilarityEntries);
  p->alignment.values.resize(size_t(kSimilarityEntries) * m);
  const double per_entry = kAlignShare * budget / kSimilarityEntries;
  for (int e = 0; e < kSimilarityEntries; ++e)
    p->alignment.steps[size_t(e)] = float(noise_step > 0 ? noise_step / std::sqrt(weight[e])
                                                         : std::sqrt(12 * per_entry / (m * weight[e])));
  double gain = 0;
  std::vector<double> frame(size_t(3) * n);
  for (uint32_t f = 0; f < m; ++f) {
    double q[kSimilarityEntries];
    for (int e = 0; e < kSimilarityEntries; ++e) {
      const float step = p->alignment.steps[size_t(e)];
      const int32_t v = QuantizeValue(params[f][size_t(e)], step);
      p->alignment.values[size_t(e) * m + f] = v;
      q[e] = Dequantize(v, step);
    }
    float matrix[12];
    SimilarityToMatrix(q, matrix);  // exactly the decoder's map
    AffineMap map, inverse;
    for (int e = 0; e < 12; ++e) map[size_t(e)] = matrix[e];
    if (!InvertMap(map, &inverse)) throw Error(a.source + ": similarity map of frame " + std::to_string(f) + " is singular");
    ApplyMap(inverse, a.Frame(f), n, frame.data());
    p->y.col(f) = Eigen::Map<Eigen::VectorXd>(frame.data(), Eigen::Index(frame.size()));
    gain += 3 * std::exp(2 * q[6]);
  }
  p->amplification = std::max(1.0, gain / (3.0 * m));
}

}  // namespace

Prepared Prepare(const Animation& a, bool aligned, double budget, bool remove_mean, double noise_step,
                 bool similarity, int threads) {
  const uint32_t n = a.vertex_count, m = a.frame_count;
  Prepared p;
  p.y.resize(Eigen::Index(3) * n, m);
  AdviseHugePagesFor(p.y);
  if (aligned && similarity) {
    PrepareSimilarity(a, budget, noise_step, &p);
  } else if (aligned) {
    std::vector<AffineMap> maps = FitAlignment(a, threads);
    // Weights of each column of [L | t]: the energy of the coordinate it
    // multiplies (aligned frame 0, which is centred), and N for t.
    double w[4] = {0, 0, 0, double(n)};
    std::vector<double> aligned0(size_t(3) * n);
    AffineMap inv0;
    if (!InvertMap(maps[0], &inv0)) inv0 = IdentityMap();
    ApplyMap(inv0, a.Frame(0), n, aligned0.data());
    for (uint32_t i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) w[c] += aligned0[3 * i + uint32_t(c)] * aligned0[3 * i + uint32_t(c)];
    const double floor = 1e-12 * (w[0] + w[1] + w[2]) + std::numeric_limits<double>::min();
    p.alignment.runs = format::kAlignEntries;
    p.alignment.run_length = m;
    p.alignment.steps.resize(format::kAlignEntries);
    p.alignment.values.resize(size_t(format::kAlignEntries) * m);
    const double per_entry = kAlignShare * budget / format::kAlignEntries;
    // Steps from the budget, except that L's entries (which are O(1)) are
    // refined further wherever quantization would change a frame's volume
    // by over 10 %: a planar frame's map has almost no weight on one column
    // and would otherwise come out singular.
    std::vector<AffineMap> quantized(m);
    for (double cap = 1e-2;; cap *= 0.25) {
      for (int e = 0; e < format::kAlignEntries; ++e) {
        // Equal slope with the bases when their step is known: an entry's
        // error moves W points, so its step is noise_step / sqrt(W).
        double step = noise_step > 0 ? noise_step / std::sqrt(std::max(w[e % 4], floor))
                                     : std::sqrt(12 * per_entry / (m * std::max(w[e % 4], floor)));
        p.alignment.steps[size_t(e)] = float(e % 4 == 3 ? step : std::min(step, cap));
      }
      bool ok = true;
      for (uint32_t f = 0; f < m && ok; ++f) {
        for (int e = 0; e < format::kAlignEntries; ++e) {
          const float step = p.alignment.steps[size_t(e)];
          const int32_t q = QuantizeValue(maps[f][size_t(e)], step);
          p.alignment.values[size_t(e) * m + f] = q;
          quantized[f][size_t(e)] = Dequantize(q, step);
        }
        const double before = Determinant(maps[f]), after = Determinant(quantized[f]);
        ok = std::abs(after - before) <= 0.1 * std::abs(before);
      }
      if (ok || cap < 1e-7) break;
    }
    // Each frame writes only its own column (ApplyMap straight into it).
    std::vector<uint8_t> singular(m, 0);
    ParallelFor(m, threads, [&](size_t f) {
      AffineMap inverse;
      if (!InvertMap(quantized[f], &inverse)) {
        singular[f] = 1;
        return;
      }
      ApplyMap(inverse, a.Frame(uint32_t(f)), n, p.y.col(Eigen::Index(f)).data());
    });
    double gain = 0;
    for (uint32_t f = 0; f < m; ++f) {
      if (singular[f]) throw Error(a.source + ": alignment of frame " + std::to_string(f) + " is singular");
      const AffineMap& dq = quantized[f];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) gain += dq[size_t(4 * r + c)] * dq[size_t(4 * r + c)];
    }
    p.amplification = std::max(1.0, gain / (3.0 * m));
  } else {
    ParallelFor(m, threads, [&](size_t f) {
      p.y.col(Eigen::Index(f)) = Eigen::Map<const Eigen::VectorXf>(a.Frame(uint32_t(f)), Eigen::Index(3) * n).cast<double>();
    });
  }
  if (remove_mean) p.mean = RemoveMean(p.y, budget, noise_step);
  return p;
}

Eigen::VectorXd QuantizedRowMeans(const Eigen::MatrixXd& y, double budget, double noise_step, QuantizedArray* out) {
  // Quantized first, so the PCA models what the decoder will add to it.
  const uint32_t n = uint32_t(y.rows() / 3), m = uint32_t(y.cols());
  Eigen::VectorXd mean = y.rowwise().mean();
  // The mean is added to all M frames: equal slope gives noise_step / sqrt(M).
  const float step = float(noise_step > 0 ? noise_step / std::sqrt(double(m))
                                          : std::sqrt(12 * kMeanShare * budget / (double(m) * 3 * n)));
  QuantizedArray q;
  q.runs = 3;
  q.run_length = n;
  q.steps.assign(3, step);
  q.values.resize(size_t(3) * n);
  Eigen::VectorXd mean_q(mean.size());
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t c = 0; c < 3; ++c) {
      int32_t v = QuantizeValue(mean(3 * i + c), step);
      q.values[size_t(c) * n + i] = v;
      mean_q(3 * i + c) = Dequantize(v, step);
    }
  if (out) *out = std::move(q);
  return mean_q;
}

QuantizedArray RemoveMean(Eigen::MatrixXd& y, double budget, double noise_step) {
  QuantizedArray q;
  const Eigen::VectorXd mean_q = QuantizedRowMeans(y, budget, noise_step, &q);
  y.colwise() -= mean_q;
  return q;
}

QuantizedArray QuantizeBases(const Eigen::MatrixXd& u, const GramPca& pca, int k, double delta,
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
        int32_t v = QuantizeValue(u(3 * i + c, j), step);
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
      q.values[size_t(j) * q.run_length + size_t(f)] = QuantizeValue(c(j, f), q.steps[size_t(j)]);
  return q;
}

double StepFor(double budget, double residual, int k, uint32_t n, uint32_t m) {
  const double entries = double(k) * (3.0 * n + m);
  if (k == 0 || budget <= residual) return 0;
  return std::sqrt(12 * (budget - residual) / entries);
}

Eigen::MatrixXd FitCoefficients(const Eigen::MatrixXd& bases, const Eigen::MatrixXd& y) {
  // Normal equations: the quantized bases stay nearly orthonormal, so the
  // K x K system is well conditioned and far cheaper than a QR of 3N x K.
  if (bases.cols() == 0) return Eigen::MatrixXd(0, y.cols());
  return (bases.transpose() * bases).ldlt().solve(bases.transpose() * y);
}

}  // namespace mpca::enc
