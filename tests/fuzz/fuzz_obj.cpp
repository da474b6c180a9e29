// The OBJ reader (one frame: positions and faces).
#include "io/obj.h"
#include "tests/fuzz/fuzz_readers.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mpca::fuzz::ScratchFile("in.obj", data, size);
  try {
    mpca::io::ObjMesh mesh = mpca::io::ReadObj(path);
    (void)mesh;
  } catch (const mpca::Error&) {
  }
  return 0;
}
