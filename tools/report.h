// The encoder's summary, as text for people and as one JSON object.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "codec/enc/encoder.h"

namespace mpca::tools {

struct EncodeSummary {
  std::string input, output;
  uint32_t vertices = 0, frames = 0, triangles = 0;
  double target_error = 0;
  double seconds = 0;
  EncodeResult result;
};

nlohmann::json ToJson(const EncodeSummary& s);
std::string ToText(const EncodeSummary& s);

}  // namespace mpca::tools
