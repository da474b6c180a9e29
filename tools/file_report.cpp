// What mpca-info reports about a file: the chunk table as walked (CRC
// state per chunk, even past a bad one), metadata, and what the decoder
// makes of the whole file. Split from the tool so that the fuzzer drives
// exactly this parser.
#include "tools/file_report.h"

#include <cstdio>
#include <cstdlib>
#include <memory>

#include "codec/common/animation.h"
#include "format/byte_reader.h"
#include "format/container_reader.h"
#include "format/format_shared.h"
#include "format/metadata.h"
#include "mpca/mpca.h"

namespace mpca::tools {
namespace {

struct Listing {
  std::vector<mpca::format::ChunkView> chunks;
};

mpca_status Record(void* context, const mpca::format::ChunkView& chunk) {
  static_cast<Listing*>(context)->chunks.push_back(chunk);
  return MPCA_OK;
}

const char* TopologyName(uint8_t coder) {
  switch (coder) {
    case mpca::format::kTopologyNone: return "none";
    case mpca::format::kTopologyDracoSequential: return "draco-sequential";
    case mpca::format::kTopologyDracoEdgebreaker: return "draco-edgebreaker+ids";
  }
  return "unknown";
}

}  // namespace

nlohmann::json DescribeFile(const std::vector<uint8_t>& bytes, const std::string& name) {
  Listing listing;
  format::WalkOptions walk;
  walk.stop_on_bad_crc = false;
  format::ContainerVersion version;
  mpca_status framing = format::WalkContainer(bytes.data(), bytes.size(), walk, &version, Record, &listing);
  if (framing == MPCA_ERROR_NOT_MPCA || framing == MPCA_ERROR_UNSUPPORTED_VERSION ||
      (listing.chunks.empty() && framing != MPCA_OK))
    throw Error(name + ": " + mpca_status_string(framing) +
                (framing == MPCA_ERROR_UNSUPPORTED_VERSION ? " " + std::to_string(version.major) : ""));

  mpca_decoder* raw = nullptr;
  mpca_status decode = mpca_decoder_create(bytes.data(), bytes.size(), nullptr, nullptr, &raw);
  std::unique_ptr<mpca_decoder, void (*)(mpca_decoder*)> decoder(raw, mpca_decoder_destroy);

  nlohmann::json j;
  j["file"] = name;
  j["bytes"] = bytes.size();
  j["version"] = std::to_string(version.major) + "." + std::to_string(version.minor);
  j["valid"] = decode == MPCA_OK;
  j["status"] = mpca_status_string(decode);
  nlohmann::json chunks = nlohmann::json::array();
  nlohmann::json meta = nlohmann::json::object();
  for (const auto& c : listing.chunks) {
    char type_name[5];
    format::FourCCName(c.type, type_name);
    chunks.push_back({{"type", type_name}, {"offset", c.offset}, {"payload_bytes", c.length},
                      {"chunk_bytes", c.length + format::kChunkHeaderSize + format::kChunkTrailerSize},
                      {"critical", (c.flags & format::kChunkFlagCritical) != 0}, {"crc_ok", c.crc_ok}});
    if (c.type == format::kChunkMetadata && c.crc_ok) {
      std::vector<std::pair<std::string, std::string>> entries;
      format::ParseMetadata(c.payload, c.length, &entries);
      for (auto& [k, v] : entries) meta[k] = v;
    }
    if (c.type == format::kChunkTopology && c.length > 0) j["topology_coder"] = TopologyName(c.payload[0]);
  }
  j["chunks"] = chunks;
  j["metadata"] = meta;
  if (decoder) {
    mpca_info info;
    mpca_decoder_info(decoder.get(), &info);
    j["vertices"] = info.vertex_count;
    j["triangles"] = info.triangle_count;
    j["frames"] = info.frame_count;
    j["fps"] = info.frames_per_second;
    j["components"] = info.component_count;
    j["parts"] = info.part_count;
    j["method"] = info.method == format::kMethodPca     ? "pca"
                  : info.method == format::kMethodParts   ? "parts"
                  : info.method == format::kMethodWindows ? "time windows"
                                                          : "unknown";
    j["windows"] = info.window_count;  // parts below are the first window's
    // Per-part errors are measured by the encoder and kept in metadata.
    std::vector<double> part_errors;
    if (meta.contains("part_kg_percent")) {
      std::string list = meta["part_kg_percent"].get<std::string>();
      for (size_t at = 0; at < list.size();) {
        size_t comma = list.find(',', at);
        part_errors.push_back(std::atof(list.substr(at, comma - at).c_str()));
        at = comma == std::string::npos ? list.size() : comma + 1;
      }
    }
    nlohmann::json parts = nlohmann::json::array();
    for (uint32_t p = 0; p < info.part_count; ++p) {
      mpca_part_info part;
      mpca_decoder_part(decoder.get(), p, &part);
      nlohmann::json row = {{"vertices", part.vertex_count}, {"shared", part.shared_vertex_count},
                            {"components", part.component_count}, {"own_alignment", part.own_alignment != 0},
                            {"bytes", part.stream_bytes}};
      if (p < part_errors.size()) row["kg_percent"] = part_errors[p];
      parts.push_back(row);
    }
    j["part_table"] = parts;
    j["aligned"] = info.aligned != 0;
    j["bpvf"] = 8.0 * double(bytes.size()) / (double(info.vertex_count) * info.frame_count);
  }
  return j;
}

namespace {
// Metadata comes from the file: control bytes (terminal escapes among them)
// print as '?', so that a hostile file cannot drive the user's terminal.
std::string Printable(const std::string& text) {
  std::string out = text;
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return out;
}
}  // namespace

std::string FormatDescription(const nlohmann::json& j) {
  std::string text;
  char line[1024];
  auto add = [&](int n) { if (n > 0) text.append(line, std::min(size_t(n), sizeof line - 1)); };
  const bool valid = j["valid"].get<bool>();
  add(std::snprintf(line, sizeof line, "%s: mpca %s, %zu bytes, %s%s\n", j["file"].get<std::string>().c_str(),
                    j["version"].get<std::string>().c_str(), j["bytes"].get<size_t>(), valid ? "valid" : "INVALID: ",
                    valid ? "" : j["status"].get<std::string>().c_str()));
  if (valid)
    add(std::snprintf(line, sizeof line, "  %u vertices, %u triangles (%s), %u frames at %g fps, method %s, K %u%s, %.3f bpvf\n",
                      j["vertices"].get<uint32_t>(), j["triangles"].get<uint32_t>(),
                      j.value("topology_coder", std::string("?")).c_str(), j["frames"].get<uint32_t>(),
                      j["fps"].get<double>(), j["method"].get<std::string>().c_str(), j["components"].get<uint32_t>(),
                      j["aligned"].get<bool>() ? ", aligned" : "", j["bpvf"].get<double>()));
  add(std::snprintf(line, sizeof line, "  %-5s %10s %10s %-9s %s\n", "chunk", "offset", "bytes", "kind", "crc"));
  for (const auto& c : j["chunks"])
    add(std::snprintf(line, sizeof line, "  %-5s %10zu %10zu %-9s %s\n", c["type"].get<std::string>().c_str(),
                      c["offset"].get<size_t>(), c["chunk_bytes"].get<size_t>(),
                      c["critical"].get<bool>() ? "critical" : "ancillary", c["crc_ok"].get<bool>() ? "ok" : "MISMATCH"));
  if (valid && j["part_table"].size() > 1) {
    add(std::snprintf(line, sizeof line, "  %-5s %9s %8s %4s %6s %10s %9s\n", "part", "vertices", "shared", "k", "align",
                      "bytes", "KG %"));
    size_t index = 0;
    for (const auto& p : j["part_table"]) {
      add(std::snprintf(line, sizeof line, "  %-5zu %9u %8u %4u %6s %10llu", index++, p["vertices"].get<uint32_t>(),
                        p["shared"].get<uint32_t>(), p["components"].get<uint32_t>(),
                        p["own_alignment"].get<bool>() ? "own" : "global", (unsigned long long)p["bytes"].get<uint64_t>()));
      if (p.contains("kg_percent")) add(std::snprintf(line, sizeof line, " %9.4f", p["kg_percent"].get<double>()));
      text += '\n';
    }
  }
  for (auto& [k, v] : j["metadata"].items())
    if (k != "part_kg_percent")
      add(std::snprintf(line, sizeof line, "  %s: %s\n", Printable(k).c_str(), Printable(v.get<std::string>()).c_str()));
  return text;
}

}  // namespace mpca::tools
