// The decoder behind the checksums: a custom mutator edits one chunk (its
// payload, flags or type), or the chunk list (drop, duplicate, swap), and
// then recomputes every length and CRC, so the payload parsers, not the
// CRC check, meet the damage.
#include <cstring>

#include "tests/chunk_edit.h"
#include "tests/fuzz/fuzz_decode_body.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mpca::fuzz::DecodeEverything(data, size);
  return 0;
}

#ifdef MPCA_LIBFUZZER
extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size);

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size, unsigned int seed) {
  using namespace mpca::test;
  RawFile file = SplitChunks(data, size);
  if (file.chunks.empty()) return LLVMFuzzerMutate(data, size, max_size);
  const size_t pick = (seed >> 4) % file.chunks.size();
  RawChunk& chunk = file.chunks[pick];
  switch (seed % 16) {
    case 0: file.chunks.erase(file.chunks.begin() + long(pick)); break;
    case 1: file.chunks.insert(file.chunks.begin() + long(pick), chunk); break;
    case 2: std::swap(chunk, file.chunks[(pick + 1) % file.chunks.size()]); break;
    case 3: chunk.flags ^= uint8_t(1u << ((seed >> 8) % 8)); break;
    case 4: chunk.type ^= 1u << ((seed >> 8) % 32); break;
    default: {  // the payload, by libFuzzer's own byte mutations
      const size_t room = chunk.payload.size() + 64;
      chunk.payload.resize(room);
      const size_t used = LLVMFuzzerMutate(chunk.payload.data(), room - 64, room);
      chunk.payload.resize(used);
    }
  }
  std::vector<uint8_t> out = JoinChunks(file);
  if (out.size() > max_size) return LLVMFuzzerMutate(data, size, max_size);
  std::memcpy(data, out.data(), out.size());
  return out.size();
}
#endif
