#include "codec/export/glb_builder.h"

namespace mpca::tools {

GlbBuilder::GlbBuilder() {
  json_["bufferViews"] = nlohmann::json::array();
  json_["accessors"] = nlohmann::json::array();
}

uint32_t GlbBuilder::AddView(const void* bytes, size_t size, uint32_t target, uint32_t byte_stride) {
  while (bin_.size() % 4) bin_.push_back(0);
  nlohmann::json view = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", size}};
  if (target) view["target"] = target;
  if (byte_stride) view["byteStride"] = byte_stride;
  const auto* p = static_cast<const uint8_t*>(bytes);
  bin_.insert(bin_.end(), p, p + size);
  json_["bufferViews"].push_back(view);
  return uint32_t(json_["bufferViews"].size() - 1);
}

uint32_t GlbBuilder::AddAccessor(nlohmann::json accessor) {
  json_["accessors"].push_back(std::move(accessor));
  return uint32_t(json_["accessors"].size() - 1);
}

std::vector<uint8_t> GlbBuilder::Finish() {
  while (bin_.size() % 4) bin_.push_back(0);
  json_["buffers"] = nlohmann::json::array({{{"byteLength", bin_.size()}}});
  std::string text = json_.dump();
  while (text.size() % 4) text += ' ';
  auto u32 = [](std::vector<uint8_t>& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
  };
  std::vector<uint8_t> glb;
  glb.reserve(28 + text.size() + bin_.size());
  u32(glb, 0x46546C67);  // "glTF"
  u32(glb, 2);
  u32(glb, uint32_t(12 + 8 + text.size() + 8 + bin_.size()));
  u32(glb, uint32_t(text.size()));
  u32(glb, 0x4E4F534A);  // "JSON"
  glb.insert(glb.end(), text.begin(), text.end());
  u32(glb, uint32_t(bin_.size()));
  u32(glb, 0x004E4942);  // "BIN\0"
  glb.insert(glb.end(), bin_.begin(), bin_.end());
  return glb;
}

}  // namespace mpca::tools
