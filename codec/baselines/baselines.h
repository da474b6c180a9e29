// Yardsticks that do not use PCA, for rate-distortion comparisons only
// (mpca-rd): what users of raw caches and quantized keyframes ship today.
// They are measured, not decoded by mpca's decoder.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "codec/animation.h"

namespace mpca::baselines {

struct BaselineResult {
  size_t bytes = 0;               // whole stream
  size_t connectivity_bytes = 0;  // part of bytes spent on faces
  Animation decoded;              // what a player would reconstruct
  double decode_seconds = 0;      // to reconstruct every frame
};

// float32 positions of every frame, zstd-compressed; faces as uint32 +
// zstd. Lossless.
BaselineResult Float32Zstd(const Animation& animation);

// Positions quantized to `bits` per component over the sequence's bounding
// box (as KHR_mesh_quantization does with 16), each frame coded as the
// difference from the previous one, zstd-compressed: a keyframe cache.
BaselineResult QuantizedDeltaFrames(const Animation& animation, int bits);

}  // namespace mpca::baselines
