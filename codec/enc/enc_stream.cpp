#include "codec/enc/enc_stream.h"

#include <cstdio>
#include <stdexcept>

#include "codec/common/version.h"

#include "format/container_writer.h"
#include "format/format_shared.h"

namespace mpca::enc {
namespace {

// Predictor 2 (linear) is a version 2.0 feature (spec section 9): a 1.0
// file uses predictors 0 and 1 only, so that 0.1.0-era decoders read it.
void Append(format::ByteWriter& w, const QuantizedArray& a, const StreamContents& c) {
  WriteQuantizedArray(w, a, c.zstd_level, c.multipart ? format::kPredictLinear : format::kPredictDelta);
}

std::vector<uint8_t> PartTable(const StreamContents& c) {
  format::ByteWriter w;
  w.U32(uint32_t(c.parts.size()));
  QuantizedArray ids, weights;
  ids.runs = weights.runs = 1;
  ids.steps = {1.0f};
  weights.steps = {kWeightStep};
  for (const PartStream& p : c.parts) {
    if (p.vertices.size() != p.weights.size() || p.vertices.empty())
      throw std::logic_error("part without vertices or weights");
    w.U32(uint32_t(p.vertices.size()));
    w.U32(p.component_count);
    w.U8(uint8_t((p.own_alignment ? format::kPartFlagAligned : 0) |
                 (p.own_alignment && p.similarity ? format::kPartFlagSimilarity : 0)));
    for (size_t i = 0; i < p.vertices.size(); ++i) {
      ids.values.push_back(int32_t(p.vertices[i]));
      weights.values.push_back(p.weights[i]);
    }
  }
  ids.run_length = weights.run_length = uint32_t(ids.values.size());
  Append(w, ids, c);
  Append(w, weights, c);
  return w.Take();
}

}  // namespace

std::vector<uint8_t> WriteStream(const StreamContents& c) {
  using namespace format;
  if (!c.multipart && c.parts.size() != 1) throw std::logic_error("a version 1 stream has one part");
  ContainerWriter file(c.multipart ? 2 : 1, 0);
  uint32_t components = 0;
  for (const PartStream& p : c.parts) components += p.component_count;
  ByteWriter head;
  head.U32(c.vertex_count);
  head.U32(c.frame_count);
  head.U32(c.triangle_count);
  head.F32(c.fps);
  head.U8(c.multipart ? kMethodParts : kMethodPca);
  head.U8(c.aligned ? kHeaderFlagAligned : 0);
  head.U16(0);
  head.U32(components);
  file.AddChunk(kChunkHeader, true, head.bytes());
  file.AddChunk(kChunkTopology, true, c.topology);
  if (c.aligned) {
    ByteWriter w;
    Append(w, c.alignment, c);
    file.AddChunk(kChunkAlignment, true, w.bytes());
  }
  if (c.multipart) file.AddChunk(kChunkParts, true, PartTable(c));
  ByteWriter mean, bases, coefficients, part_maps;
  bool any_maps = false;
  for (const PartStream& p : c.parts) {
    Append(mean, p.mean, c);
    Append(bases, p.bases, c);
    Append(coefficients, p.coefficients, c);
    if (p.own_alignment) {
      Append(part_maps, p.alignment, c);
      any_maps = true;
    }
  }
  file.AddChunk(kChunkMean, true, mean.bytes());
  file.AddChunk(kChunkBases, true, bases.bytes());
  file.AddChunk(kChunkCoefficients, true, coefficients.bytes());
  if (any_maps) file.AddChunk(kChunkPartAlignment, true, part_maps.bytes());
  if (!c.metadata.empty()) file.AddChunk(kChunkMetadata, false, MetadataPayload(c.metadata));
  return file.Finish();
}

std::vector<uint8_t> MetadataPayload(const std::vector<std::pair<std::string, std::string>>& entries) {
  format::ByteWriter meta;
  for (const auto& [key, value] : entries) {
    meta.U16(uint16_t(key.size()));
    meta.String(key);
    meta.U32(uint32_t(value.size()));
    meta.String(value);
  }
  return meta.Take();
}

std::vector<std::pair<std::string, std::string>> EncoderMetadata(const std::string& source, double target_error) {
  std::vector<std::pair<std::string, std::string>> meta;
  if (!source.empty()) meta.push_back({"source", source});
  meta.push_back({"encoder", std::string("mpca ") + kVersionString});
  char text[32];
  std::snprintf(text, sizeof text, "%g", target_error);
  meta.push_back({"target_kg_percent", text});
  return meta;
}

}  // namespace mpca::enc
