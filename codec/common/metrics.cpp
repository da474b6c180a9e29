#include "codec/common/metrics.h"

#include <algorithm>
#include <cmath>

namespace mpca {
namespace {
// Sum of squared distances to each frame's centroid.
double SpatialSpread(const Animation& a) {
  double total = 0;
  for (uint32_t f = 0; f < a.frame_count; ++f) {
    const float* p = a.Frame(f);
    double c[3] = {0, 0, 0};
    for (uint32_t i = 0; i < a.vertex_count; ++i)
      for (int k = 0; k < 3; ++k) c[k] += p[3 * i + uint32_t(k)];
    for (double& v : c) v /= a.vertex_count;
    for (uint32_t i = 0; i < a.vertex_count; ++i)
      for (int k = 0; k < 3; ++k) {
        double d = p[3 * i + uint32_t(k)] - c[k];
        total += d * d;
      }
  }
  return total;
}

// Sum of squared distances to the whole sequence's centroid.
double SequenceSpread(const Animation& a) {
  double all[3] = {0, 0, 0}, total = 0;
  for (size_t i = 0; i < a.positions.size(); ++i) all[i % 3] += a.positions[i];
  const double points = double(a.vertex_count) * a.frame_count;
  for (double& v : all) v = points > 0 ? v / points : 0;
  for (size_t i = 0; i < a.positions.size(); ++i) {
    const double d = a.positions[i] - all[i % 3];
    total += d * d;
  }
  return total;
}
}  // namespace

// ||A - E(A)||^2 with E(A) each frame's centroid. Where that is zero (one
// vertex, or all vertices at one point in every frame) the spread about the
// whole sequence's centroid stands in, so the error stays relative to the
// motion; it is zero only for a single point that never moves.
double KgDenominator(const Animation& a) {
  const double spatial = SpatialSpread(a);
  return spatial > 0 ? spatial : SequenceSpread(a);
}

double BoundingDiagonal(const Animation& a) {
  // Per point, not per float with i % 3: the encoder's self-check measures
  // every attempt, and the modulo made this a tenth of that. Minima and
  // maxima do not depend on the order, so the bounds are the same.
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  const float* p = a.positions.data();
  for (size_t i = 0, points = a.positions.size() / 3; i < points; ++i, p += 3)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], double(p[k]));
      hi[k] = std::max(hi[k], double(p[k]));
    }
  return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                   (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

ErrorReport MeasureError(const Animation& a, const float* decoded) {
  ErrorReport r;
  double sum = 0, max2 = 0;
  const size_t points = size_t(a.vertex_count) * a.frame_count;
  for (size_t v = 0; v < points; ++v) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
      double x = a.positions[3 * v + size_t(k)];
      double d = x - decoded[3 * v + size_t(k)];
      d2 += d * d;
    }
    sum += d2;
    max2 = std::max(max2, d2);
  }
  r.bbox_diagonal = BoundingDiagonal(a);
  r.max_error = std::sqrt(max2);
  r.max_error_ratio = r.bbox_diagonal > 0 ? r.max_error / r.bbox_diagonal : (r.max_error > 0 ? INFINITY : 0);
  r.rms_error = points ? std::sqrt(sum / double(points)) : 0;
  const double denominator = KgDenominator(a);
  r.kg_percent = denominator > 0 ? 100.0 * std::sqrt(sum / denominator) : (sum > 0 ? INFINITY : 0);
  return r;
}

double Bpvf(size_t bytes, uint32_t n, uint32_t m) {
  return n && m ? 8.0 * double(bytes) / (double(n) * double(m)) : 0;
}

}  // namespace mpca
