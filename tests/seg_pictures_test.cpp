// mpca-seg's pictures and exports, checked from outside: the PNGs are
// decoded and measured, the exports are checked against the input mesh and
// parts.txt (the tool's own one-id-per-line answer, already tested).
#include <gtest/gtest.h>
#include <stb_image.h>
#include <sys/wait.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "io/file_util.h"
#include "io/obj.h"
#include "tests/test_support.h"

using namespace mpca;

namespace {

int RunTool(const std::string& args) {
  const int status = std::system((std::string(MPCA_TOOLS_DIR) + "/" + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Silhouette {
  int width = 0, height = 0;
  std::vector<char> on;  // a pixel that is not the white background
  int top = -1, bottom = -1;
};

Silhouette Load(const std::string& png) {
  Silhouette s;
  int channels = 0;
  unsigned char* rgb = stbi_load(png.c_str(), &s.width, &s.height, &channels, 3);
  if (!rgb) return s;
  s.on.resize(size_t(s.width) * size_t(s.height));
  for (size_t i = 0; i < s.on.size(); ++i)
    s.on[i] = rgb[3 * i] < 245 || rgb[3 * i + 1] < 245 || rgb[3 * i + 2] < 245;
  stbi_image_free(rgb);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      if (s.on[size_t(y) * size_t(s.width) + size_t(x)]) {
        if (s.top < 0) s.top = y;
        s.bottom = y;
      }
  return s;
}

// Separate runs of silhouette pixels along row y.
int CountRuns(const Silhouette& s, int y) {
  int runs = 0;
  for (int x = 0; x < s.width; ++x)
    if (s.on[size_t(y) * size_t(s.width) + size_t(x)] && (x == 0 || !s.on[size_t(y) * size_t(s.width) + size_t(x) - 1]))
      ++runs;
  return runs;
}

std::vector<uint32_t> ReadIds(const std::string& path) {
  std::ifstream in(path);
  std::vector<uint32_t> ids;
  for (uint32_t v; in >> v;) ids.push_back(v);
  return ids;
}

}  // namespace

// The generated biped, written +y up and +z up (as Blender writes): with
// --up auto both pictures stand upright, the body filling 60-95 % of the
// frame's height, with its two legs at the bottom (upside down, the head
// would be there: one run; lying down, an arm: one run).
TEST(SegPictures, ABipedStandsUprightWhicheverAxisIsUp) {
  for (const std::string up : {"y", "z"}) {
    const std::string dir = test::TempDir("upright-" + up);
    ASSERT_EQ(RunTool("mpca-gen --kind biped --frames 30 --up " + up + " -o " + dir + "/b.pc2"), 0);
    ASSERT_EQ(RunTool("mpca-seg " + dir + "/b.pc2 --topology " + dir + "/b.obj -o " + dir + "/out --size 200"), 0);
    const Silhouette s = Load(dir + "/out/parts-front.png");
    ASSERT_EQ(s.width, 200) << up;
    ASSERT_GE(s.top, 0) << up << ": blank picture";
    const double fill = double(s.bottom - s.top + 1) / s.height;
    EXPECT_GE(fill, 0.6) << up;
    EXPECT_LE(fill, 0.95) << up;
    const int feet = s.bottom - std::max(1, (s.bottom - s.top) / 20);
    EXPECT_EQ(CountRuns(s, feet), 2) << up << ": the legs are not at the bottom of the picture";
    std::ifstream summary(dir + "/out/parts.json");
    const nlohmann::json j = nlohmann::json::parse(summary);
    EXPECT_EQ(j["up"], up);
  }
}

// --up names the axis outright: a +z biped forced to y lies on its side,
// which the legs test above sees (so that test can fail).
TEST(SegPictures, ForcingTheWrongAxisIsVisible) {
  const std::string dir = test::TempDir("wrong-up");
  ASSERT_EQ(RunTool("mpca-gen --kind biped --frames 30 --up z -o " + dir + "/b.pc2"), 0);
  ASSERT_EQ(RunTool("mpca-seg " + dir + "/b.pc2 --topology " + dir + "/b.obj -o " + dir + "/out --size 200 --up y"), 0);
  const Silhouette s = Load(dir + "/out/parts-front.png");
  ASSERT_GE(s.top, 0);
  EXPECT_NE(CountRuns(s, s.bottom - std::max(1, (s.bottom - s.top) / 20)), 2);
  EXPECT_NE(RunTool("mpca-seg " + dir + "/b.pc2 --topology " + dir + "/b.obj -o " + dir + "/out2 --up w"), 0);
}

// Parts that share a mesh edge never share a colour (parts.ply's colours
// against parts.txt and the input's faces); parts.json lists every vertex
// once, in its part, and its border vertices are exactly those with an edge
// to another part; parts.glb carries the part id per vertex; the strip,
// three-quarter view and index.html are written.
TEST(SegPictures, ExportsMatchTheMeshAndTheParts) {
  const std::string dir = test::TempDir("seg-exports");
  ASSERT_EQ(RunTool("mpca-gen --kind quadruped --frames 30 -o " + dir + "/q.pc2"), 0);
  ASSERT_EQ(RunTool("mpca-seg " + dir + "/q.pc2 --topology " + dir + "/q.obj -o " + dir + "/out --size 128"), 0);
  const io::ObjMesh obj = io::ReadObj(dir + "/q.obj");
  struct { uint32_t vertex_count; std::vector<uint32_t> triangles; } mesh{obj.vertex_count(), obj.triangles};
  const std::vector<uint32_t> part = ReadIds(dir + "/out/parts.txt");
  ASSERT_EQ(part.size(), mesh.vertex_count);
  uint32_t parts = 0;
  for (uint32_t p : part) parts = std::max(parts, p + 1);
  ASSERT_GE(parts, 3u);

  std::ifstream ply(dir + "/out/parts.ply");
  std::string line;
  while (std::getline(ply, line) && line != "end_header") {}
  std::vector<std::array<int, 3>> colour(mesh.vertex_count);
  for (uint32_t v = 0; v < mesh.vertex_count; ++v) {
    float x, y, z;
    ply >> x >> y >> z >> colour[v][0] >> colour[v][1] >> colour[v][2];
  }
  std::map<uint32_t, std::array<int, 3>> of_part;
  for (uint32_t v = 0; v < mesh.vertex_count; ++v) {
    auto [it, added] = of_part.emplace(part[v], colour[v]);
    EXPECT_EQ(it->second, colour[v]) << "vertex " << v << ": one colour per part";
  }
  std::set<uint32_t> border;
  size_t touching = 0;
  for (size_t t = 0; t + 2 < mesh.triangles.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = mesh.triangles[t + size_t(k)], b = mesh.triangles[t + size_t((k + 1) % 3)];
      if (part[a] == part[b]) continue;
      ++touching;
      border.insert(a);
      border.insert(b);
      EXPECT_NE(of_part[part[a]], of_part[part[b]]) << "parts " << part[a] << " and " << part[b] << " touch";
    }
  EXPECT_GT(touching, 0u);

  std::ifstream jf(dir + "/out/parts.json");
  const nlohmann::json j = nlohmann::json::parse(jf);
  ASSERT_EQ(j["parts"].size(), parts);
  std::vector<int> seen(mesh.vertex_count, 0);
  std::set<uint32_t> listed_border;
  for (const auto& p : j["parts"]) {
    const uint32_t id = p["id"];
    for (uint32_t v : p["vertices"]) {
      ASSERT_LT(v, mesh.vertex_count);
      ++seen[v];
      EXPECT_EQ(part[v], id);
    }
    for (uint32_t v : p["border_vertices"]) listed_border.insert(v);
    EXPECT_GE(p["motion"]["rms_displacement"].get<double>(), 0.0);
    EXPECT_GE(p["motion"]["max_displacement"].get<double>(), p["motion"]["rms_displacement"].get<double>());
  }
  for (uint32_t v = 0; v < mesh.vertex_count; ++v) EXPECT_EQ(seen[v], 1) << "vertex " << v;
  EXPECT_EQ(listed_border, border);

  const std::vector<uint8_t> glb = io::ReadFileBytes(dir + "/out/parts.glb");
  const std::string text(glb.begin(), glb.end());
  EXPECT_NE(text.find("\"_PART\""), std::string::npos);
  EXPECT_NE(text.find("\"part_attribute\""), std::string::npos);
  const Silhouette strip = Load(dir + "/out/frames.png");
  EXPECT_EQ(strip.width, 6 * std::max(64, 128 / 3));
  EXPECT_GE(strip.top, 0);
  EXPECT_GE(Load(dir + "/out/parts-three-quarter.png").top, 0);
  const std::vector<uint8_t> html = io::ReadFileBytes(dir + "/out/index.html");
  const std::string page(html.begin(), html.end());
  for (const char* name : {"parts-front.png", "frames.png", "parts.glb"}) EXPECT_NE(page.find(name), std::string::npos);
}
