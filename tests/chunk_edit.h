// Test-only surgery on mpca containers: split a file into its chunks,
// change them, and join them again with lengths and CRCs recomputed, so a
// corrupt case reaches the parser behind the checksum. Used by the
// corrupt-file tests and by the chunk-aware fuzz mutator.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mpca::test {

struct RawChunk {
  uint32_t type = 0;
  uint8_t flags = 0;
  std::vector<uint8_t> payload;
};

struct RawFile {
  std::vector<uint8_t> header;  // signature and version (12 bytes, or fewer if truncated)
  std::vector<RawChunk> chunks;
  std::vector<uint8_t> tail;    // bytes that do not form a whole chunk
};

// Never fails: whatever does not parse ends up in `tail`.
RawFile SplitChunks(const uint8_t* data, size_t size);
inline RawFile SplitChunks(const std::vector<uint8_t>& file) { return SplitChunks(file.data(), file.size()); }
// Header, chunks with fresh lengths and CRCs, then the tail.
std::vector<uint8_t> JoinChunks(const RawFile& file);

// The index of the first chunk of `type`, or -1.
int FindChunk(const RawFile& file, uint32_t type);

}  // namespace mpca::test
