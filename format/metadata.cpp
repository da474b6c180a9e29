#include "format/metadata.h"

#include "format/byte_reader.h"

namespace mpca::format {

bool ParseMetadata(const uint8_t* payload, uint32_t size,
                   std::vector<std::pair<std::string, std::string>>* entries) {
  ByteReader in(payload, size);
  while (in.remaining() > 0) {
    uint16_t key_size = in.U16();
    const uint8_t* key = in.Take(key_size);
    uint32_t value_size = in.U32();
    const uint8_t* value = in.Take(value_size);
    if (!in.ok()) return false;
    entries->emplace_back(std::string(reinterpret_cast<const char*>(key), key_size),
                          std::string(reinterpret_cast<const char*>(value), value_size));
  }
  return true;
}

}  // namespace mpca::format
