// Writes the mpca container: signature, version, then framed chunks.
#pragma once
#include <cstdint>
#include <vector>

namespace mpca::format {

class ContainerWriter {
 public:
  explicit ContainerWriter(uint16_t major, uint16_t minor);
  void AddChunk(uint32_t type, bool critical, const std::vector<uint8_t>& payload);
  // Appends the end chunk and returns the file.
  std::vector<uint8_t> Finish();

 private:
  std::vector<uint8_t> bytes_;
};

}  // namespace mpca::format
