// The encoder's self-check: decode what was written with the real decoder
// and measure it, so every reported error is the decoded truth.
#pragma once
#include "codec/enc/encoder.h"

namespace mpca {

// Decodes result->bytes, fills result->error and result->target_met, and
// returns the decoded animation.
Animation SelfCheck(const Animation& original, double target_error, EncodeResult* result);

// Whether the decoder opens `bytes` (every table decoded, no frame): for a
// rewrite of a self-checked file that changes no decoded value.
bool FileOpens(const std::vector<uint8_t>& bytes);

}  // namespace mpca
