// mpca-rd: rate-distortion sweeps of mpca's methods and of non-PCA
// baselines on the same inputs, in one run: rd.csv, rd.svg, summary.md.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "codec/enc/baselines/baselines.h"
#include "codec/enc/decode_animation.h"
#include "codec/enc/encoder.h"
#include "codec/common/version.h"
#include "format/container_reader.h"
#include "format/format_shared.h"
#include "io/file_util.h"
#include "io/input.h"
#include "mpca/mpca.h"
#include "codec/render/plot_canvas.h"
#include "codec/render/render.h"
#include "tools/tool_common.h"

namespace fs = std::filesystem;
using namespace mpca;

namespace {

struct Row {
  std::string input, method, target;
  size_t bytes = 0;
  double bpvf = 0, bpvf_geometry = 0, kg = 0, max_ratio = 0, encode_s = 0, decode_ms_per_frame = 0;
  std::string target_met = "-";  // 1 or 0 for mpca's methods, "-" for baselines (no target)
  std::string encoder = std::string("mpca ") + kVersionString;
};

// A miss is kept in the table (it happened) but never plotted or
// interpolated as if it were a point at its target.
bool Usable(const Row& r) { return r.target_met != "0"; }

const char* kHeader =
    "input,method,target,bytes,bpvf,bpvf_without_connectivity,kg_percent,max_error_bbox_ratio,encode_seconds,"
    "decode_ms_per_frame,target_met,encoder";

std::string Format(const Row& r) {
  char line[512];
  std::snprintf(line, sizeof line, "%s,%s,%s,%zu,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%s,%s", r.input.c_str(),
                r.method.c_str(), r.target.c_str(), r.bytes, r.bpvf, r.bpvf_geometry, r.kg, r.max_ratio, r.encode_s,
                r.decode_ms_per_frame, r.target_met.c_str(), r.encoder.c_str());
  return line;
}

std::vector<Row> ReadRows(const std::string& path) {
  std::vector<Row> rows;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return rows;  // absent or empty: start
  // Rows of another layout or another encoder version do not mix with new
  // ones: the user moves the old table away rather than losing it.
  if (line != kHeader) throw Error(path + ": written by another mpca-rd (its columns differ); move it away to start over");
  while (std::getline(in, line)) {
    std::stringstream s(line);
    Row r;
    std::string field;
    std::vector<std::string> f;
    while (std::getline(s, field, ',')) f.push_back(field);
    if (f.size() != 12) continue;
    r.input = f[0];
    r.method = f[1];
    r.target = f[2];
    r.bytes = size_t(std::stoull(f[3]));
    r.bpvf = std::stod(f[4]);
    r.bpvf_geometry = std::stod(f[5]);
    r.kg = std::stod(f[6]);
    r.max_ratio = std::stod(f[7]);
    r.encode_s = std::stod(f[8]);
    r.decode_ms_per_frame = std::stod(f[9]);
    r.target_met = f[10];
    r.encoder = f[11];
    if (r.encoder != Row().encoder)
      throw Error(path + ": has rows of " + r.encoder + ", this is " + Row().encoder + "; move it away to start over");
    rows.push_back(r);
  }
  return rows;
}

size_t TopologyBytes(const std::vector<uint8_t>& file) {
  size_t bytes = 0;
  format::WalkContainer(file.data(), file.size(), {}, nullptr,
                        [](void* ctx, const format::ChunkView& c) {
                          if (c.type == format::kChunkTopology)
                            *static_cast<size_t*>(ctx) = c.length + format::kChunkHeaderSize + format::kChunkTrailerSize;
                          return MPCA_OK;
                        },
                        &bytes);
  return bytes;
}

double DecodeMsPerFrame(const std::vector<uint8_t>& file) {
  mpca_decoder* d = nullptr;
  if (mpca_decoder_create(file.data(), file.size(), nullptr, nullptr, &d) != MPCA_OK) return NAN;
  mpca_info info;
  mpca_decoder_info(d, &info);
  std::vector<float> out(size_t(info.vertex_count) * 3);
  const auto start = std::chrono::steady_clock::now();
  for (uint32_t f = 0; f < info.frame_count; ++f) mpca_decoder_decode_frame(d, f, out.data(), 12, out.size() * 4);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  mpca_decoder_destroy(d);
  return ms / info.frame_count;
}

Row Measure(const std::string& input, const std::string& method, const std::string& target, const Animation& a,
            size_t bytes, size_t connectivity, const float* decoded, double encode_s, double decode_ms) {
  Row r;
  r.input = input;
  r.method = method;
  r.target = target;
  r.bytes = bytes;
  r.bpvf = Bpvf(bytes, a.vertex_count, a.frame_count);
  r.bpvf_geometry = Bpvf(bytes - connectivity, a.vertex_count, a.frame_count);
  ErrorReport e = MeasureError(a, decoded);
  r.kg = e.kg_percent;
  r.max_ratio = e.max_error_ratio;
  r.encode_s = encode_s;
  r.decode_ms_per_frame = decode_ms;
  return r;
}

// bpvf of `method` at KG `kg`, interpolated in log KG between the two
// nearest measured points; NAN outside the measured range.
double BpvfAt(const std::vector<Row>& rows, const std::string& input, const std::string& method, double kg) {
  std::vector<std::pair<double, double>> points;
  for (const Row& r : rows)
    if (r.input == input && r.method == method && r.kg > 0 && Usable(r)) points.push_back({std::log(r.kg), r.bpvf});
  std::sort(points.begin(), points.end());
  const double x = std::log(kg);
  for (size_t i = 0; i + 1 < points.size(); ++i)
    if (points[i].first <= x && x <= points[i + 1].first) {
      const double t = (x - points[i].first) / std::max(1e-12, points[i + 1].first - points[i].first);
      return points[i].second + t * (points[i + 1].second - points[i].second);
    }
  for (const Row& r : rows)  // a lossless method is at every error
    if (r.input == input && r.method == method && r.kg == 0) return r.bpvf;
  return NAN;
}

std::string Summary(const std::vector<Row>& rows, const std::vector<std::string>& inputs,
                    const std::vector<std::string>& methods) {
  std::string md = "# Rate-distortion summary\n\nbpvf (whole file) at equal KG error, interpolated between measured "
                   "points in log KG; in brackets the ratio to `pca` (lower is better).\n\n| input | method | bpvf @ 0.5 % | bpvf @ 0.1 % |\n|---|---|---|---|\n";
  char cell[64];
  for (const auto& in : inputs)
    for (const auto& m : methods) {
      md += "| " + in + " | " + m + " |";
      for (double kg : {0.5, 0.1}) {
        const double b = BpvfAt(rows, in, m, kg), p = BpvfAt(rows, in, "pca", kg);
        if (std::isnan(b)) std::snprintf(cell, sizeof cell, " — |");
        else if (std::isnan(p)) std::snprintf(cell, sizeof cell, " %.3f |", b);
        else std::snprintf(cell, sizeof cell, " %.3f (%.2f) |", b, b / p);
        md += cell;
      }
      md += "\n";
    }
  md += "\nRead bpvf as bits per vertex per frame (raw float32 is 96) and KG error as the error relative to the "
        "motion's spread, in percent (Karni & Gotsman 2004).\n";
  return md;
}

struct PlotSize {
  int width, height;
};
constexpr int kPanelW = 420, kPanelH = 320, kColumns = 2, kMargin = 60;

PlotSize PlotSizeFor(size_t inputs, size_t methods) {
  const int rows = int((inputs + kColumns - 1) / kColumns);
  return {kColumns * kPanelW, rows * kPanelH + 30 + 18 * int(methods)};
}

// One panel per input: bpvf across, KG error up (both log), a curve per method.
void DrawPlot(const std::vector<Row>& rows, const std::vector<std::string>& inputs,
              const std::vector<std::string>& methods, tools::Canvas& canvas) {
  using tools::Anchor;
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#7f7f7f"};
  char label[64];
  for (size_t p = 0; p < inputs.size(); ++p) {
    const int ox = int(p % kColumns) * kPanelW, oy = int(p / kColumns) * kPanelH;
    // Both axes logarithmic, in whole decades: mpca's curves sit near
    // 0.1-1 bpvf while the baselines reach tens.
    double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
    for (const Row& r : rows)
      if (r.input == inputs[p] && r.kg > 0 && r.bpvf > 0) {
        xmin = std::min(xmin, std::log10(r.bpvf));
        xmax = std::max(xmax, std::log10(r.bpvf));
        ymin = std::min(ymin, std::log10(r.kg));
        ymax = std::max(ymax, std::log10(r.kg));
      }
    if (!std::isfinite(xmin)) continue;
    xmin = std::floor(xmin);
    xmax = std::max(std::ceil(xmax), xmin + 1);
    ymin = std::floor(ymin);
    ymax = std::max(std::ceil(ymax), ymin + 1);
    const double w = kPanelW - kMargin - 15, h = kPanelH - kMargin - 30;
    auto X = [&](double lb) { return ox + kMargin + (lb - xmin) / (xmax - xmin) * w; };
    auto Y = [&](double lk) { return oy + 25 + (ymax - lk) / (ymax - ymin) * h; };
    canvas.Text(ox + kMargin, oy + 16, inputs[p], Anchor::kStart, true);
    for (double e = ymin; e <= ymax + 1e-9; e += 1) {  // decades of KG
      canvas.Line(X(xmin), Y(e), X(xmax), Y(e), "#dddddd", 1);
      std::snprintf(label, sizeof label, "%g", std::pow(10.0, e));
      canvas.Text(X(xmin) - 4, Y(e) + 4, label, Anchor::kEnd, false);
    }
    for (double e = xmin; e <= xmax + 1e-9; e += 1) {  // decades of bpvf
      canvas.Line(X(e), Y(ymin), X(e), Y(ymax), "#dddddd", 1);
      std::snprintf(label, sizeof label, "%g", std::pow(10.0, e));
      canvas.Text(X(e), Y(ymin) + 16, label, Anchor::kMiddle, false);
    }
    canvas.Box(X(xmin), Y(ymax), w, h, "#000000");
    canvas.Text(X((xmin + xmax) / 2), Y(ymin) + 32, "bpvf, bits per vertex per frame (log)", Anchor::kMiddle, false);
    canvas.Text(ox + 16, Y((ymin + ymax) / 2), "KG error % (log)", Anchor::kMiddle, false, true);
    for (size_t mi = 0; mi < methods.size(); ++mi) {
      std::vector<std::pair<double, double>> pts;
      for (const Row& r : rows)
        if (r.input == inputs[p] && r.method == methods[mi] && r.kg > 0 && r.bpvf > 0 && Usable(r))
          pts.push_back({std::log10(r.bpvf), std::log10(r.kg)});
      std::sort(pts.begin(), pts.end());
      for (auto& pt : pts) pt = {X(pt.first), Y(pt.second)};
      canvas.Polyline(pts, colours[mi % 8], 2);
    }
  }
  const double ly = PlotSizeFor(inputs.size(), methods.size()).height - 18.0 * methods.size() - 20;
  canvas.Text(10, ly, "methods", Anchor::kStart, true);
  for (size_t mi = 0; mi < methods.size(); ++mi) {
    canvas.Line(10, ly + 14 + 18 * mi, 40, ly + 14 + 18 * mi, colours[mi % 8], 3);
    canvas.Text(46, ly + 18 + 18 * mi, methods[mi], Anchor::kStart, false);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mpca-rd: rate-distortion sweeps of mpca's methods against single-pass PCA and non-PCA baselines,\n"
               "on the same inputs in one run. Writes DIR/rd.csv, DIR/rd.svg, DIR/rd.png and DIR/summary.md; rows already in\n"
               "DIR/rd.csv are kept and not measured again."};
  std::vector<std::string> inputs;
  std::string output;
  std::vector<double> targets = {2, 1, 0.5, 0.2, 0.1, 0.05};
  std::vector<std::string> methods = {"pca", "pca-affine", "motion", "motion3", "float32-zstd", "gltf-quantized16", "iframe-pframe", "draco-per-frame"};
  double fps = 30;
  std::string clip = "0";
  bool quiet = false;
  app.add_option("inputs", inputs, "input animations (as for mpca-enc)")->required();
  app.add_option("-o,--output", output, "output directory")->required();
  app.add_option("--targets", targets, "KG targets in percent for mpca's methods (default 2 1 0.5 0.2 0.1 0.05)");
  app.add_option("--methods", methods,
                 "pca (best single pass, alignment by rate), pca-affine (always aligned, as v0.3.0), motion (two passes), "
                 "motion3 (three passes), and the baselines float32-zstd, gltf-quantized16, "
                 "iframe-pframe, draco-per-frame");
  app.add_option("--fps", fps, "glTF sampling rate (default 30)");
  app.add_option("--clip", clip, "glTF clip (default 0)");
  app.add_flag("-q,--quiet", quiet, "no progress on stderr");
  CLI11_PARSE(app, argc, argv);

  return tools::RunTool("mpca-rd", [&] {
    const std::set<std::string> known = {"pca", "pca-affine", "motion", "motion3", "float32-zstd", "gltf-quantized16", "iframe-pframe",
                                         "draco-per-frame"};
    for (const auto& m : methods)
      if (!known.count(m)) throw Error("unknown method " + m + " (see --help)");
    fs::create_directories(output);
    const std::string csv = (fs::path(output) / "rd.csv").string();
    std::vector<Row> rows = ReadRows(csv);
    std::set<std::string> done;
    for (const Row& r : rows) done.insert(r.input + "|" + r.method + "|" + r.target);
    tools::Progress progress("mpca-rd", !quiet);
    std::vector<std::string> names;
    for (const auto& path : inputs) {
      const std::string name = fs::path(path).stem().string();
      names.push_back(name);
      io::InputOptions in;
      in.fps = fps;
      in.clip = clip;
      const Animation a = io::ReadAnimation(path, in);
      auto save = [&](const Row& r) {
        rows.push_back(r);
        done.insert(r.input + "|" + r.method + "|" + r.target);
        std::string text = std::string(kHeader) + "\n";
        for (const Row& row : rows) text += Format(row) + "\n";
        io::WriteFileAtomically(csv, std::vector<uint8_t>(text.begin(), text.end()));  // after every row: resumable
      };
      for (const auto& method : methods) {
        std::vector<std::string> points;
        if (method == "float32-zstd") points = {"lossless"};
        else if (method == "gltf-quantized16") points = {"q16"};
        else if (method == "iframe-pframe" || method == "draco-per-frame") points = {"q8", "q10", "q12", "q14", "q16"};
        else for (double t : targets) { char b[32]; std::snprintf(b, sizeof b, "%g", t); points.push_back(b); }
        for (const auto& point : points) {
          if (done.count(name + "|" + method + "|" + point)) continue;
          progress(name + ": " + method + " " + point);
          const auto start = std::chrono::steady_clock::now();
          if (point[0] == 'q' || point == "lossless") {
            // I-frames once a second at the sequence's rate, as engine caches seek.
            const int bits = point == "lossless" ? 0 : std::stoi(point.substr(1));
            const uint32_t interval = uint32_t(std::max(1.0, std::round(a.fps)));
            baselines::BaselineResult b = method == "float32-zstd"       ? baselines::Float32Zstd(a)
                                          : method == "gltf-quantized16" ? baselines::QuantizedDeltaFrames(a, bits)
                                          : method == "iframe-pframe"    ? baselines::QuantizedDeltaFrames(a, bits, interval)
                                                                         : baselines::DracoPerFrame(a, bits);
            const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            save(Measure(name, method, point, a, b.bytes, b.connectivity_bytes, b.decoded.positions.data(),
                         seconds - b.decode_seconds, 1000 * b.decode_seconds / a.frame_count));
            continue;
          }
          EncodeOptions o;
          o.target_error = std::stod(point);
          const bool single = method == "pca" || method == "pca-affine";
          o.method = single ? Method::kPca : Method::kMotion;
          o.passes = method == "motion" ? 2 : 3;
          // pca is the best single-pass file (alignment by rate, as the
          // default); pca-affine is v0.3.0's always-aligned single pass.
          if (method == "pca-affine") o.align = Alignment::kAffine;
          EncodeResult r = single ? EncodePca(a, o) : EncodeMotion(a, o);
          const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          Animation d = DecodeAnimation(r.bytes, name);
          Row row = Measure(name, method, point, a, r.bytes.size(), TopologyBytes(r.bytes), d.positions.data(), seconds,
                            DecodeMsPerFrame(r.bytes));
          row.target_met = row.kg <= o.target_error ? "1" : "0";
          if (row.target_met == "0") progress(name + ": " + method + " " + point + " missed its target (kept as a miss)");
          save(row);
        }
      }
    }
    const std::string md = Summary(rows, names, methods);
    io::WriteFileAtomically((fs::path(output) / "summary.md").string(), std::vector<uint8_t>(md.begin(), md.end()));
    const PlotSize size = PlotSizeFor(names.size(), methods.size());
    tools::SvgCanvas svg(size.width, size.height);
    DrawPlot(rows, names, methods, svg);
    const std::string svg_text = svg.Finish();
    io::WriteFileAtomically((fs::path(output) / "rd.svg").string(), std::vector<uint8_t>(svg_text.begin(), svg_text.end()));
    tools::RasterCanvas png(size.width, size.height);
    DrawPlot(rows, names, methods, png);
    tools::WritePng((fs::path(output) / "rd.png").string(), png.image());
    if (!quiet) std::printf("%s", md.c_str());
    return 0;
  });
}
