// Assembles a glTF 2.0 binary (.glb): one buffer, views appended with
// 4-byte alignment, and the JSON document the caller fills in.
#pragma once
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace mpca::tools {

class GlbBuilder {
 public:
  GlbBuilder();
  nlohmann::json& json() { return json_; }

  // Appends `bytes` as a new buffer view and returns its index; target is
  // 34962 (vertex data), 34963 (indices) or 0 (none: animation, sparse).
  // A non-zero byte_stride interleaves or pads vertex data.
  uint32_t AddView(const void* bytes, size_t size, uint32_t target = 0, uint32_t byte_stride = 0);
  template <class T>
  uint32_t AddView(const std::vector<T>& values, uint32_t target = 0, uint32_t byte_stride = 0) {
    return AddView(values.data(), values.size() * sizeof(T), target, byte_stride);
  }
  // Appends an accessor object and returns its index.
  uint32_t AddAccessor(nlohmann::json accessor);

  // The finished file (buffers and bufferViews filled in).
  std::vector<uint8_t> Finish();

 private:
  nlohmann::json json_;
  std::vector<uint8_t> bin_;
};

}  // namespace mpca::tools
