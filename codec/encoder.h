// The encoder's public interface: an Animation in, an mpca file out, with
// the error measured on the encoder's own decoded output.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "codec/animation.h"
#include "codec/metrics.h"

namespace mpca {

struct EncodeOptions {
  // KG error target in percent. 0.5 % is the default: the middle of the
  // rate-distortion sweep, and below what is visible on a moving character.
  double target_error = 0.5;
  int bases = 0;            // 0 = choose K for the least rate at the target
  bool align = true;        // per-frame affine alignment to the first frame
  int zstd_level = 16;  // measured smaller than 19 on the corpus, and faster
  std::string source_name;  // written to metadata (a base name, not a path)
  std::function<void(const std::string&)> progress;  // stage messages, may be empty
};

struct EncodeResult {
  std::vector<uint8_t> bytes;
  uint32_t components = 0;
  bool aligned = false;
  bool target_met = false;
  int attempts = 0;           // encode-decode-measure rounds
  ErrorReport error;          // measured on the decoded file
  size_t topology_bytes = 0;
  uint8_t topology_coder = 0;
};

// Throws Error on invalid input (see Validate).
EncodeResult Encode(const Animation& animation, const EncodeOptions& options);

}  // namespace mpca
