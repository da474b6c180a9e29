// Quantization shared by the single-pass and the per-part encoders: the
// step sizes of spec/quantization.md applied to alignment maps, means,
// bases and coefficients, always rounding the way the decoder dequantizes.
#pragma once
#include <Eigen/Core>

#include "codec/common/animation.h"
#include "codec/enc/enc_int_stream.h"
#include "codec/enc/enc_pca.h"

namespace mpca::enc {

// Shares of the budget given to tables quantized before the PCA is known.
inline constexpr double kAlignShare = 0.02;
inline constexpr double kMeanShare = 0.02;

inline float Dequantize(int32_t q, float step) { return float(q) * step; }  // exactly as the decoder

struct Prepared {
  Eigen::MatrixXd y;           // aligned, mean-removed frames, 3N x M
  QuantizedArray alignment, mean;
  double amplification = 1;    // mean squared gain of the decoder's linear maps
};

// Aligns (when asked), quantizes the maps and (unless !remove_mean) the
// mean, and returns the data the PCA models. Steps come from fixed shares
// of `budget`, or, when noise_step > 0, from the equal-slope rule with the
// bases' step (spec/quantization.md).
// With `similarity`, the maps are rotations with uniform scale, stored as
// seven parameters per frame (bitstream 2.0 parts only).
// Affine maps are fitted and applied frame by frame on up to `threads`
// threads (0 = all cores); the result is the same for any count.
Prepared Prepare(const Animation& animation, bool aligned, double budget, bool remove_mean = true,
                 double noise_step = 0, bool similarity = false, int threads = 1);

// Quantizes the mean of y's columns (with a share of `budget`, or with
// noise_step / sqrt(M) when noise_step > 0) and subtracts the quantized
// mean from y.
QuantizedArray RemoveMean(Eigen::MatrixXd& y, double budget, double noise_step = 0);
// The dequantized row means RemoveMean would subtract from y (and, when
// `q` is given, the array it would return), y left as it is.
Eigen::VectorXd QuantizedRowMeans(const Eigen::MatrixXd& y, double budget, double noise_step, QuantizedArray* q);

// Bases in the stream's planar layout, component j with step delta / sigma_j
// so that each component adds the same distortion per unit step.
QuantizedArray QuantizeBases(const Eigen::MatrixXd& u, const GramPca& pca, int k, double delta,
                             Eigen::MatrixXd* dequantized);

QuantizedArray QuantizeCoefficients(const Eigen::MatrixXd& c, double delta);

// Coefficients of y on the quantized bases by least squares (closed loop:
// absorbs most of the bases' quantization error).
Eigen::MatrixXd FitCoefficients(const Eigen::MatrixXd& bases, const Eigen::MatrixXd& y);

// Step that spends what truncation leaves of the budget on quantization:
// k (3n + m) values, each adding delta^2 / 12.
double StepFor(double budget, double residual, int k, uint32_t n, uint32_t m);

}  // namespace mpca::enc
