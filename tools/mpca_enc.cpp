// mpca-enc: encode an animated mesh into an .mpca file.
#include <CLI/CLI.hpp>
#include <chrono>
#include <memory>
#include <cstdio>
#include <filesystem>

#include "codec/enc/encoder.h"
#include "codec/enc/enc_windows.h"
#include "corpus/generator.h"
#include "io/file_util.h"
#include "io/input.h"
#include "tools/motion_flags.h"
#include "tools/report.h"
#include "tools/tool_common.h"

int main(int argc, char** argv) {
  using namespace mpca;
  CLI::App app{
      "mpca-enc: compress an animated mesh with fixed connectivity (PC2 + OBJ, OBJ sequence, glTF).\n"
      "Prints size, ratio, bits per vertex per frame and the KG error measured on its own output."};
  std::string input, output, topology, clip = "0";
  double target = 0.5, fps = 30.0;
  int bases = 0, level = 16;
  bool no_align = false, best_effort = false, json = false, quiet = false, verbose = false, force = false, demo = false;
  app.add_option("input", input, "input: .pc2, .gltf/.glb, .obj, a directory of .obj frames, or a pattern like frames/%04d.obj");
  app.add_option("-o,--output", output, "output .mpca file");
  auto* target_opt = app.add_option("--target-error", target, "target KG error in percent (default 0.5)")->check(CLI::Range(1e-6, 99.0));
  app.add_option("--bases", bases, "use exactly K PCA bases instead of choosing K for the target")->check(CLI::Range(1, 65535));
  app.add_option("--fps", fps, "frame rate: stored for PC2/OBJ input, sampling rate for glTF (default 30)")->check(CLI::Range(1e-3, 10000.0));
  app.add_option("--clip", clip, "glTF animation clip, by name or index (default 0)");
  app.add_option("--topology", topology, "OBJ with the faces of a PC2 input (default: the .obj beside it)");
  std::string align = "auto";
  int threads = 0;
  int window = -1;
  app.add_option("--window", window,
                 "frames per time window (a version 3 file; each window has its own parts, PCA and maps): "
                 "0 = the whole sequence; default: whole up to 1024 frames, else windows of up to 1024")
      ->check(CLI::Range(0, 1 << 24));
  app.add_option("--align", align,
                 "maps that remove global motion: auto (chosen by rate, per file and per part), none, similarity "
                 "(rotation, translation and scale), affine (default auto)")
      ->check(CLI::IsMember({"auto", "none", "similarity", "affine"}));
  app.add_flag("--no-align", no_align, "no alignment maps at all (same as --align none)");
  app.add_flag("--best-effort", best_effort,
               "write the file even when no file meeting the target was found (exit status 0, with a warning)");
  app.add_option("--threads", threads, "worker threads (default: all cores; the output is the same for any count)")
      ->check(CLI::Range(1, 256));
  std::string method = "motion";
  EncodeOptions defaults;
  int passes = defaults.passes, overlap = defaults.overlap;
  enc::MotionOptions motion;
  app.add_option("--method", method, "pca: single-pass PCA; motion: motion-based parts, each with its own PCA (default)")
      ->check(CLI::IsMember({"pca", "motion"}));
  app.add_option("--passes", passes, "motion: 2 = components and region growing, 3 = also split large parts (default 3)")
      ->check(CLI::Range(1, 3));
  app.add_option("--overlap", overlap, "motion: rings of shared, blended vertices on part borders (default 1)")
      ->check(CLI::Range(0, 8));
  tools::AddMotionFlags(app, motion, "motion: parts under this share of the vertices are fragments (default 0.05)");
  bool no_smooth = false;
  app.add_flag("--no-smooth-boundaries", no_smooth,
               "motion: skip the Eq. 6 smoothed-border candidate (default: tried, kept where its file is smaller)");
  bool exact_part_pca = false;
  app.add_flag("--exact-part-pca", exact_part_pca,
               "motion: solve every part's full PCA each time instead of one within a time subspace (the clip's, or "
               "for a part with its own maps, that of its first solve) (slower; for comparison)");
  bool no_mesh_prediction = false;
  app.add_flag("--no-mesh-prediction", no_mesh_prediction,
               "do not predict means and bases from their mesh neighbours (default: used where it is smaller, a "
               "version 4.0 to 8.0 file; with --no-rans too, a 1.0 or 2.0 file that decoders of mpca 0.3 read)");
  bool no_rans = false;
  app.add_flag("--no-rans", no_rans,
               "code residuals with zstd only, not rANS (default: rANS in every array where it is smaller, a version "
               "5.0 file)");
  bool no_map_references = false;
  app.add_flag("--no-map-references", no_map_references,
               "motion: code every part's maps on their own, not from an earlier part's (default: from the earlier part "
               "that predicts them best where PALN is smaller for it, a version 6.0 file)");
  bool no_table_references = false;
  app.add_flag("--no-table-references", no_table_references,
               "code every rANS array with its own frequency tables, not an earlier array's (default: an earlier "
               "array's of the same chunk where that is smaller, a version 7.0 file)");
  bool no_twins = false;
  app.add_flag("--no-twins", no_twins,
               "predict split copies of a vertex (UV seams) like any other vertex, not from their twin (default: "
               "from their twin, the rest over the welded mesh, where that is smaller, a version 8.0 file)");
  app.add_option("--zstd-level", level, "zstd level for the coefficient streams (default 16)")->check(CLI::Range(1, 22));
  app.add_flag("--json", json, "print the summary as one JSON object");
  app.add_flag("-q,--quiet", quiet, "print nothing on success");
  app.add_flag("-v,--verbose", verbose, "show progress even when stderr is not a terminal");
  app.add_flag("-f,--force", force, "overwrite an existing output file");
  app.add_flag("--demo", demo, "encode the built-in generated animation (no input needed)");
  (void)target_opt;
  CLI11_PARSE(app, argc, argv);

  return tools::RunTool("mpca-enc", [&] {
    if (demo && input.empty()) {
      input = "generated:creature";
      if (output.empty()) output = "demo.mpca";
    }
    if (input.empty()) throw Error("no input given (see --help)");
    tools::CheckOutputPath(output, input, force || demo);
    tools::Progress progress("mpca-enc", !quiet && (verbose || tools::StderrIsTerminal()));
    const auto start = std::chrono::steady_clock::now();
    progress("reading " + input);
    // Inputs are read a window at a time when the sequence is coded in
    // windows (PC2 and OBJ frames from their files, glTF sampled per
    // window), so memory follows the window, not the sequence length.
    std::unique_ptr<io::FrameReader> reader;
    Animation animation;
    if (demo && input == "generated:creature") {
      animation = corpus::GenerateCreature(corpus::DemoCreature());
    } else {
      io::InputOptions in;
      in.topology = topology;
      in.fps = fps;
      in.clip = clip;
      reader = std::make_unique<io::FrameReader>(input, in);
    }
    const uint32_t windowed =
        reader && reader->vertex_count() > 1 ? enc::ChooseWindow(reader->frame_count(), window) : 0;
    if (reader && !windowed) animation = reader->Read(0, reader->frame_count());
    EncodeOptions options;
    options.target_error = target;
    options.bases = bases;
    if (no_align && align != "auto" && align != "none") throw Error("--no-align contradicts --align " + align);
    options.align = no_align || align == "none" ? Alignment::kNone
                    : align == "similarity"      ? Alignment::kSimilarity
                    : align == "affine"          ? Alignment::kAffine
                                                 : Alignment::kAuto;
    options.threads = threads;
    options.window = window;
    options.method = method == "pca" ? Method::kPca : Method::kMotion;
    options.passes = passes;
    options.overlap = overlap;
    options.motion = motion;
    options.smooth_boundaries = !no_smooth;
    options.part_pca_subspace = !exact_part_pca;
    options.mesh_prediction = !no_mesh_prediction;
    options.rans_coding = !no_rans;
    options.map_references = !no_map_references;
    options.table_references = !no_table_references;
    options.twins = !no_twins;
    // Thresholds given by hand are used as given; otherwise the encoder
    // tries several decompositions and keeps the cheapest.
    for (const char* flag : {"--grow-threshold", "--grow-quantile", "--merge-threshold", "--min-part", "--complexity-threshold",
                             "--correlation-threshold", "--epsilon", "--split-fraction"})
      if (app.count(flag)) options.motion.adaptive = false;
    options.zstd_level = level;
    options.source_name = std::filesystem::path(input).filename().string();
    if (progress.enabled()) options.progress = [&](const std::string& s) { progress(s); };
    tools::EncodeSummary summary;
    summary.input = input;
    summary.output = output;
    summary.target_error = target;
    if (windowed) {
      summary.vertices = reader->vertex_count();
      summary.frames = reader->frame_count();
      summary.triangles = uint32_t(reader->triangle_count());
      summary.result = enc::EncodeWindows(
          reader->frame_count(), [&](uint32_t first, uint32_t count) { return reader->Read(first, count); },
          options, windowed);
    } else {
      summary.vertices = animation.vertex_count;
      summary.frames = animation.frame_count;
      summary.triangles = uint32_t(animation.triangle_count());
      summary.result = Encode(animation, options);
    }
    // A file that misses the error the user asked for is not written
    // unless asked: a silent miss is worse than no file.
    if (!summary.result.target_met && !best_effort) {
      char text[256];
      std::snprintf(text, sizeof text,
                    "no file meets the target: KG error %.4f %% is above %g %%%s; nothing written "
                    "(--best-effort writes it anyway)",
                    summary.result.error.kg_percent, target, bases ? " with --bases fixed (raise or drop it)" : "");
      throw Error(text);
    }
    io::WriteFileAtomically(output, summary.result.bytes);
    summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (json) std::printf("%s\n", tools::ToJson(summary).dump().c_str());
    else if (!quiet) std::printf("%s", tools::ToText(summary).c_str());
    if (!summary.result.target_met)  // only with --best-effort; shown even with -q
      std::fprintf(stderr, "mpca-enc: warning: KG error %.4f %% is above the target %g %% (--best-effort)\n",
                   summary.result.error.kg_percent, target);
    return 0;
  });
}
