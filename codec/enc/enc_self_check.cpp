#include "codec/enc/enc_self_check.h"

#include "codec/enc/decode_animation.h"

namespace mpca {

Animation SelfCheck(const Animation& original, double target_error, EncodeResult* result) {
  Animation decoded = DecodeAnimation(result->bytes, "encoder self-check");
  result->error = MeasureError(original, decoded.positions.data());
  result->target_met = result->error.kg_percent <= target_error;
  return decoded;
}

}  // namespace mpca
