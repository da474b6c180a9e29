#include "format/container_writer.h"

#include <stdexcept>

#include "format/byte_writer.h"
#include "format/crc32.h"
#include "format/format_shared.h"

namespace mpca::format {

ContainerWriter::ContainerWriter(uint16_t major, uint16_t minor) {
  ByteWriter w;
  w.Bytes(kMagic, sizeof kMagic);
  w.U16(major);
  w.U16(minor);
  bytes_ = w.Take();
}

void ContainerWriter::AddChunk(uint32_t type, bool critical, const std::vector<uint8_t>& payload) {
  if (payload.size() > UINT32_MAX) throw std::length_error("chunk payload over 4 GiB");
  ByteWriter w;
  w.U32(type);
  w.U32(uint32_t(payload.size()));
  w.U8(critical ? kChunkFlagCritical : 0);
  w.Bytes(payload);
  uint32_t crc = Crc32(w.bytes().data(), w.bytes().size());
  w.U32(crc);
  bytes_.insert(bytes_.end(), w.bytes().begin(), w.bytes().end());
}

std::vector<uint8_t> ContainerWriter::Finish() {
  AddChunk(kChunkEnd, true, {});
  return std::move(bytes_);
}

}  // namespace mpca::format
