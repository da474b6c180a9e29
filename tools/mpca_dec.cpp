// mpca-dec: decode an .mpca file into a PC2 point cache, OBJ frames, or a
// glTF binary with morph-target animation.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>

#include "codec/enc/decode_animation.h"
#include "io/file_util.h"
#include "io/obj.h"
#include "io/obj_sequence.h"
#include "io/pc2.h"
#include "mpca/mpca.h"
#include "codec/export/gltf_export.h"
#include "tools/tool_common.h"

namespace fs = std::filesystem;

namespace {

struct FrameRange {
  uint32_t first = 0, end = 0;  // [first, end)
};

// "A:B" is frames A to B-1; either side may be left out; "A" alone is one frame.
FrameRange ParseRange(const std::string& text, uint32_t frames) {
  FrameRange r{0, frames};
  if (text.empty()) return r;
  auto number = [&](const std::string& s, uint32_t fallback) -> uint32_t {
    if (s.empty()) return fallback;
    size_t used = 0;
    unsigned long v = 0;
    try { v = std::stoul(s, &used); } catch (...) { used = 0; }
    if (used != s.size() || s[0] == '-') throw mpca::Error("--frames " + text + ": not A:B with whole numbers");
    return uint32_t(std::min<unsigned long>(v, frames + 1ul));
  };
  size_t colon = text.find(':');
  if (colon == std::string::npos) {
    r.first = number(text, 0);
    r.end = r.first + 1;
  } else {
    r.first = number(text.substr(0, colon), 0);
    r.end = number(text.substr(colon + 1), frames);
  }
  if (r.first >= r.end || r.end > frames)
    throw mpca::Error("--frames " + text + ": outside the file's " + std::to_string(frames) + " frames");
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mpca;
  CLI::App app{"mpca-dec: decode an .mpca file to a PC2 point cache (with its .obj topology), to OBJ frames, "
               "or to a glTF binary (.glb) whose morph targets and animation play the compressed file in any glTF runtime."};
  std::string input, output, frames_text;
  bool force = false, quantize = false;
  app.add_option("input", input, "input .mpca file")->required();
  app.add_option("-o,--output", output,
                 "OUT.pc2 (writes OUT.obj beside it), OUT.glb, a directory for NNNN.obj frames, or a pattern like frames/%04d.obj")
      ->required();
  app.add_option("--frames", frames_text, "decode only frames A:B (A inclusive, B exclusive; either may be omitted)");
  app.add_flag("-f,--force", force, "overwrite existing output files");
  app.add_flag("--quantize", quantize, ".glb: morph targets as 16-bit integers (KHR_mesh_quantization)");
  uint32_t max_corrections = tools::GltfExportOptions().max_correction_targets;
  app.add_option("--max-corrections", max_corrections,
                 ".glb: at most N morph targets correcting vertices blended across joints (the rest of the error is reported)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  return tools::RunTool("mpca-dec", [&] {
    std::vector<uint8_t> bytes = io::ReadFileBytes(input);
    std::string ext = fs::path(output).extension().string();
    for (auto& c : ext) c = char(::tolower(c));
    if (ext == ".glb") {
      if (!frames_text.empty()) throw Error("--frames: a .glb holds the whole animation");
      tools::CheckOutputPath(output, input, force);
      tools::GltfExportOptions options;
      options.quantize = quantize;
      options.max_correction_targets = max_corrections;
      const tools::GltfExportReport r = tools::ExportGltf(bytes, output, options);
      std::printf("%s: %u morph targets (%u correcting blended joints), %s, %zu bytes\n", output.c_str(),
                  r.morph_targets, r.correction_targets,
                  r.joints ? (std::to_string(r.joints) + "-joint skin").c_str() : r.shear ? "affine as two nodes" : "one node",
                  r.bytes);
      std::printf("glTF vs mpca: max error %.2e of the bbox diagonal at frames, %.2e half-way between frames\n",
                  r.keyframe_error, r.between_error);
      return 0;
    }
    if (quantize) throw Error("--quantize applies to .glb output only");
    // The frame count comes from the header alone; then only the requested
    // frames are reconstructed.
    mpca_decoder* raw = nullptr;
    mpca_status s = mpca_decoder_create(bytes.data(), bytes.size(), nullptr, nullptr, &raw);
    if (s != MPCA_OK) throw Error(input + ": " + mpca_status_string(s));
    mpca_info info;
    mpca_decoder_info(raw, &info);
    mpca_decoder_destroy(raw);
    const FrameRange range = ParseRange(frames_text, info.frame_count);
    const Animation a = DecodeAnimation(bytes, input, range.first, range.end - range.first);

    if (ext == ".pc2") {
      const std::string topology = fs::path(output).replace_extension(".obj").string();
      tools::CheckOutputPath(output, input, force);
      tools::CheckOutputPath(topology, input, force);
      io::WritePc2(output, a, range.first);
      io::WriteObjFrame(topology, a, 0);
    } else if (io::IsFramePattern(output) || ext.empty()) {
      if (!io::IsFramePattern(output) && fs::exists(output) && !fs::is_directory(output))
        throw Error(output + ": exists and is not a directory");
      io::WriteObjSequence(output, a, range.first);
    } else {
      throw Error(output + ": unknown output type (expected .pc2, .glb, a directory, or a %d pattern)");
    }
    return 0;
  });
}
