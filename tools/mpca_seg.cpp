// mpca-seg: the motion-based decomposition of an animation, as files and
// pictures: part ids per vertex, the parts with their vertices, borders and
// motion (parts.json), the coloured mesh (.ply, .glb with a vertex group per
// part), front, side and three-quarter views upright, a strip of frames
// across the clip, heat maps of motion complexity and similarity, and an
// index.html that shows them with an interactive view of parts.glb.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "codec/enc/enc_boundary.h"
#include "codec/enc/enc_mesh_graph.h"
#include "codec/enc/enc_segment.h"
#include "codec/enc/partition_metrics.h"
#include "io/file_util.h"
#include "io/input.h"
#include "codec/export/mesh_export.h"
#include "tools/motion_flags.h"
#include "codec/render/render.h"
#include "tools/seg_report.h"
#include "tools/tool_common.h"
#include "codec/render/views.h"

namespace fs = std::filesystem;

namespace {
constexpr double kSegMinPart = 0.02;
constexpr double kSegGrowQuantile = 0.3;
}  // namespace

int main(int argc, char** argv) {
  using namespace mpca;
  CLI::App app{"mpca-seg: decompose an animated mesh into parts that move alike and write the result as\n"
               "part ids, coloured meshes and PNG pictures."};
  std::string input, output, topology, clip = "0", labels, up_name = "auto";
  double fps = 30;
  int passes = 3, size = 800;
  bool json = false, quiet = false;
  enc::MotionOptions o;
  // Finer than the codec's default: a picture of the decomposition should
  // show every part that moves on its own (walker: ARI 0.76 against its
  // bones at 0.02, 0.54 at 0.05), while the codec merges parts that do not
  // pay for themselves. The grow threshold adapts to each mesh (the 0.3
  // quantile of its own similarities): a fixed 0.8 left horse-gallop in one
  // part and walker at ARI 0.76; at 0.3 the horse splits along its limbs
  // and walker reaches 0.91 (bench/seg_table.py).
  o.min_part_fraction = kSegMinPart;
  o.grow_quantile = kSegGrowQuantile;
  bool no_smooth = false;
  app.add_option("input", input, "input animation (as for mpca-enc)")->required();
  app.add_option("-o,--output", output, "output directory")->required();
  app.add_option("--passes", passes, "2 = components and region growing, 3 = also split large parts (default 3)")->check(CLI::Range(1, 3));
  tools::AddMotionFlags(app, o, "parts under this share of the vertices are fragments (default 0.02; mpca-enc: 0.05)");
  app.add_option("--labels", labels, "ground-truth part id per vertex (one per line): report ARI and NMI");
  app.add_option("--fps", fps, "glTF sampling rate (default 30)");
  app.add_option("--clip", clip, "glTF clip (default 0)");
  app.add_option("--topology", topology, "OBJ with the faces of a PC2 input");
  app.add_option("--size", size, "picture width and height in pixels (default 800)")->check(CLI::Range(64, 8192));
  app.add_option("--up", up_name, "the model's up axis in the pictures: auto (glTF +y; otherwise measured), x, y or z")
      ->check(CLI::IsMember({"auto", "x", "y", "z"}));
  app.add_flag("--no-smooth", no_smooth, "keep the borders region growing gives (default: Eq. 6 boundary smoothing)");
  app.add_flag("--json", json, "print the summary as one JSON object");
  app.add_flag("-q,--quiet", quiet, "print nothing on success");
  CLI11_PARSE(app, argc, argv);
  if (app.count("--grow-threshold") && !app.count("--grow-quantile")) o.grow_quantile = 0;  // the threshold as given

  return tools::RunTool("mpca-seg", [&] {
    io::InputOptions in;
    in.topology = topology;
    in.fps = fps;
    in.clip = clip;
    Animation a = io::ReadAnimation(input, in);
    if (io::SameFile(output, input)) throw Error(output + ": output would overwrite the input");
    std::error_code ec;
    if (fs::exists(output, ec) && !fs::is_directory(output, ec)) throw Error(output + ": exists and is not a directory");
    const enc::MeshGraph graph = enc::BuildWeldedGraph(a);
    enc::Segmentation seg = enc::Segment(a, graph, o, passes);
    const double border_before = enc::BorderLength(a, seg.part_of_vertex);
    if (!no_smooth) enc::SmoothBoundaries(a, graph, &seg);
    const double border_after = enc::BorderLength(a, seg.part_of_vertex);
    fs::create_directories(output);
    const fs::path dir(output);

    std::string ids;
    for (uint32_t p : seg.part_of_vertex) ids += std::to_string(p) + "\n";
    io::WriteFileAtomically((dir / "parts.txt").string(), std::vector<uint8_t>(ids.begin(), ids.end()));

    const std::vector<float> rest(a.positions.begin(), a.positions.begin() + std::ptrdiff_t(3 * size_t(a.vertex_count)));
    const std::string extension = fs::path(input).extension().string();
    const bool from_gltf = extension == ".gltf" || extension == ".glb";
    const int up = tools::UpAxisFromName(up_name, a, from_gltf);
    const std::vector<tools::Rgb> colour_of_part =
        tools::NeighbourDistinctColours(seg.part_of_vertex, a.triangles, seg.part_count);
    std::vector<tools::Rgb> part_colours(a.vertex_count), complexity(a.vertex_count);
    double max_complexity = 0;
    for (double c : seg.complexity) max_complexity = std::max(max_complexity, c);
    for (uint32_t v = 0; v < a.vertex_count; ++v) {
      part_colours[v] = colour_of_part[seg.part_of_vertex[v]];
      complexity[v] = tools::HeatColour(max_complexity > 0 ? seg.complexity[v] / max_complexity : 0);
    }
    tools::WriteColouredPly((dir / "parts.ply").string(), rest, a.triangles, part_colours);
    tools::WriteColouredGlb((dir / "parts.glb").string(), rest, a.triangles, part_colours, seg.part_of_vertex);
    io::WriteFileAtomically((dir / "parts.json").string(), tools::PartsJson(a, seg, up));

    const auto views = tools::UprightViews(rest, up);
    tools::WritePng((dir / "parts-front.png").string(), tools::Render(rest, a.triangles, part_colours, views[0], size, size));
    tools::WritePng((dir / "parts-side.png").string(), tools::Render(rest, a.triangles, part_colours, views[1], size, size));
    tools::WritePng((dir / "parts-three-quarter.png").string(),
                    tools::Render(rest, a.triangles, part_colours, views[2], size, size));
    tools::WritePng((dir / "complexity.png").string(), tools::Render(rest, a.triangles, complexity, views[0], size, size));
    // Six frames across the clip, one scale: the parts moving.
    std::vector<std::vector<float>> strip;
    const uint32_t shown = std::min<uint32_t>(6, a.frame_count);
    for (uint32_t k = 0; k < shown; ++k) {
      const uint32_t f = shown > 1 ? uint32_t(std::lround(double(k) * (a.frame_count - 1) / (shown - 1))) : 0;
      strip.emplace_back(a.Frame(f), a.Frame(f) + 3 * size_t(a.vertex_count));
    }
    tools::WritePng((dir / "frames.png").string(),
                    tools::RenderStrip(strip, a.triangles, part_colours, views[2], std::max(64, size / 3)));
    io::WriteFileAtomically((dir / "index.html").string(), tools::IndexHtml(input, seg.part_count, "xyz"[up]));

    // Similarity per mesh edge, between the welded groups it joins, scaled
    // from the 1st percentile (blue) to 1 (red).
    std::map<std::pair<uint32_t, uint32_t>, double> similarity;
    for (uint32_t x = 0; x < seg.analysis.neighbours.size(); ++x)
      for (size_t e = 0; e < seg.analysis.neighbours[x].size(); ++e)
        similarity[{x, seg.analysis.neighbours[x][e]}] = seg.analysis.similarity[x][e];
    std::vector<double> values;
    for (const auto& kv : similarity) values.push_back(kv.second);
    std::sort(values.begin(), values.end());
    const double low = values.empty() ? 0 : values[values.size() / 100];
    std::vector<tools::EdgeColour> edges;
    for (size_t t = 0; t + 2 < a.triangles.size(); t += 3)
      for (int k = 0; k < 3; ++k) {
        const uint32_t va = a.triangles[t + size_t(k)], vb = a.triangles[t + size_t((k + 1) % 3)];
        auto it = similarity.find({graph.group_of[va], graph.group_of[vb]});
        if (it == similarity.end()) continue;
        edges.push_back({va, vb, tools::HeatColour(low < 1 ? (it->second - low) / (1 - low) : 1)});
      }
    std::vector<tools::Rgb> grey(a.vertex_count, tools::Rgb{200, 200, 200});
    tools::WritePng((dir / "similarity.png").string(), tools::Render(rest, a.triangles, grey, views[0], size, size, edges));

    nlohmann::json summary;
    summary["input"] = input;
    summary["vertices"] = a.vertex_count;
    summary["welded_vertices"] = graph.group_count();
    summary["components"] = graph.component_count;
    summary["analysis_bases"] = seg.analysis.analysis_bases;
    summary["parts"] = seg.part_count;
    summary["up"] = std::string(1, "xyz"[up]);
    summary["border_length_grown"] = border_before;  // cut edge length / sqrt(area), before smoothing
    summary["border_length"] = border_after;
    std::vector<size_t> sizes(seg.part_count, 0);
    for (uint32_t p : seg.part_of_vertex) ++sizes[p];
    summary["part_sizes"] = sizes;
    if (!labels.empty()) {
      std::ifstream lf(labels);
      if (!lf) throw Error(labels + ": cannot open");
      std::vector<uint32_t> truth;
      for (long v; lf >> v;) truth.push_back(uint32_t(v));
      if (truth.size() != a.vertex_count)
        throw Error(labels + ": has " + std::to_string(truth.size()) + " labels for " + std::to_string(a.vertex_count) + " vertices");
      summary["ari"] = AdjustedRandIndex(truth, seg.part_of_vertex);
      summary["nmi"] = NormalizedMutualInformation(truth, seg.part_of_vertex);
    }
    if (json) {
      std::printf("%s\n", summary.dump().c_str());
    } else if (!quiet) {
      std::printf("%s: %u vertices (%zu welded, %u components), %u parts -> %s\n", input.c_str(), a.vertex_count,
                  graph.group_count(), graph.component_count, seg.part_count, output.c_str());
      if (summary.contains("ari"))
        std::printf("  against %s: ARI %.3f, NMI %.3f\n", labels.c_str(), summary["ari"].get<double>(), summary["nmi"].get<double>());
    }
    return 0;
  });
}
