#include "codec/export/mesh_export.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#include "io/file_util.h"
#include "codec/export/glb_builder.h"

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
                      const std::vector<Rgb>& colours, const std::vector<uint32_t>& part_of_vertex) {
  const size_t n = p.size() / 3;
  std::vector<uint8_t> rgba(n * 4);
  for (size_t i = 0; i < n; ++i) {
    uint8_t* c = rgba.data() + 4 * i;
    c[0] = colours[i][0]; c[1] = colours[i][1]; c[2] = colours[i][2]; c[3] = 255;
  }
  std::vector<float> lo(3, INFINITY), hi(3, -INFINITY);
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) {
      lo[size_t(c)] = std::min(lo[size_t(c)], p[3 * i + size_t(c)]);
      hi[size_t(c)] = std::max(hi[size_t(c)], p[3 * i + size_t(c)]);
    }
  using nlohmann::json;
  GlbBuilder glb;
  json& j = glb.json();
  j["asset"] = {{"version", "2.0"}, {"generator", "mpca-seg"}};
  j["scene"] = 0;
  j["scenes"] = json::array({{{"nodes", {0}}}});
  j["nodes"] = json::array({{{"mesh", 0}}});
  const uint32_t position = glb.AddAccessor({{"bufferView", glb.AddView(p, 34962)}, {"componentType", 5126},
                                             {"count", n}, {"type", "VEC3"}, {"min", lo}, {"max", hi}});
  const uint32_t colour = glb.AddAccessor({{"bufferView", glb.AddView(rgba, 34962)}, {"componentType", 5121},
                                           {"normalized", true}, {"count", n}, {"type", "VEC4"}});
  json primitive = {{"attributes", {{"POSITION", position}, {"COLOR_0", colour}}}, {"mode", tri.empty() ? 0 : 4}};
  json mesh = json::object();
  if (!part_of_vertex.empty()) {
    // A vertex group per part for tools that take them in: `_PART` (the
    // part id, float so that every viewer reads it without padding rules)
    // and the mesh's extras naming each part.
    std::vector<float> ids(part_of_vertex.begin(), part_of_vertex.end());
    uint32_t parts = 0;
    for (uint32_t id : part_of_vertex) parts = std::max(parts, id + 1);
    primitive["attributes"]["_PART"] = glb.AddAccessor({{"bufferView", glb.AddView(ids, 34962)}, {"componentType", 5126},
                                                        {"count", n}, {"type", "SCALAR"}});
    json names = json::array();
    for (uint32_t id = 0; id < parts; ++id) names.push_back({{"id", id}, {"name", "part " + std::to_string(id)}});
    mesh["extras"] = {{"parts", names}, {"part_attribute", "_PART"}};
  }
  if (!tri.empty())
    primitive["indices"] = glb.AddAccessor({{"bufferView", glb.AddView(tri, 34963)}, {"componentType", 5125},
                                            {"count", tri.size()}, {"type", "SCALAR"}});
  mesh["primitives"] = json::array({primitive});
  j["meshes"] = json::array({mesh});
  io::WriteFileAtomically(path, glb.Finish());
}

}  // namespace mpca::tools
