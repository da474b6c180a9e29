// mpca-info: what is inside an .mpca file: header, chunk table with sizes
// and CRC state, metadata, and whether the whole file decodes.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>

#include "codec/animation.h"
#include "format/byte_reader.h"
#include "format/container_reader.h"
#include "format/format_shared.h"
#include "format/metadata.h"
#include "io/file_util.h"
#include "mpca/mpca.h"
#include "tools/tool_common.h"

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

int main(int argc, char** argv) {
  using namespace mpca;
  CLI::App app{"mpca-info: print the header, chunk table (sizes, CRC state) and metadata of an .mpca file."};
  std::string input;
  bool json = false;
  app.add_option("input", input, "input .mpca file")->required();
  app.add_flag("--json", json, "print one JSON object");
  CLI11_PARSE(app, argc, argv);

  return tools::RunTool("mpca-info", [&] {
    std::vector<uint8_t> bytes = io::ReadFileBytes(input);
    Listing listing;
    format::WalkOptions walk;
    walk.stop_on_bad_crc = false;
    format::ContainerVersion version;
    mpca_status framing = format::WalkContainer(bytes.data(), bytes.size(), walk, &version, Record, &listing);
    if (framing == MPCA_ERROR_NOT_MPCA || framing == MPCA_ERROR_UNSUPPORTED_VERSION ||
        (listing.chunks.empty() && framing != MPCA_OK))
      throw Error(input + ": " + mpca_status_string(framing) +
                  (framing == MPCA_ERROR_UNSUPPORTED_VERSION ? " " + std::to_string(version.major) : ""));

    mpca_decoder* raw = nullptr;
    mpca_status decode = mpca_decoder_create(bytes.data(), bytes.size(), nullptr, nullptr, &raw);
    std::unique_ptr<mpca_decoder, void (*)(mpca_decoder*)> decoder(raw, mpca_decoder_destroy);

    nlohmann::json j;
    j["file"] = input;
    j["bytes"] = bytes.size();
    j["version"] = std::to_string(version.major) + "." + std::to_string(version.minor);
    j["valid"] = decode == MPCA_OK;
    j["status"] = mpca_status_string(decode);
    nlohmann::json chunks = nlohmann::json::array();
    nlohmann::json meta = nlohmann::json::object();
    for (const auto& c : listing.chunks) {
      char name[5];
      format::FourCCName(c.type, name);
      chunks.push_back({{"type", name}, {"offset", c.offset}, {"payload_bytes", c.length},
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
      j["method"] = info.method == format::kMethodPca ? "pca" : info.method == format::kMethodParts ? "parts" : "unknown";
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
    if (json) {
      std::printf("%s\n", j.dump(1).c_str());
    } else {
      std::printf("%s: mpca %s, %zu bytes, %s\n", input.c_str(), j["version"].get<std::string>().c_str(),
                  bytes.size(), decode == MPCA_OK ? "valid" : ("INVALID: " + std::string(mpca_status_string(decode))).c_str());
      if (decoder)
        std::printf("  %u vertices, %u triangles (%s), %u frames at %g fps, method %s, K %u%s, %.3f bpvf\n",
                    j["vertices"].get<uint32_t>(), j["triangles"].get<uint32_t>(),
                    j.value("topology_coder", std::string("?")).c_str(), j["frames"].get<uint32_t>(),
                    j["fps"].get<double>(), j["method"].get<std::string>().c_str(), j["components"].get<uint32_t>(),
                    j["aligned"].get<bool>() ? ", aligned" : "", j["bpvf"].get<double>());
      std::printf("  %-5s %10s %10s %-9s %s\n", "chunk", "offset", "bytes", "kind", "crc");
      for (const auto& c : chunks)
        std::printf("  %-5s %10zu %10zu %-9s %s\n", c["type"].get<std::string>().c_str(), c["offset"].get<size_t>(),
                    c["chunk_bytes"].get<size_t>(), c["critical"].get<bool>() ? "critical" : "ancillary",
                    c["crc_ok"].get<bool>() ? "ok" : "MISMATCH");
      if (decoder && j["part_table"].size() > 1) {
        std::printf("  %-5s %9s %8s %4s %6s %10s %9s\n", "part", "vertices", "shared", "k", "align", "bytes", "KG %");
        size_t index = 0;
        for (const auto& p : j["part_table"]) {
          std::printf("  %-5zu %9u %8u %4u %6s %10llu", index++, p["vertices"].get<uint32_t>(), p["shared"].get<uint32_t>(),
                      p["components"].get<uint32_t>(), p["own_alignment"].get<bool>() ? "own" : "global",
                      (unsigned long long)p["bytes"].get<uint64_t>());
          if (p.contains("kg_percent")) std::printf(" %9.4f", p["kg_percent"].get<double>());
          std::printf("\n");
        }
      }
      for (auto& [k, v] : meta.items())
        if (k != "part_kg_percent") std::printf("  %s: %s\n", k.c_str(), v.get<std::string>().c_str());
    }
    return decode == MPCA_OK ? 0 : 1;
  });
}
