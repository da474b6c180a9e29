// Whole-file decode into an Animation, through the public C API (so tools
// and tests exercise exactly what an embedding application calls).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "codec/common/animation.h"

namespace mpca {

// Decodes frames [first, first + count) (count 0: to the end) into an
// Animation whose frame 0 is file frame `first`. Throws Error("<name>:
// <status>") on any decoder status other than OK, or on a range outside the
// file.
Animation DecodeAnimation(const std::vector<uint8_t>& bytes, const std::string& name, uint32_t first = 0,
                          uint32_t count = 0);

}  // namespace mpca
