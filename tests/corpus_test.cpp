// Every ../shared/corpus entry: readers agree with the reference data, and
// the codec round trip meets its target with vertex order and triangles
// kept. Skipped, with a message, where the corpus is absent.
#include <cstdlib>
#include <filesystem>

#include "codec/enc/decode_animation.h"
#include "codec/enc/enc_topology.h"
#include "codec/enc/encoder.h"
#include "io/gltf_reader.h"
#include "io/input.h"
#include "io/obj_sequence.h"
#include "io/pc2.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using namespace mpca;

namespace {
std::string EntryPc2(const std::string& name) { return test::SharedCorpus() + "/" + name + "/" + name + ".pc2"; }
}  // namespace

class CorpusRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(CorpusRoundTrip, MeetsTargetAndKeepsOrder) {
  MPCA_REQUIRE_CORPUS();
  const std::string name = GetParam();
  Animation a = io::ReadAnimation(EntryPc2(name), {});
  for (double target : {0.5, 0.1}) {
    EncodeOptions o;
    o.target_error = target;
    EncodeResult r = Encode(a, o);
    Animation d = DecodeAnimation(r.bytes, name);
    ASSERT_EQ(d.vertex_count, a.vertex_count);
    ASSERT_EQ(d.frame_count, a.frame_count);
    ErrorReport e = MeasureError(a, d.positions.data());
    EXPECT_LE(e.kg_percent, target) << name;
    EXPECT_EQ(enc::CanonicalTriangles(d.triangles), enc::CanonicalTriangles(a.triangles)) << name;
    // Vertex order, against the input at the same index with a fixed bound
    // (not the codec's own maximum): every decoded vertex lies within 5 % of
    // the diagonal of its own input vertex in every frame, so a permutation
    // or a swap of vertices farther apart than that fails. (Nearest-vertex
    // checks do not hold here: split copies of a vertex are a float apart,
    // and at 0.5 % the error on dense meshes exceeds half the spacing.)
    EXPECT_LT(e.max_error_ratio, 0.05) << name;
    std::printf("[ corpus ] %-20s target %.1f%%: %8zu bytes, %.3f bpvf, K %u, KG %.4f%%, max/diag %.2e\n",
                name.c_str(), target, r.bytes.size(), Bpvf(r.bytes.size(), a.vertex_count, a.frame_count),
                r.components, e.kg_percent, e.max_error_ratio);
  }
}

// Time windows on every entry (the corpus has no long clip, so three
// windows are forced): the whole decoded sequence meets the target.
TEST_P(CorpusRoundTrip, InThreeWindowsMeetsTarget) {
  MPCA_REQUIRE_CORPUS();
  const std::string name = GetParam();
  Animation a = io::ReadAnimation(EntryPc2(name), {});
  if (a.frame_count < 3) GTEST_SKIP() << name << " has fewer than three frames";
  for (double target : {0.5, 0.1}) {
    EncodeOptions o;
    o.target_error = target;
    o.window = int((a.frame_count + 2) / 3);
    EncodeResult r = Encode(a, o);
    ASSERT_EQ(r.bytes[8], 3) << name << ": not a windowed file";
    EXPECT_TRUE(r.target_met) << name;
    const Animation d = DecodeAnimation(r.bytes, name);
    EXPECT_LE(MeasureError(a, d.positions.data()).kg_percent, target) << name;
    std::printf("[ windows] %-20s target %.1f%%: %8zu bytes in 3 windows, %.3f bpvf\n", name.c_str(), target,
                r.bytes.size(), Bpvf(r.bytes.size(), a.vertex_count, a.frame_count));
  }
}

// The list is read when the test program starts; without the corpus a
// single placeholder case reports the skip.
INSTANTIATE_TEST_SUITE_P(Entries, CorpusRoundTrip, ::testing::ValuesIn([] {
                           auto names = test::CorpusEntries();
                           if (names.empty()) names.push_back("absent");
                           return names;
                         }()));

struct GltfCase {
  const char* name;
  const char* file;
};

void PrintTo(const GltfCase& c, std::ostream* os) { *os << c.name; }

class GltfReference : public ::testing::TestWithParam<GltfCase> {};

TEST_P(GltfReference, MatchesTheThreeJsBakeAtEveryVertexOfEveryFrame) {
  MPCA_REQUIRE_CORPUS();
  const GltfCase c = GetParam();
  Animation reference = io::ReadPc2(EntryPc2(c.name));
  Animation a = io::ReadGltf(test::SharedCorpus() + "/" + c.name + "/" + c.file, {});
  ASSERT_EQ(a.vertex_count, reference.vertex_count);
  ASSERT_EQ(a.frame_count, reference.frame_count);
  ErrorReport e = MeasureError(reference, a.positions.data());
  EXPECT_LE(e.max_error_ratio, 1e-4) << c.name << ": max error " << e.max_error;
  // Topology agrees with the entry's OBJ (same faces, same vertex order).
  Animation with_obj = io::ReadAnimation(EntryPc2(c.name), {});
  EXPECT_EQ(enc::CanonicalTriangles(a.triangles), enc::CanonicalTriangles(with_obj.triangles));
}

INSTANTIATE_TEST_SUITE_P(Bakes, GltfReference,
                         ::testing::Values(GltfCase{"CesiumMan", "CesiumMan.glb"}, GltfCase{"Fox", "Fox.glb"},
                                           GltfCase{"RiggedSimple", "RiggedSimple.glb"},
                                           GltfCase{"AnimatedMorphSphere", "gltf/AnimatedMorphSphere.gltf"},
                                           GltfCase{"MorphStressTest", "gltf/MorphStressTest.gltf"},
                                           GltfCase{"AnimatedMorphCube", "gltf/AnimatedMorphCube.gltf"}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(ObjSequenceReader, HorseGallopArchiveEqualsItsPc2) {
  MPCA_REQUIRE_CORPUS();
  const std::string archive = test::SharedCorpus() + "/horse-gallop/horse-gallop.obj-seq.tar.xz";
  const std::string dir = test::TempDir("horse");
  const std::string cmd = "tar -xJf '" + archive + "' -C '" + dir + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  // The archive may hold the frames in a subfolder.
  std::string frames = dir;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".obj") { frames = e.path().parent_path().string(); break; }
  Animation seq = io::ReadObjSequence(frames);
  Animation pc2 = io::ReadPc2(EntryPc2("horse-gallop"));
  ASSERT_EQ(seq.vertex_count, pc2.vertex_count);
  ASSERT_EQ(seq.frame_count, pc2.frame_count);
  // Equal to float32 rounding of the OBJ's decimal text.
  double worst = 0;
  for (size_t i = 0; i < seq.positions.size(); ++i)
    worst = std::max(worst, std::abs(double(seq.positions[i]) - pc2.positions[i]) /
                                std::max(1.0, std::abs(double(pc2.positions[i]))));
  EXPECT_LE(worst, 1e-6);
}
