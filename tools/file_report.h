// mpca-info's report on a file, as JSON and as text.
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace mpca::tools {

// Walks and decodes `bytes` (any content); throws mpca::Error when they
// are not an mpca file at all. A file that is mpca but does not decode is
// described with "valid": false and the decoder's status.
nlohmann::json DescribeFile(const std::vector<uint8_t>& bytes, const std::string& name);
std::string FormatDescription(const nlohmann::json& description);

}  // namespace mpca::tools
