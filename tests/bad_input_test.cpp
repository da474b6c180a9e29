// Bad and degenerate input to the encoder and the readers: each gives a
// clear mpca::Error naming the problem, or a documented result that is
// checked here (README "Input"), and the tools never leave a partial file.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "codec/enc/decode_animation.h"
#include "codec/enc/enc_topology.h"
#include "codec/enc/encoder.h"
#include "codec/common/metrics.h"
#include "corpus/generator.h"
#include "io/file_util.h"
#include "io/input.h"
#include "io/obj.h"
#include "io/pc2.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using namespace mpca;

namespace {

// A w x w grid moving in a wave: the smallest animation with a surface.
Animation Grid(uint32_t w = 6, uint32_t frames = 8) {
  Animation a;
  a.vertex_count = w * w;
  a.frame_count = frames;
  a.triangles = corpus::GridTriangles(w);
  for (uint32_t f = 0; f < frames; ++f)
    for (uint32_t v = 0; v < a.vertex_count; ++v) {
      const float x = float(v % w), y = float(v / w);
      a.positions.insert(a.positions.end(), {x, y, 0.3f * std::sin(0.7f * x + 0.4f * f) * std::cos(0.5f * y)});
    }
  return a;
}

// Encodes, decodes, and checks what every accepted input must give back.
void ExpectRoundTrip(const Animation& a, const char* what) {
  SCOPED_TRACE(what);
  EncodeResult r;
  ASSERT_NO_THROW(r = Encode(a, {}));
  EXPECT_TRUE(r.target_met);
  const Animation back = DecodeAnimation(r.bytes, what);
  EXPECT_EQ(back.vertex_count, a.vertex_count);
  EXPECT_EQ(back.frame_count, a.frame_count);
  EXPECT_EQ(enc::CanonicalTriangles(back.triangles), enc::CanonicalTriangles(a.triangles));
  for (float p : back.positions) ASSERT_TRUE(std::isfinite(p));
  EXPECT_LE(MeasureError(a, back.positions.data()).kg_percent, 0.5 + 1e-9);
}

std::string ErrorOf(const Animation& a) {
  try {
    Encode(a, {});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(BadInput, NonFiniteCoordinatesAreNamed) {
  for (float bad : {std::nanf(""), INFINITY, -INFINITY}) {
    Animation a = Grid();
    a.positions[3 * (2 * a.vertex_count + 5) + 1] = bad;
    EXPECT_NE(ErrorOf(a).find("non-finite coordinate at frame 2, vertex 5"), std::string::npos) << ErrorOf(a);
  }
}

TEST(BadInput, EmptyAndInconsistentAnimationsAreNamed) {
  Animation empty;
  EXPECT_NE(ErrorOf(empty).find("no vertices"), std::string::npos);
  Animation no_frames = Grid();
  no_frames.frame_count = 0;
  no_frames.positions.clear();
  EXPECT_NE(ErrorOf(no_frames).find("no frames"), std::string::npos);
  Animation short_data = Grid();
  short_data.positions.pop_back();
  EXPECT_NE(ErrorOf(short_data).find("does not match"), std::string::npos);
  Animation missing_vertex = Grid();
  missing_vertex.triangles[7] = missing_vertex.vertex_count + 3;
  EXPECT_NE(ErrorOf(missing_vertex).find("face 2 uses vertex"), std::string::npos) << ErrorOf(missing_vertex);
}

TEST(BadInput, FramesWithDifferentVertexCountsAreNamed) {
  // A PC2 cache and an OBJ topology that disagree.
  const std::string dir = test::TempDir("bad-counts");
  Animation a = Grid(6), other = Grid(5);
  io::WritePc2(dir + "/a.pc2", a);
  io::WriteObjFrame(dir + "/a.obj", other, 0);
  try {
    io::ReadAnimation(dir + "/a.pc2", {});
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("36"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("25"), std::string::npos) << e.what();
  }
}

TEST(BadInput, FewFramesAndStillFramesEncode) {
  ExpectRoundTrip(Grid(6, 1), "one frame");
  ExpectRoundTrip(Grid(6, 2), "two frames");
  Animation still = Grid(6, 6);
  for (uint32_t f = 1; f < still.frame_count; ++f)
    std::copy(still.Frame(0), still.Frame(0) + 3 * still.vertex_count, still.Frame(f));
  ExpectRoundTrip(still, "all frames identical");
}

TEST(BadInput, DegenerateAndNonManifoldFacesAreKept) {
  Animation a = Grid();
  a.triangles.insert(a.triangles.end(), {0, 0, 1});          // repeated index
  a.triangles.insert(a.triangles.end(), {0, 1, 2});          // collinear: zero area
  a.triangles.insert(a.triangles.end(), {0, 1, 7});          // a third face on edge 0-1
  a.triangles.insert(a.triangles.end(), {1, 0, 8});          // and a fourth, reversed
  a.triangles.insert(a.triangles.end(), {3, 4, 9, 3, 4, 9}); // the same face twice
  ExpectRoundTrip(a, "degenerate and non-manifold faces");
}

TEST(BadInput, OneVertexAndPointClouds) {
  Animation one;
  one.vertex_count = 1;
  one.frame_count = 4;
  one.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 2};
  ExpectRoundTrip(one, "one vertex");
  Animation cloud = Grid();
  cloud.triangles.clear();
  ExpectRoundTrip(cloud, "no faces");
}

TEST(BadInput, HugeAndTinyCoordinates) {
  // The error target is relative, so units must not matter: the same
  // motion at 1e30 and 1e-30 (within float range, squares included in
  // double) encodes and meets it. None may be refused.
  for (float scale : {1e30f, 1e-30f, 1e20f, 1e-20f})
    for (const Animation& shape : {Grid(), test::MediumCreature()}) {
      Animation a = shape;
      for (float& p : a.positions) p *= scale;
      // Fails on a refusal (ASSERT_NO_THROW inside) as on a missed target.
      ExpectRoundTrip(a, scale > 1 ? "huge" : "tiny");
    }
}

TEST(BadInput, Pc2ClaimingMoreDataThanItHasIsRefusedBeforeReading) {
  const std::string dir = test::TempDir("bad-pc2");
  io::WritePc2(dir + "/a.pc2", Grid());
  std::vector<uint8_t> bytes = io::ReadFileBytes(dir + "/a.pc2");
  const int32_t points = 1 << 30, samples = 1 << 30;
  std::memcpy(bytes.data() + 16, &points, 4);
  std::memcpy(bytes.data() + 28, &samples, 4);
  io::WriteFileAtomically(dir + "/b.pc2", bytes);
  EXPECT_THROW(io::ReadPc2(dir + "/b.pc2"), Error);
}

// Counts whose byte size wraps 64 bits to exactly the file's size: the
// check must not pass, and the error must be mpca's own (not a
// std::length_error from the allocation that would follow).
TEST(BadInput, Pc2WhoseSizeWrapsIsRefusedWithAClearError) {
  const std::string dir = test::TempDir("wrap-pc2");
  std::vector<uint8_t> bytes(64, 0);
  std::memcpy(bytes.data(), "POINTCACHE2", 12);
  const int32_t version = 1, points = 842443544, samples = 1824726041;
  static_assert(uint64_t(842443544) * 1824726041 * 12 + 32 == 64, "the wrap this test is about");
  std::memcpy(bytes.data() + 12, &version, 4);
  std::memcpy(bytes.data() + 16, &points, 4);
  std::memcpy(bytes.data() + 28, &samples, 4);
  io::WriteFileAtomically(dir + "/w.pc2", bytes);
  try {
    io::ReadPc2(dir + "/w.pc2");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("842443544 points"), std::string::npos) << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an mpca::Error: " << e.what();
  }
}

// A face index past 32 bits must not wrap to a valid vertex (4294967297
// would be vertex 0 after a 32-bit cast).
TEST(BadInput, ObjFaceIndexPast32BitsIsRefused) {
  const std::string dir = test::TempDir("wrap-obj");
  for (const char* face : {"f 4294967297 2 3\n", "f 1 2 4294967298\n", "f 1 2 -4294967297\n"}) {
    const std::string text = std::string("v 0 0 0\nv 1 0 0\nv 0 1 0\n") + face;
    io::WriteFileAtomically(dir + "/w.obj", std::vector<uint8_t>(text.begin(), text.end()));
    EXPECT_THROW(io::ReadObj(dir + "/w.obj"), Error) << face;
  }
}

TEST(BadInput, ToolsLeaveNoPartialOutput) {
  const std::string dir = test::TempDir("bad-tools");
  Animation a = Grid();
  a.positions[10] = INFINITY;
  io::WritePc2(dir + "/inf.pc2", a);
  io::WriteObjFrame(dir + "/inf.obj", Grid(), 0);
  const std::string cmd = std::string(MPCA_TOOLS_DIR) + "/mpca-enc " + dir + "/inf.pc2 -o " + dir +
                          "/out.mpca 2>" + dir + "/err";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  EXPECT_FALSE(fs::exists(dir + "/out.mpca"));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_NE(e.path().extension(), ".partial") << e.path();
  std::ifstream err(dir + "/err");
  std::string line, extra;
  std::getline(err, line);
  EXPECT_NE(line.find("non-finite"), std::string::npos) << line;
  EXPECT_FALSE(std::getline(err, extra)) << "more than one line: " << extra;
}
