// Agreement between two partitions of the same vertices: adjusted Rand
// index (Hubert & Arabie 1985) and normalised mutual information
// (arithmetic-mean normalisation).
#pragma once
#include <cstdint>
#include <vector>

namespace mpca {

double AdjustedRandIndex(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b);
double NormalizedMutualInformation(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b);

}  // namespace mpca
