// The PC2 point-cache reader (with a fixed OBJ topology beside it).
#include "io/pc2.h"
#include "tests/fuzz/fuzz_readers.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mpca::fuzz::ScratchFile("in.pc2", data, size);
  mpca::fuzz::ReadOrRefuse([&] { return mpca::io::ReadPc2(path); });
  return 0;
}
