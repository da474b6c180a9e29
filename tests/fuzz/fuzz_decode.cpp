// Arbitrary bytes through the C API, as a game opens a downloaded file.
// Most mutations stop at a CRC: fuzz_decode_chunks gets past them.
#include "tests/fuzz/fuzz_decode_body.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mpca::fuzz::DecodeEverything(data, size);
  return 0;
}
