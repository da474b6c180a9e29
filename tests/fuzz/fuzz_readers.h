// Reader fuzz targets hand the input to a reader as a file: the readers
// take paths, as the tools do. A private directory per process keeps
// parallel fuzzing jobs apart.
#pragma once
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "codec/common/animation.h"

namespace mpca::fuzz {

inline std::string ScratchFile(const char* name, const uint8_t* data, size_t size) {
  static const std::string dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("mpca-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  const std::string path = dir + "/" + name;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

// A reader either returns an animation that passes Validate, or throws
// mpca::Error with a message; anything else escapes and is a finding.
template <class Read>
void ReadOrRefuse(Read read) {
  try {
    Animation a = read();
    Validate(a);
  } catch (const Error&) {
  }
}

}  // namespace mpca::fuzz
