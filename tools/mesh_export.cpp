#include "tools/mesh_export.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#include "io/file_util.h"

namespace mpca::tools {

void WriteColouredPly(const std::string& path, const std::vector<float>& p, const std::vector<uint32_t>& tri,
                      const std::vector<Rgb>& colours) {
  const size_t n = p.size() / 3, faces = tri.size() / 3;
  std::string text = "ply\nformat ascii 1.0\ncomment mpca-seg decomposition\nelement vertex " + std::to_string(n) +
                     "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
                     "property uchar green\nproperty uchar blue\nelement face " + std::to_string(faces) +
                     "\nproperty list uchar int vertex_indices\nend_header\n";
  char line[128];
  for (size_t i = 0; i < n; ++i) {
    int len = std::snprintf(line, sizeof line, "%.9g %.9g %.9g %u %u %u\n", p[3 * i], p[3 * i + 1], p[3 * i + 2],
                            colours[i][0], colours[i][1], colours[i][2]);
    text.append(line, size_t(len));
  }
  for (size_t f = 0; f < faces; ++f) {
    int len = std::snprintf(line, sizeof line, "3 %u %u %u\n", tri[3 * f], tri[3 * f + 1], tri[3 * f + 2]);
    text.append(line, size_t(len));
  }
  io::WriteFileAtomically(path, std::vector<uint8_t>(text.begin(), text.end()));
}

void WriteColouredGlb(const std::string& path, const std::vector<float>& p, const std::vector<uint32_t>& tri,
                      const std::vector<Rgb>& colours) {
  const size_t n = p.size() / 3;
  std::vector<uint8_t> bin(p.size() * 4 + n * 4 + tri.size() * 4);
  std::memcpy(bin.data(), p.data(), p.size() * 4);
  for (size_t i = 0; i < n; ++i) {
    uint8_t* c = bin.data() + p.size() * 4 + 4 * i;
    c[0] = colours[i][0]; c[1] = colours[i][1]; c[2] = colours[i][2]; c[3] = 255;
  }
  std::memcpy(bin.data() + p.size() * 4 + n * 4, tri.data(), tri.size() * 4);
  std::vector<float> lo(3, INFINITY), hi(3, -INFINITY);
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      lo[size_t(c)] = std::min(lo[size_t(c)], p[3 * i + size_t(c)]);
      hi[size_t(c)] = std::max(hi[size_t(c)], p[3 * i + size_t(c)]);
    }
  using nlohmann::json;
  json j;
  j["asset"] = {{"version", "2.0"}, {"generator", "mpca-seg"}};
  j["scene"] = 0;
  j["scenes"] = json::array({{{"nodes", {0}}}});
  j["nodes"] = json::array({{{"mesh", 0}}});
  json primitive = {{"attributes", {{"POSITION", 0}, {"COLOR_0", 1}}}, {"mode", tri.empty() ? 0 : 4}};
  if (!tri.empty()) primitive["indices"] = 2;
  j["meshes"] = json::array({{{"primitives", json::array({primitive})}}});
  j["buffers"] = json::array({{{"byteLength", bin.size()}}});
  j["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", p.size() * 4}, {"target", 34962}},
                                  {{"buffer", 0}, {"byteOffset", p.size() * 4}, {"byteLength", n * 4}, {"target", 34962}}});
  j["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", n}, {"type", "VEC3"}, {"min", lo}, {"max", hi}},
                                {{"bufferView", 1}, {"componentType", 5121}, {"normalized", true}, {"count", n}, {"type", "VEC4"}}});
  if (!tri.empty()) {
    j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", p.size() * 4 + n * 4}, {"byteLength", tri.size() * 4}, {"target", 34963}});
    j["accessors"].push_back({{"bufferView", 2}, {"componentType", 5125}, {"count", tri.size()}, {"type", "SCALAR"}});
  }
  std::string text = j.dump();
  while (text.size() % 4) text += ' ';
  while (bin.size() % 4) bin.push_back(0);
  auto u32 = [](std::vector<uint8_t>& out, uint32_t v) { for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i))); };
  std::vector<uint8_t> glb;
  u32(glb, 0x46546C67);  // "glTF"
  u32(glb, 2);
  u32(glb, uint32_t(12 + 8 + text.size() + 8 + bin.size()));
  u32(glb, uint32_t(text.size()));
  u32(glb, 0x4E4F534A);  // "JSON"
  glb.insert(glb.end(), text.begin(), text.end());
  u32(glb, uint32_t(bin.size()));
  u32(glb, 0x004E4942);  // "BIN\0"
  glb.insert(glb.end(), bin.begin(), bin.end());
  io::WriteFileAtomically(path, glb);
}

}  // namespace mpca::tools
