// Joint choice of every part's component count k_p for the least rate at
// the target error (the seed paper's Eq. 8 cost, with measured rates): one
// quantization step delta is shared by all parts (equal slope), and
// components are added greedily by error removed per estimated bit.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "codec/enc/enc_pca.h"

namespace mpca::enc {

struct PartCandidate {
  uint32_t vertex_count = 0;
  const GramPca* pca = nullptr;
  const Eigen::MatrixXd* bases = nullptr;  // unit spatial bases, 3n x kmax
  int kmax = 0;
  double fixed_bits = 0;                   // mean, maps: paid whatever k is
  double amplification = 1;                // aligned-space error -> frame-space error
  double fixed_distortion = 0;             // frame-space error of mean and maps
  // With fixed_step > 0, the mean and maps are fixed_values values
  // quantized at equal slope with the bases at step fixed_step: an
  // allocation at step delta counts them as requantized at delta (their
  // error fixed_values delta^2 / 12, their bits fixed_bits plus
  // fixed_values log2(fixed_step / delta)), so that the step is chosen for
  // all the values it sets, not the bases and coefficients alone.
  double fixed_values = 0;
  double fixed_step = 0;
};

struct Allocation {
  std::vector<int> k;
  double delta = 0;
  double bits = 0;        // estimated, fixed bits included
  double distortion = 0;  // estimated squared error
  bool feasible = false;
};

// Best allocation over a range of steps; `budget` is the frame-space squared
// error the bases and coefficients may spend; each part's aligned-space
// error counts times its amplification.
// The steps are tried on up to `threads` threads (0: every core); the
// result does not depend on the count.
Allocation AllocateComponents(const std::vector<PartCandidate>& parts, uint32_t frames, double budget, int threads = 1);

// Greedy allocation at one step.
Allocation AllocateAtStep(const std::vector<PartCandidate>& parts, uint32_t frames, double budget, double delta);

}  // namespace mpca::enc
