// Whole-file decode into an Animation, through the public C API (so tools
// and tests exercise exactly what an embedding application calls).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "codec/animation.h"

namespace mpca {

// Throws Error("<name>: <status>") on any decoder status other than OK.
Animation DecodeAnimation(const std::vector<uint8_t>& bytes, const std::string& name);

}  // namespace mpca
