// Similarity maps (rotation, uniform scale, translation) in the stream's
// seven parameters, and their 3x4 matrix. Shared by the decoder, which
// expands stored parameters, and the encoder, which must invert exactly the
// matrix the decoder will use.
#pragma once
#include <cmath>

namespace mpca {

inline constexpr int kSimilarityEntries = 7;  // rx ry rz (rotation vector), tx ty tz, ln(scale)

// map = exp(q[6]) * Rot(q[0..2]) | q[3..5], row-major 3x4, computed in
// double by Rodrigues' formula (spec/mpca_format.md, section 4.9) and
// rounded to float.
inline void SimilarityToMatrix(const double q[kSimilarityEntries], float out[12]) {
  const double rx = q[0], ry = q[1], rz = q[2];
  const double theta2 = rx * rx + ry * ry + rz * rz;
  double a, b;  // sin(theta) / theta, (1 - cos(theta)) / theta^2
  if (theta2 < 1e-12) {
    a = 1 - theta2 / 6;
    b = 0.5 - theta2 / 24;
  } else {
    const double theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (1 - std::cos(theta)) / theta2;
  }
  // R = I + a K + b K^2 with K the cross-product matrix of r.
  const double k[3][3] = {{0, -rz, ry}, {rz, 0, -rx}, {-ry, rx, 0}};
  const double s = std::exp(q[6]);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      double k2 = 0;
      for (int j = 0; j < 3; ++j) k2 += k[r][j] * k[j][c];
      out[4 * r + c] = float(s * ((r == c ? 1.0 : 0.0) + a * k[r][c] + b * k2));
    }
    out[4 * r + 3] = float(q[3 + r]);
  }
}

}  // namespace mpca
