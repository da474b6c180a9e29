// Serializes an encoded single-pass PCA model into the v1 container.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "codec/enc_int_stream.h"

namespace mpca::enc {

struct StreamContents {
  uint32_t vertex_count = 0, frame_count = 0, component_count = 0, triangle_count = 0;
  float fps = 30.0f;
  bool aligned = false;
  std::vector<uint8_t> topology;  // TOPO payload
  QuantizedArray alignment;       // 12 runs of frame_count (when aligned)
  QuantizedArray mean;            // 3 runs (x, y, z) of vertex_count
  QuantizedArray bases;           // 3 runs per component of vertex_count
  QuantizedArray coefficients;    // one run per component of frame_count
  std::vector<std::pair<std::string, std::string>> metadata;
  int zstd_level = 16;  // measured smaller than 19 on the corpus, and faster
};

std::vector<uint8_t> WriteStream(const StreamContents& contents);

}  // namespace mpca::enc
