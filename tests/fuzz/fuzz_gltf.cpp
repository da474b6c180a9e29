// The glTF reader (tinygltf underneath, then mpca's animation, skinning and
// morph evaluation). Binary when the input starts with "glTF", else JSON.
#include <cstring>

#include "io/gltf_reader.h"
#include "tests/fuzz/fuzz_readers.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::string path = mpca::fuzz::ScratchFile(binary ? "in.glb" : "in.gltf", data, size);
  mpca::io::GltfOptions options;
  options.fps = 10;  // few samples: the evaluation per sample is what is fuzzed
  options.max_coordinates = 3e7;  // within the fuzzer's memory limit
  mpca::fuzz::ReadOrRefuse([&] { return mpca::io::ReadGltf(path, options); });
  return 0;
}
