// mpca-seg's pictures and exports, checked from outside: the PNGs are
// decoded and measured, the exports are checked against the input mesh and
// parts.txt (the tool's own one-id-per-line answer, already tested).
#include <gtest/gtest.h>
#include <stb_image.h>
#include <sys/wait.h>

#include <cmath>
#include <cstring>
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
    for (uint32_t v : p["border_vertices"]) {
      listed_border.insert(v);
      EXPECT_EQ(part[v], id) << "border vertex " << v << " listed under part " << id;
    }
    EXPECT_GE(p["motion"]["rms_displacement"].get<double>(), 0.0);
    EXPECT_GE(p["motion"]["max_displacement"].get<double>(), p["motion"]["rms_displacement"].get<double>());
  }
  for (uint32_t v = 0; v < mesh.vertex_count; ++v) EXPECT_EQ(seen[v], 1) << "vertex " << v;
  EXPECT_EQ(listed_border, border);

  // parts.glb: the JSON chunk names _PART on the primitive; its float values,
  // read from the BIN chunk, are parts.txt's ids.
  const std::vector<uint8_t> glb = io::ReadFileBytes(dir + "/out/parts.glb");
  ASSERT_GT(glb.size(), 28u);
  uint32_t json_length = 0;
  std::memcpy(&json_length, glb.data() + 12, 4);
  const nlohmann::json gltf = nlohmann::json::parse(glb.begin() + 20, glb.begin() + 20 + json_length);
  const auto& attributes = gltf["meshes"][0]["primitives"][0]["attributes"];
  ASSERT_TRUE(attributes.contains("_PART"));
  const auto& accessor = gltf["accessors"][attributes["_PART"].get<size_t>()];
  EXPECT_EQ(accessor["count"], mesh.vertex_count);
  EXPECT_EQ(gltf["meshes"][0]["extras"]["parts"].size(), parts);
  const auto& view = gltf["bufferViews"][accessor["bufferView"].get<size_t>()];
  const size_t bin = 20 + json_length + 8 + view.value("byteOffset", size_t(0)) + accessor.value("byteOffset", size_t(0));
  ASSERT_LE(bin + 4 * size_t(mesh.vertex_count), glb.size());
  for (uint32_t v = 0; v < mesh.vertex_count; ++v) {
    float id;
    std::memcpy(&id, glb.data() + bin + 4 * size_t(v), 4);
    ASSERT_EQ(id, float(part[v])) << "vertex " << v;
  }
  // The strip: six panels of the walking quadruped, not one frame six times.
  const Silhouette strip = Load(dir + "/out/frames.png");
  const int panel = std::max(64, 128 / 3);
  EXPECT_EQ(strip.width, 6 * panel);
  EXPECT_GE(strip.top, 0);
  auto panel_pixels = [&](int k) {
    std::vector<char> out;
    for (int y = 0; y < strip.height; ++y)
      for (int x = 0; x < panel; ++x) out.push_back(strip.on[size_t(y) * size_t(strip.width) + size_t(k * panel + x)]);
    return out;
  };
  EXPECT_NE(panel_pixels(0), panel_pixels(3));
  EXPECT_GE(Load(dir + "/out/parts-three-quarter.png").top, 0);
  const std::vector<uint8_t> html = io::ReadFileBytes(dir + "/out/index.html");
  const std::string page(html.begin(), html.end());
  for (const char* name : {"parts-front.png", "frames.png", "GLTFLoader().load('parts.glb'", "camera.up.set(0, 1, 0)"})
    EXPECT_NE(page.find(name), std::string::npos) << name;
}

namespace {

nlohmann::json SegSummary(const std::string& entry, const std::string& extra = "") {
  const std::string dir = test::TempDir("seg-" + entry);
  const std::string out = dir + "/summary.json";
  const std::string cmd = std::string(MPCA_TOOLS_DIR) + "/mpca-seg " + test::SharedCorpus() + "/" + entry + "/" +
                          entry + ".pc2 -o " + dir + "/out --size 64 --json " + extra + " > " + out;
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(out);
  return nlohmann::json::parse(in);
}

}  // namespace

// Issue 13's bars at mpca-seg's defaults: walker's parts agree with its
// bones (ARI >= 0.8; v0.3.0 0.764), Eq. 6 smoothing shortens the borders.
TEST(SegCorpus, WalkerAgreesWithItsBonesAndSmoothingShortensBorders) {
  MPCA_REQUIRE_CORPUS();
  const nlohmann::json j =
      SegSummary("walker", "--labels " + test::SharedCorpus() + "/walker/walker.labels");
  std::printf("[ walker ] %u parts, ARI %.3f, NMI %.3f, border %.2f -> %.2f\n", j["parts"].get<uint32_t>(),
              j["ari"].get<double>(), j["nmi"].get<double>(), j["border_length_grown"].get<double>(),
              j["border_length"].get<double>());
  EXPECT_GE(j["ari"].get<double>(), 0.8);
  EXPECT_LT(j["border_length"].get<double>(), j["border_length_grown"].get<double>());
  EXPECT_EQ(j["up"], "z");  // Blender's
}

// The horse (one connected mesh) splits: v0.3.0 left it whole. The lowest
// vertex (a hoof), the highest (an ear) and the one nearest the centroid
// (the body) lie in three different parts.
TEST(SegCorpus, TheHorseSplitsIntoLimbsHeadAndBody) {
  MPCA_REQUIRE_CORPUS();
  const std::string dir = test::TempDir("seg-horse");
  const std::string pc2 = test::SharedCorpus() + "/horse-gallop/horse-gallop.pc2";
  ASSERT_EQ(RunTool("mpca-seg " + pc2 + " -o " + dir + "/out --size 64"), 0);
  const std::vector<uint32_t> part = ReadIds(dir + "/out/parts.txt");
  const io::ObjMesh rest = io::ReadObj(test::SharedCorpus() + "/horse-gallop/horse-gallop.obj");
  ASSERT_EQ(part.size(), rest.vertex_count());
  std::set<uint32_t> distinct(part.begin(), part.end());
  EXPECT_GE(distinct.size(), 8u);
  uint32_t low = 0, high = 0, middle = 0;
  double cx = 0, cy = 0, cz = 0;
  const auto& p = rest.positions;
  for (uint32_t v = 0; v < rest.vertex_count(); ++v) {
    if (p[3 * v + 1] < p[3 * low + 1]) low = v;
    if (p[3 * v + 1] > p[3 * high + 1]) high = v;
    cx += p[3 * v]; cy += p[3 * v + 1]; cz += p[3 * v + 2];
  }
  cx /= rest.vertex_count(); cy /= rest.vertex_count(); cz /= rest.vertex_count();
  double best = INFINITY;
  for (uint32_t v = 0; v < rest.vertex_count(); ++v) {
    const double d = std::pow(p[3 * v] - cx, 2) + std::pow(p[3 * v + 1] - cy, 2) + std::pow(p[3 * v + 2] - cz, 2);
    if (d < best) { best = d; middle = v; }
  }
  EXPECT_NE(part[low], part[high]);
  EXPECT_NE(part[low], part[middle]);
  EXPECT_NE(part[high], part[middle]);
}
