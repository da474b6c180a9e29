#include "codec/enc/enc_self_check.h"

#include "codec/enc/decode_animation.h"
#include "mpca/mpca.h"

namespace mpca {

Animation SelfCheck(const Animation& original, double target_error, EncodeResult* result) {
  Animation decoded = DecodeAnimation(result->bytes, "encoder self-check");
  result->error = MeasureError(original, decoded.positions.data());
  result->target_met = result->error.kg_percent <= target_error;
  return decoded;
}

bool FileOpens(const std::vector<uint8_t>& bytes) {
  mpca_decoder* d = nullptr;
  const mpca_status s = mpca_decoder_create(bytes.data(), bytes.size(), nullptr, nullptr, &d);
  mpca_decoder_destroy(d);
  return s == MPCA_OK;
}

}  // namespace mpca
