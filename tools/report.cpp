#include "tools/report.h"

#include <cstdio>

#include "codec/common/metrics.h"

namespace mpca::tools {
namespace {
double RawBytes(const EncodeSummary& s) { return double(s.vertices) * s.frames * 12.0; }
}  // namespace

nlohmann::json ToJson(const EncodeSummary& s) {
  const EncodeResult& r = s.result;
  nlohmann::json j;
  j["input"] = s.input;
  j["output"] = s.output;
  j["vertices"] = s.vertices;
  j["frames"] = s.frames;
  j["triangles"] = s.triangles;
  j["bytes"] = r.bytes.size();
  j["topology_bytes"] = r.topology_bytes;
  j["ratio_to_float32"] = RawBytes(s) / double(r.bytes.size());
  j["bpvf"] = Bpvf(r.bytes.size(), s.vertices, s.frames);
  j["components"] = r.components;
  j["method"] = r.method == Method::kPca ? "pca" : "motion";
  j["parts"] = r.parts.empty() ? 1 : r.parts.size();
  j["aligned"] = r.aligned;
  j["target_kg_percent"] = s.target_error;
  j["kg_percent"] = r.error.kg_percent;
  j["max_error"] = r.error.max_error;
  j["max_error_bbox_ratio"] = r.error.max_error_ratio;
  j["target_met"] = r.target_met;
  j["attempts"] = r.attempts;
  j["seconds"] = s.seconds;
  return j;
}

std::string ToText(const EncodeSummary& s) {
  const EncodeResult& r = s.result;
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "%s -> %s\n"
                "  vertices %u, frames %u, triangles %u\n"
                "  bytes %zu (connectivity %zu), ratio to float32 %.2f:1, %.3f bpvf\n"
                "  %s, %zu part%s, K %u bases%s, KG error %.4f %% (target %g %%%s), max error %.3g (%.3g of bbox diagonal)\n"
                "  %.3f s, %d encode-decode round%s\n",
                s.input.c_str(), s.output.c_str(), s.vertices, s.frames, s.triangles, r.bytes.size(),
                r.topology_bytes, RawBytes(s) / double(r.bytes.size()), Bpvf(r.bytes.size(), s.vertices, s.frames),
                r.method == Method::kPca ? "pca" : "motion", r.parts.empty() ? size_t(1) : r.parts.size(),
                r.parts.size() > 1 ? "s" : "", r.components, r.aligned ? ", aligned" : "", r.error.kg_percent, s.target_error,
                r.target_met ? ", met" : ", NOT MET", r.error.max_error, r.error.max_error_ratio, s.seconds,
                r.attempts, r.attempts == 1 ? "" : "s");
  return buf;
}

}  // namespace mpca::tools
