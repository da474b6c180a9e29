// glTF evaluation on small files written here, for what the corpus does not
// exercise: STEP and CUBICSPLINE samplers, node hierarchies, clip choice,
// URIs that leave the folder.
#include <sys/resource.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/file_util.h"
#include "io/gltf_reader.h"
#include "io/input.h"
#include "tests/test_support.h"

using namespace mpca;
using nlohmann::json;

namespace {

// One triangle under a parent node rotated 90 degrees about z; the child's
// translation is animated by two clips, "step" and "cubic", over t in [0, 1].
std::string WriteAnimatedTriangle(const std::string& dir, const std::string& buffer_uri = "t.bin") {
  std::vector<float> data = {0, 0, 0, 1, 0, 0, 0, 1, 0,  // positions
                             0, 1,                      // times
                             0, 0, 0, 2, 0, 0,          // step values
                             // cubic: key 0 (in, value, out), key 1 (in, value, out)
                             0, 0, 0, 0, 0, 0, 3, 0, 0, 3, 0, 0, 2, 0, 0, 0, 0, 0};
  std::ofstream(dir + "/t.bin", std::ios::binary).write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size() * 4));
  json j;
  j["asset"] = {{"version", "2.0"}};
  j["buffers"] = json::array({{{"uri", buffer_uri}, {"byteLength", data.size() * 4}}});
  j["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}},
                                  {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 8}},
                                  {{"buffer", 0}, {"byteOffset", 44}, {"byteLength", 24}},
                                  {{"buffer", 0}, {"byteOffset", 68}, {"byteLength", 72}}});
  j["accessors"] = json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                                 {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
                                {{"bufferView", 1}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"},
                                 {"min", {0}}, {"max", {1}}},
                                {{"bufferView", 2}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}},
                                {{"bufferView", 3}, {"componentType", 5126}, {"count", 6}, {"type", "VEC3"}}});
  j["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", 0}}}}})}}});
  const double s = std::sqrt(0.5);
  j["nodes"] = json::array({{{"children", {1}}, {"rotation", {0, 0, s, s}}}, {{"mesh", 0}}});
  j["scenes"] = json::array({{{"nodes", {0}}}});
  j["scene"] = 0;
  j["animations"] = json::array(
      {{{"name", "step"},
        {"samplers", json::array({{{"input", 1}, {"output", 2}, {"interpolation", "STEP"}}})},
        {"channels", json::array({{{"sampler", 0}, {"target", {{"node", 1}, {"path", "translation"}}}}})}},
       {{"name", "cubic"},
        {"samplers", json::array({{{"input", 1}, {"output", 3}, {"interpolation", "CUBICSPLINE"}}})},
        {"channels", json::array({{{"sampler", 0}, {"target", {{"node", 1}, {"path", "translation"}}}}})}}});
  const std::string path = dir + "/t.gltf";
  std::ofstream(path) << j.dump();
  return path;
}

// World x of the child's origin appears as world y (the parent turns +x to +y).
double OriginY(const Animation& a, uint32_t frame) { return a.Frame(frame)[1]; }

}  // namespace

TEST(Gltf, StepHoldsThePreviousKey) {
  std::string path = WriteAnimatedTriangle(test::TempDir("gltf-step"));
  io::GltfOptions o;
  o.fps = 4;
  o.clip = "step";
  Animation a = io::ReadGltf(path, o);
  ASSERT_EQ(a.frame_count, 5u);  // t = 0, .25, .5, .75, 1
  ASSERT_EQ(a.vertex_count, 3u);
  for (uint32_t f = 0; f < 4; ++f) EXPECT_NEAR(OriginY(a, f), 0.0, 1e-6) << f;
  EXPECT_NEAR(OriginY(a, 4), 2.0, 1e-6);
  EXPECT_NEAR(a.Frame(4)[0], 0.0, 1e-6);
}

TEST(Gltf, CubicSplineFollowsTheHermiteCurve) {
  std::string path = WriteAnimatedTriangle(test::TempDir("gltf-cubic"));
  io::GltfOptions o;
  o.fps = 4;
  o.clip = "1";  // by index
  Animation a = io::ReadGltf(path, o);
  ASSERT_EQ(a.frame_count, 5u);
  // p0 = 0, out-tangent m0 = 3, p1 = 2, in-tangent m1 = 3, dt = 1.
  for (uint32_t f = 0; f <= 4; ++f) {
    const double u = f / 4.0, u2 = u * u, u3 = u2 * u;
    const double expected = (u3 - 2 * u2 + u) * 3 + (-2 * u3 + 3 * u2) * 2 + (u3 - u2) * 3;
    EXPECT_NEAR(OriginY(a, f), expected, 1e-6) << "u = " << u;
  }
}

TEST(Gltf, UnknownClipListsTheClips) {
  std::string path = WriteAnimatedTriangle(test::TempDir("gltf-clip"));
  io::GltfOptions o;
  o.clip = "walk";
  try {
    io::ReadGltf(path, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("\"cubic\""), std::string::npos) << e.what();
  }
}

TEST(Gltf, BufferUriOutsideTheFolderIsRefused) {
  const std::string dir = test::TempDir("gltf-escape");
  std::string path = WriteAnimatedTriangle(dir, "../gltf-escape/t.bin");
  EXPECT_NO_THROW(io::ReadGltf(path, {}));  // leaves and comes back: still inside
  path = WriteAnimatedTriangle(dir, "../elsewhere.bin");
  std::ofstream(test::TempDir("gltf-escape-target") + "/../elsewhere.bin") << "x";
  EXPECT_THROW(io::ReadGltf(path, {}), Error);
}

// Variants of the animated triangle for the inputs content tools export.
namespace {
json Load(const std::string& path) { return json::parse(std::ifstream(path)); }
void Save(const std::string& path, const json& j) { std::ofstream(path) << j.dump(); }
std::string Message(const std::string& path) {
  try {
    io::ReadGltf(path, {});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Gltf, NoAnimationIsRefusedWithAMessage) {
  const std::string dir = test::TempDir("gltf-still");
  const std::string path = WriteAnimatedTriangle(dir);
  json j = Load(path);
  j.erase("animations");
  Save(path, j);
  EXPECT_NE(Message(path).find("no animation"), std::string::npos) << Message(path);
}

TEST(Gltf, RigidNodeAnimationBakesTheMovingMesh) {
  // The step clip only moves a node: every vertex moves with it.
  const std::string path = WriteAnimatedTriangle(test::TempDir("gltf-rigid"));
  io::GltfOptions o;
  o.clip = "step";
  o.fps = 4;
  const Animation a = io::ReadGltf(path, o);
  ASSERT_EQ(a.vertex_count, 3u);
  for (uint32_t f = 0; f < a.frame_count; ++f)
    for (uint32_t v = 1; v < 3; ++v)
      for (int c = 0; c < 3; ++c)  // the triangle's shape is rigid
        EXPECT_NEAR(a.Frame(f)[3 * v + c] - a.Frame(f)[c], a.Frame(0)[3 * v + c] - a.Frame(0)[c], 1e-6);
  EXPECT_NE(a.Frame(0)[1], a.Frame(a.frame_count - 1)[1]);
}

TEST(Gltf, FrameReaderSamplesARangeAsTheWholeBakeDoes) {
  // A windowed encode samples a glTF clip one window at a time; each range
  // must equal the same frames of the whole bake (the reference), and a
  // range past the end is refused.
  const std::string path = WriteAnimatedTriangle(test::TempDir("gltf-range"));
  io::GltfOptions g;
  g.clip = "cubic";
  g.fps = 8;
  const Animation whole = io::ReadGltf(path, g);
  ASSERT_GE(whole.frame_count, 6u);
  io::InputOptions in;
  in.clip = "cubic";
  in.fps = 8;
  io::FrameReader reader(path, in);
  EXPECT_EQ(reader.frame_count(), whole.frame_count);
  EXPECT_EQ(reader.vertex_count(), whole.vertex_count);
  const Animation range = reader.Read(3, 3);
  const size_t frame = size_t(whole.vertex_count) * 3;
  EXPECT_EQ(range.positions,
            std::vector<float>(whole.positions.begin() + 3 * frame, whole.positions.begin() + 6 * frame));
  EXPECT_EQ(range.triangles, whole.triangles);
  EXPECT_THROW(reader.Read(whole.frame_count - 1, 2), Error);
}

TEST(Gltf, PointAndLinePrimitivesAreSkippedOrRefused) {
  const std::string dir = test::TempDir("gltf-modes");
  const std::string path = WriteAnimatedTriangle(dir);
  json j = Load(path);
  for (int mode : {0, 1, 2, 3}) {  // POINTS, LINES, LINE_LOOP, LINE_STRIP
    j["meshes"][0]["primitives"][0]["mode"] = mode;
    Save(path, j);
    EXPECT_NE(Message(path).find("no triangle meshes"), std::string::npos) << mode << ": " << Message(path);
  }
  // Beside a triangle primitive, a line primitive is left out.
  j["meshes"][0]["primitives"][0]["mode"] = 4;
  j["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", 0}}}, {"mode", 1}});
  Save(path, j);
  EXPECT_EQ(io::ReadGltf(path, {}).vertex_count, 3u);
  // An unknown mode is not a triangle mode either.
  j["meshes"][0]["primitives"][0]["mode"] = 9;
  Save(path, j);
  EXPECT_FALSE(Message(path).empty());
}

TEST(Gltf, AHugeDurationIsRefusedBeforeSampling) {
  const std::string dir = test::TempDir("gltf-long");
  const std::string path = WriteAnimatedTriangle(dir);
  // Keyframe times 0 and 1e30 s (the accessor's max must say so too).
  std::vector<uint8_t> bin = io::ReadFileBytes(dir + "/t.bin");
  const float late = 1e30f;
  std::memcpy(bin.data() + 40, &late, 4);
  io::WriteFileAtomically(dir + "/t.bin", bin);
  json j = Load(path);
  j["accessors"][1]["max"] = {late};
  Save(path, j);
  EXPECT_NE(Message(path).find("would exceed"), std::string::npos) << Message(path);
}

// An accessor's count is checked against its bufferView before anything is
// allocated: 2e8 VEC3 over a 36-byte view was refused only after ~5 GB of
// doubles had been asked for (and touched).
TEST(Gltf, AccessorCountPastItsBufferIsRefusedBeforeAllocating) {
  const std::string dir = test::TempDir("gltf-count");
  const std::string path = WriteAnimatedTriangle(dir);
  json j = Load(path);
  j["accessors"][0]["count"] = 200000000;
  Save(path, j);
  struct rusage before, after;
  getrusage(RUSAGE_SELF, &before);
  const std::string message = Message(path);
  getrusage(RUSAGE_SELF, &after);
  EXPECT_NE(message.find("more than its bufferView holds"), std::string::npos) << message;
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 200 * 1024) << "KiB of peak growth";
  // A view that claims more bytes than its buffer has is no cover for a count.
  j = Load(path);
  j["bufferViews"][0]["byteLength"] = 1200000;  // the buffer has 144 bytes
  j["accessors"][0]["count"] = 100000;          // fits the view, not the buffer
  Save(path, j);
  EXPECT_NE(Message(path).find("reaches past the end of its buffer"), std::string::npos) << Message(path);
  // Nor is the absence of a view: zeros need no bytes, but a count must be plausible.
  j = Load(path);
  j["bufferViews"][0]["byteLength"] = 36;
  j["accessors"][0].erase("bufferView");
  j["accessors"][0]["count"] = 200000000;
  Save(path, j);
  EXPECT_NE(Message(path).find("no bufferView"), std::string::npos) << Message(path);
}

// The coordinate limit is applied to the declared counts before the mesh
// accessors are read: with a morph target whose accessor is broken, a bake
// over the limit names the limit (the broken accessor is never reached).
TEST(Gltf, CoordinateLimitIsCheckedBeforeReadingMeshes) {
  const std::string dir = test::TempDir("gltf-limit");
  const std::string path = WriteAnimatedTriangle(dir);
  json j = Load(path);
  // POSITION itself is broken where only reading it finds out (its sparse
  // indices name a missing view; the count checks pass), as is a target.
  j["accessors"][0]["sparse"] = {{"count", 1},
                                 {"indices", {{"bufferView", 99}, {"componentType", 5125}}},
                                 {"values", {{"bufferView", 0}}}};
  j["accessors"].push_back({{"bufferView", 99}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}});
  j["meshes"][0]["primitives"][0]["targets"] = json::array({{{"POSITION", j["accessors"].size() - 1}}});
  Save(path, j);
  io::GltfOptions small;
  small.clip = "step";
  small.max_coordinates = 8;  // 3 vertices x 3 x frames > 8
  try {
    io::ReadGltf(path, small);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("would exceed 8 coordinates"), std::string::npos) << e.what();
  }
  // Within the limit the same file reaches the broken accessor.
  small.max_coordinates = 4e9;
  try {
    io::ReadGltf(path, small);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bufferView index out of range"), std::string::npos) << e.what();
  }
}

// Index values are refused unless they are integers in range before any
// cast to an unsigned type: a FLOAT index of -1.0 (or 0.5) is an error, not
// undefined behaviour.
TEST(Gltf, NonIntegerOrNegativeIndicesAreRefused) {
  for (float bad : {-1.0f, 0.5f, 3.0f}) {
    SCOPED_TRACE(bad);
    const std::string dir = test::TempDir("gltf-index");
    const std::string path = WriteAnimatedTriangle(dir);
    std::vector<uint8_t> bin = io::ReadFileBytes(dir + "/t.bin");
    const size_t at = bin.size();
    const float indices[3] = {0.0f, 1.0f, bad};
    bin.resize(at + sizeof indices);
    std::memcpy(bin.data() + at, indices, sizeof indices);
    io::WriteFileAtomically(dir + "/t.bin", bin);
    json j = Load(path);
    j["buffers"][0]["byteLength"] = bin.size();
    j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", sizeof indices}});
    j["accessors"].push_back({{"bufferView", j["bufferViews"].size() - 1}, {"componentType", 5126}, {"count", 3},
                              {"type", "SCALAR"}});
    j["meshes"][0]["primitives"][0]["indices"] = j["accessors"].size() - 1;
    Save(path, j);
    EXPECT_NE(Message(path).find("primitive index"), std::string::npos) << Message(path);
    EXPECT_NE(Message(path).find("is not an integer in [0, 3)"), std::string::npos) << Message(path);
  }
}
