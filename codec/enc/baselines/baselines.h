// Yardsticks that do not use PCA, for rate-distortion comparisons only
// (mpca-rd): what users of raw caches and quantized keyframes ship today.
// They are measured, not decoded by mpca's decoder.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "codec/common/animation.h"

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
// box, each frame coded as the difference from the previous one (a new
// I-frame, coded as is, every `iframe_interval` frames; 0 = only the
// first), zstd-compressed. With 16 bits and no interval this is a
// KHR_mesh_quantization-style morph cache; with an interval, an engine's
// geometry cache with random access at I-frames.
BaselineResult QuantizedDeltaFrames(const Animation& animation, int bits, uint32_t iframe_interval = 0);

// Every frame a Draco mesh (Edgebreaker, default speed) with `bits`-bit
// positions, as a Draco user ships a sequence today; connectivity is
// counted once (the size of the first frame's mesh with constant
// positions is taken off every later frame).
BaselineResult DracoPerFrame(const Animation& animation, int bits);

}  // namespace mpca::baselines
