// mpca-dec's glTF export as a glTF runtime sees it: mpca's own glTF reader
// (an implementation of the glTF animation, morph and skinning rules that
// shares no code with the exporter) plays the exported file, and every
// frame must match the mpca decoder. tests/js runs the same check with
// three.js and the Khronos validator.
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "codec/enc/decode_animation.h"
#include "codec/enc/encoder.h"
#include "codec/common/metrics.h"
#include "io/file_util.h"
#include "io/gltf_reader.h"
#include "io/input.h"
#include "tests/test_support.h"
#include "codec/export/gltf_export.h"

using namespace mpca;

namespace {

// Largest vertex error of the exported file played by the glTF reader, over
// the decoded sequence's bounding-box diagonal.
double PlayedError(const std::vector<uint8_t>& file, const std::string& glb) {
  const Animation decoded = DecodeAnimation(file, "file");
  io::GltfOptions options;
  options.fps = decoded.fps;
  const Animation played = io::ReadGltf(glb, options);
  EXPECT_EQ(played.vertex_count, decoded.vertex_count);
  EXPECT_EQ(played.frame_count, decoded.frame_count);
  EXPECT_EQ(played.triangles, decoded.triangles);  // vertex order and faces kept
  if (played.frame_count != decoded.frame_count || played.vertex_count != decoded.vertex_count) return 1e9;
  double worst = 0;
  for (size_t i = 0; i < decoded.positions.size(); ++i)
    worst = std::max(worst, std::abs(double(played.positions[i]) - decoded.positions[i]));
  return worst / BoundingDiagonal(decoded);
}

nlohmann::json GlbJson(const std::string& path) {
  const std::vector<uint8_t> b = io::ReadFileBytes(path);
  const uint32_t length = b[12] | b[13] << 8 | b[14] << 16 | uint32_t(b[15]) << 24;
  return nlohmann::json::parse(b.begin() + 20, b.begin() + 20 + length);
}

struct Case {
  const char* name;
  std::vector<uint8_t> (*file)();
};

std::vector<uint8_t> ReleasedV1() {
  return io::ReadFileBytes(std::string(MPCA_SOURCE_DIR) + "/corpus/conformance/creature-v1.0.mpca");
}
std::vector<uint8_t> ReleasedV2() {
  return io::ReadFileBytes(std::string(MPCA_SOURCE_DIR) + "/corpus/conformance/creature-medium-v2.0.mpca");
}
std::vector<uint8_t> UnalignedPca() {
  EncodeOptions o;
  o.method = Method::kPca;
  o.align = Alignment::kNone;
  return Encode(test::SmallCreature(), o).bytes;
}

class Export : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(Export, EveryFramePlaysAsDecoded) {
  const std::vector<uint8_t> file = GetParam().file();
  const std::string dir = test::TempDir("gltf-export");
  for (bool quantize : {false, true}) {
    const std::string glb = dir + "/" + GetParam().name + (quantize ? "-q" : "") + ".glb";
    tools::GltfExportOptions options;
    options.quantize = quantize;
    const tools::GltfExportReport r = tools::ExportGltf(file, glb, options);
    EXPECT_LT(r.keyframe_error, quantize ? 1e-5 : 1e-6);
    EXPECT_LT(PlayedError(file, glb), 1e-4) << glb;
    const nlohmann::json j = GlbJson(glb);
    EXPECT_EQ(j.contains("extensionsRequired"), quantize);
  }
}

INSTANTIATE_TEST_SUITE_P(Files, Export,
                         ::testing::Values(Case{"released_v1", ReleasedV1}, Case{"released_v2", ReleasedV2},
                                           Case{"unaligned", UnalignedPca}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(GltfExport, PartsBecomeSparseTargetsOverTheirVertices) {
  const std::vector<uint8_t> file = ReleasedV2();
  const std::string glb = test::TempDir("gltf-sparse") + "/parts.glb";
  const tools::GltfExportReport r = tools::ExportGltf(file, glb, {});
  const nlohmann::json j = GlbJson(glb);
  const auto& targets = j["meshes"][0]["primitives"][0]["targets"];
  ASSERT_EQ(targets.size(), r.morph_targets);
  EXPECT_GT(r.joints, 1u);  // parts with their own maps: one joint each
  size_t sparse = 0;
  for (const auto& t : targets) {
    const auto& a = j["accessors"][t["POSITION"].get<size_t>()];
    if (a.contains("sparse")) {
      ++sparse;
      EXPECT_LT(a["sparse"]["count"].get<uint32_t>(), a["count"].get<uint32_t>());
    }
  }
  EXPECT_GT(sparse, 0u);
}

// Blender's importer clamps each shape key's value to a slider range it sets
// from the first keyframe: never narrower than [0, 1], so every animated
// weight must stay in [0, 1] (tests/blender plays the files in Blender).
TEST(GltfExport, MorphWeightsStayInZeroToOne) {
  const std::string dir = test::TempDir("gltf-weights");
  for (bool quantize : {false, true}) {
    const std::string glb = dir + (quantize ? "/q.glb" : "/f.glb");
    tools::GltfExportOptions options;
    options.quantize = quantize;
    tools::ExportGltf(ReleasedV2(), glb, options);
    const std::vector<uint8_t> b = io::ReadFileBytes(glb);
    const nlohmann::json j = GlbJson(glb);
    const uint32_t json_length = b[12] | b[13] << 8 | b[14] << 16 | uint32_t(b[15]) << 24;
    const uint8_t* bin = b.data() + 20 + json_length + 8;
    size_t checked = 0;
    for (const auto& c : j["animations"][0]["channels"]) {
      if (c["target"]["path"] != "weights") continue;
      const auto& a = j["accessors"][j["animations"][0]["samplers"][c["sampler"].get<size_t>()]["output"].get<size_t>()];
      const auto& v = j["bufferViews"][a["bufferView"].get<size_t>()];
      const size_t offset = v.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0));
      for (size_t i = 0; i < a["count"].get<size_t>(); ++i, ++checked) {
        float w;
        std::memcpy(&w, bin + offset + 4 * i, 4);
        EXPECT_GE(w, 0.0f);
        EXPECT_LE(w, 1.0f);
      }
    }
    EXPECT_GT(checked, 0u);
    for (const auto& w : j["meshes"][0]["weights"]) EXPECT_TRUE(w.get<float>() >= 0 && w.get<float>() <= 1);
    if (quantize)  // integer SHORT targets: the scale is in the weights, not the normalization
      for (const auto& t : j["meshes"][0]["primitives"][0]["targets"])
        EXPECT_FALSE(j["accessors"][t["POSITION"].get<size_t>()].value("normalized", false));
  }
}

TEST(GltfExport, QuantizedTargetsAreSmaller) {
  const std::vector<uint8_t> file = ReleasedV2();
  const std::string dir = test::TempDir("gltf-quantized");
  tools::GltfExportOptions q;
  q.quantize = true;
  EXPECT_LT(tools::ExportGltf(file, dir + "/q.glb", q).bytes, tools::ExportGltf(file, dir + "/f.glb", {}).bytes);
}

TEST(GltfExport, RefusesACorruptFileWithoutWritingOutput) {
  std::vector<uint8_t> file = ReleasedV1();
  file[file.size() / 2] ^= 0x40;
  const std::string glb = test::TempDir("gltf-corrupt") + "/out.glb";
  EXPECT_THROW(tools::ExportGltf(file, glb, {}), Error);
  EXPECT_FALSE(std::ifstream(glb).good());
}

// CesiumMan's parts have their own maps and share border vertices: the
// blended vertices need correction targets to stay exact.
TEST(GltfExport, BlendedVerticesAcrossJointsStayExact) {
  MPCA_REQUIRE_CORPUS();
  io::InputOptions in;
  const Animation a = io::ReadAnimation(test::SharedCorpus() + "/CesiumMan/CesiumMan.glb", in);
  const std::vector<uint8_t> file = Encode(a, {}).bytes;
  const std::string glb = test::TempDir("gltf-cesium") + "/cesium.glb";
  const tools::GltfExportReport r = tools::ExportGltf(file, glb, {});
  EXPECT_GT(r.joints, 1u);
  EXPECT_GT(r.correction_targets, 0u);
  EXPECT_LT(r.keyframe_error, 2e-5);
  EXPECT_LT(PlayedError(file, glb), 1e-4);

  // Capped, the export keeps fewer corrections and reports what is left.
  tools::GltfExportOptions capped;
  capped.max_correction_targets = 2;
  const tools::GltfExportReport c = tools::ExportGltf(file, glb, capped);
  EXPECT_EQ(c.correction_targets, 2u);
  EXPECT_GT(c.keyframe_error, r.keyframe_error);
  EXPECT_NEAR(PlayedError(file, glb), c.keyframe_error, 0.05 * c.keyframe_error + 1e-6);
}
