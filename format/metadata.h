// META chunk: a list of (key, value) UTF-8 strings.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace mpca::format {

// Returns false (and the entries parsed so far) when the payload is malformed.
bool ParseMetadata(const uint8_t* payload, uint32_t size,
                   std::vector<std::pair<std::string, std::string>>* entries);

}  // namespace mpca::format
