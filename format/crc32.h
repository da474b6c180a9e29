// CRC-32 (ISO-HDLC, as zlib and PNG): reflected polynomial 0xEDB88320,
// initial value and final xor 0xFFFFFFFF.
#pragma once
#include <cstddef>
#include <cstdint>

namespace mpca::format {
uint32_t Crc32(const uint8_t* data, size_t size, uint32_t crc = 0);
}
