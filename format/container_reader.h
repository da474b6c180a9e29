// Walks the chunk framing of an mpca file without allocating. The caller
// gets each chunk's bounded payload; CRCs, lengths, the signature, the
// version and the end chunk are checked here, the payloads are not.
#pragma once
#include <cstddef>
#include <cstdint>

#include "mpca/mpca.h"

namespace mpca::format {

struct ChunkView {
  uint32_t type = 0;
  uint8_t flags = 0;
  uint32_t length = 0;
  size_t offset = 0;  // of the chunk header within the file
  const uint8_t* payload = nullptr;
  bool crc_ok = false;
};

struct ContainerVersion {
  uint16_t major = 0;
  uint16_t minor = 0;
};

// Called once per chunk, in file order, including the end chunk. Returning
// anything but MPCA_OK stops the walk with that status.
using ChunkVisitor = mpca_status (*)(void* context, const ChunkView& chunk);

struct WalkOptions {
  bool verify_crc = true;      // false only in tests that exercise the payload parsers
  bool stop_on_bad_crc = true; // false lets mpca-info list every chunk with its CRC state
  // Streaming: data that ends on a chunk boundary before the end chunk is
  // accepted (WalkChunks reports *ended = false) instead of TRUNCATED.
  bool allow_unterminated = false;
};

// Walks framed chunks in data[0, size), which starts `base` bytes into the
// file (chunk offsets are file offsets); `first_is_header` requires HEAD
// first. *ended says whether the end chunk was reached.
mpca_status WalkChunks(const uint8_t* data, size_t size, size_t base, bool first_is_header,
                       const WalkOptions& options, ChunkVisitor visit, void* context, bool* ended);

// Returns MPCA_OK when the framing is valid and every visit returned OK.
mpca_status WalkContainer(const uint8_t* data, size_t size, const WalkOptions& options,
                          ContainerVersion* version, ChunkVisitor visit, void* context);

// "HEAD" from a FourCC; non-printable bytes become '?'.
void FourCCName(uint32_t type, char out[5]);

}  // namespace mpca::format
