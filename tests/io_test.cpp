// Readers and writers: formats as their users write them, and bad files
// refused with a message naming the problem.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>

#include "codec/enc/baselines/baselines.h"
#include "io/file_util.h"
#include "io/input.h"
#include "io/obj.h"
#include "io/obj_sequence.h"
#include "io/pc2.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using namespace mpca;

namespace {
void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}
std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Pc2, WriteThenReadIsExact) {
  Animation a = test::SmallCreature();
  const std::string path = test::TempDir("pc2") + "/a.pc2";
  io::WritePc2(path, a);
  Animation b = io::ReadPc2(path);
  EXPECT_EQ(b.vertex_count, a.vertex_count);
  EXPECT_EQ(b.frame_count, a.frame_count);
  EXPECT_EQ(b.positions, a.positions);
}

TEST(Pc2, HeaderClaimingGigabytesIsRefused) {
  const std::string path = test::TempDir("pc2bomb") + "/bomb.pc2";
  std::string header(32, '\0');
  std::memcpy(&header[0], "POINTCACHE2", 12);
  int32_t v = 1, points = 100000000, samples = 1000;
  std::memcpy(&header[12], &v, 4);
  std::memcpy(&header[16], &points, 4);
  std::memcpy(&header[28], &samples, 4);
  WriteText(path, header + std::string(120, '\0'));
  std::string e = ErrorOf([&] { io::ReadPc2(path); });
  EXPECT_NE(e.find("claims"), std::string::npos) << e;
  WriteText(path, "not a cache at all, but long enough for a header");
  EXPECT_NE(ErrorOf([&] { io::ReadPc2(path); }).find("POINTCACHE2"), std::string::npos);
}

TEST(Obj, ReadsPolygonsNegativeIndicesAndSlashForms) {
  const std::string path = test::TempDir("obj") + "/m.obj";
  WriteText(path,
            "# comment\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\r\nvt 0 0\nvn 0 0 1\n"
            "f 1/1/1 2/1/1 3/1/1 4/1/1\nf -4//1 -2//1 -1//1\nv 5 5 5\n");
  io::ObjMesh m = io::ReadObj(path);
  EXPECT_EQ(m.vertex_count(), 5u);  // the last vertex is used by no face
  EXPECT_EQ(m.face_count, 2u);
  EXPECT_EQ(m.triangles, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 2, 3}));
}

TEST(Obj, BadFacesAreRefusedWithTheLine) {
  const std::string path = test::TempDir("objbad") + "/m.obj";
  WriteText(path, "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
  EXPECT_NE(ErrorOf([&] { io::ReadObj(path); }).find("vertex 3"), std::string::npos);
  WriteText(path, "v 0 0 0\nv 1 0 0\nf 1 2\n");
  EXPECT_NE(ErrorOf([&] { io::ReadObj(path); }).find(":3:"), std::string::npos);
}

TEST(FileNames, NaturalOrder) {
  EXPECT_TRUE(io::NaturalLess("2.obj", "10.obj"));
  EXPECT_FALSE(io::NaturalLess("10.obj", "2.obj"));
  EXPECT_TRUE(io::NaturalLess("frame_0009.obj", "frame_10.obj"));
  EXPECT_TRUE(io::NaturalLess("a.obj", "b.obj"));
}

TEST(ObjSequence, DirectoryAndPatternReadTheSameFrames) {
  Animation a = test::SmallCreature();
  const std::string dir = test::TempDir("seq");
  // Unpadded names so that only natural order gets them right.
  for (uint32_t f = 0; f < a.frame_count; ++f) io::WriteObjFrame(dir + "/" + std::to_string(f) + ".obj", a, f);
  Animation from_dir = io::ReadObjSequence(dir);
  Animation from_pattern = io::ReadObjSequence(dir + "/%d.obj");
  ASSERT_EQ(from_dir.frame_count, a.frame_count);
  EXPECT_EQ(from_dir.positions, a.positions);  // %.9g round-trips float32
  EXPECT_EQ(from_pattern.positions, a.positions);
  EXPECT_EQ(from_dir.triangles, a.triangles);
}

TEST(ObjSequence, MismatchedFrameIsNamed) {
  Animation a = test::SmallCreature();
  const std::string dir = test::TempDir("seqbad");
  for (uint32_t f = 0; f < 4; ++f) io::WriteObjFrame(dir + "/" + std::to_string(f) + ".obj", a, f);
  WriteText(dir + "/2.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  std::string e = ErrorOf([&] { io::ReadObjSequence(dir); });
  EXPECT_NE(e.find("frame 2"), std::string::npos) << e;
  EXPECT_NE(e.find("2.obj"), std::string::npos) << e;
}

TEST(ObjSequence, FrameReaderReadsOnlyTheFramesOfARange) {
  // A windowed encode reads one window of files at a time: a range equals
  // the input's frames, and a broken file outside it is not even opened
  // (so the sequence is never held whole); reading its range names it.
  Animation a = test::SmallCreature();
  ASSERT_GE(a.frame_count, 6u);
  const std::string dir = test::TempDir("seqwindow");
  for (uint32_t f = 0; f < a.frame_count; ++f) io::WriteObjFrame(dir + "/" + std::to_string(f) + ".obj", a, f);
  const uint32_t broken = a.frame_count - 1;
  WriteText(dir + "/" + std::to_string(broken) + ".obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  io::FrameReader reader(dir, {});
  EXPECT_EQ(reader.vertex_count(), a.vertex_count);
  EXPECT_EQ(reader.frame_count(), a.frame_count);
  EXPECT_EQ(reader.triangle_count(), a.triangle_count());
  const Animation range = reader.Read(2, 3);
  ASSERT_EQ(range.frame_count, 3u);
  const size_t frame = size_t(a.vertex_count) * 3;
  EXPECT_EQ(range.positions, std::vector<float>(a.positions.begin() + 2 * frame, a.positions.begin() + 5 * frame));
  EXPECT_EQ(range.triangles, a.triangles);
  const std::string e = ErrorOf([&] { reader.Read(broken - 1, 2); });
  EXPECT_NE(e.find("frame " + std::to_string(broken)), std::string::npos) << e;
}

TEST(Input, Pc2FindsTheObjBesideIt) {
  Animation a = test::SmallCreature();
  const std::string dir = test::TempDir("input");
  io::WritePc2(dir + "/c.pc2", a);
  EXPECT_NE(ErrorOf([&] { io::ReadAnimation(dir + "/c.pc2", {}); }).find("--topology"), std::string::npos);
  io::WriteObjFrame(dir + "/c.obj", a, 0);
  Animation b = io::ReadAnimation(dir + "/c.pc2", {});
  EXPECT_EQ(b.triangles, a.triangles);
  EXPECT_EQ(b.positions, a.positions);
}

TEST(Input, UnknownKindsAndMissingFilesAreNamed) {
  EXPECT_NE(ErrorOf([] { io::ReadAnimation("/nonexistent/x.pc2", {}); }).find("no such file"), std::string::npos);
  const std::string dir = test::TempDir("kinds");
  WriteText(dir + "/x.fbx", "x");
  EXPECT_NE(ErrorOf([&] { io::ReadAnimation(dir + "/x.fbx", {}); }).find("unknown input type"), std::string::npos);
}

TEST(AtomicFile, NothingIsLeftWhenWritingFails) {
  const std::string dir = test::TempDir("atomic");
  {
    io::AtomicFile out(dir + "/x.bin");
    out.stream() << "partial";
    // destroyed without Commit, as when an exception unwinds
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(Baselines, LosslessQuantizedAndDracoBaselines) {
  Animation a = test::SmallCreature();
  baselines::BaselineResult raw = baselines::Float32Zstd(a);
  EXPECT_EQ(raw.decoded.positions, a.positions);
  EXPECT_GT(raw.connectivity_bytes, 0u);
  for (int bits : {8, 12, 16}) {
    baselines::BaselineResult q = baselines::QuantizedDeltaFrames(a, bits);
    // Each component is within half a quantization step of the input.
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < a.positions.size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], a.positions[i]);
      hi[i % 3] = std::max(hi[i % 3], a.positions[i]);
    }
    for (size_t i = 0; i < a.positions.size(); ++i)
      ASSERT_LE(std::abs(q.decoded.positions[i] - a.positions[i]), 0.5001 * (hi[i % 3] - lo[i % 3]) / ((1 << bits) - 1) + 1e-6);
    EXPECT_LT(q.bytes, raw.bytes);
    // With I-frames every 7 frames the positions are the same, the stream larger.
    baselines::BaselineResult ip = baselines::QuantizedDeltaFrames(a, bits, 7);
    EXPECT_EQ(ip.decoded.positions, q.decoded.positions);
    EXPECT_GE(ip.bytes, q.bytes);
  }
  // Draco per frame: within half a step of its per-frame grid, vertex order kept.
  baselines::BaselineResult draco = baselines::DracoPerFrame(a, 12);
  double worst = 0;
  for (size_t i = 0; i < a.positions.size(); ++i) worst = std::max(worst, double(std::abs(draco.decoded.positions[i] - a.positions[i])));
  EXPECT_LT(worst, 4.0 * 1.0 / 4095 * 10);  // the creature spans under 10 units
  EXPECT_GT(draco.connectivity_bytes, 0u);
  EXPECT_LT(draco.bytes, raw.bytes);
}
