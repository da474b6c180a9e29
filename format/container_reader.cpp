#include "format/container_reader.h"

#include <cstring>

#include "format/byte_reader.h"
#include "format/crc32.h"
#include "format/format_shared.h"

namespace mpca::format {

mpca_status WalkContainer(const uint8_t* data, size_t size, const WalkOptions& options,
                          ContainerVersion* version, ChunkVisitor visit, void* context) {
  if (data == nullptr && size != 0) return MPCA_ERROR_INVALID_ARGUMENT;
  ByteReader file(data, size);
  const uint8_t* magic = file.Take(sizeof kMagic);
  if (magic == nullptr) {
    // A prefix of the signature is a truncated file; anything else is not ours.
    return size > 0 && std::memcmp(data, kMagic, size) == 0 ? MPCA_ERROR_TRUNCATED
                                                            : MPCA_ERROR_NOT_MPCA;
  }
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0) return MPCA_ERROR_NOT_MPCA;
  ContainerVersion v;
  v.major = file.U16();
  v.minor = file.U16();
  if (!file.ok()) return MPCA_ERROR_TRUNCATED;
  if (version) *version = v;
  if (v.major < kOldestMajor || v.major > kVersionMajor) return MPCA_ERROR_UNSUPPORTED_VERSION;

  bool ended = false;
  return WalkChunks(data + file.position(), file.remaining(), file.position(), true, options, visit, context,
                    &ended);
}

mpca_status WalkChunks(const uint8_t* data, size_t size, size_t base, bool first_is_header,
                       const WalkOptions& options, ChunkVisitor visit, void* context, bool* ended) {
  *ended = false;
  ByteReader file(data, size);
  bool first = first_is_header;
  for (;;) {
    if (file.remaining() == 0)  // no end chunk
      return options.allow_unterminated && !first ? MPCA_OK : MPCA_ERROR_TRUNCATED;
    ChunkView chunk;
    chunk.offset = base + file.position();
    const uint8_t* header = file.Take(kChunkHeaderSize);
    if (header == nullptr) return MPCA_ERROR_TRUNCATED;
    ByteReader h(header, kChunkHeaderSize);
    chunk.type = h.U32();
    chunk.length = h.U32();
    chunk.flags = h.U8();
    chunk.payload = file.Take(chunk.length);
    if (chunk.payload == nullptr && chunk.length != 0) return MPCA_ERROR_TRUNCATED;
    uint32_t stored_crc = file.U32();
    if (!file.ok()) return MPCA_ERROR_TRUNCATED;
    uint32_t crc = Crc32(header, kChunkHeaderSize);
    crc = Crc32(chunk.payload, chunk.length, crc);
    chunk.crc_ok = crc == stored_crc;
    if (!chunk.crc_ok && options.verify_crc && options.stop_on_bad_crc)
      return MPCA_ERROR_CRC_MISMATCH;
    if (first && chunk.type != kChunkHeader) return MPCA_ERROR_MISSING_CHUNK;
    first = false;
    mpca_status s = visit ? visit(context, chunk) : MPCA_OK;
    if (s != MPCA_OK) return s;
    if (chunk.type == kChunkEnd) {
      if (chunk.length != 0) return MPCA_ERROR_MALFORMED;
      *ended = true;
      return file.remaining() == 0 ? MPCA_OK : MPCA_ERROR_TRAILING_DATA;
    }
  }
}

void FourCCName(uint32_t type, char out[5]) {
  for (int i = 0; i < 4; ++i) {
    char c = char((type >> (8 * i)) & 0xFF);
    out[i] = (c >= 0x20 && c < 0x7F) ? c : '?';
  }
  out[4] = 0;
}

}  // namespace mpca::format
