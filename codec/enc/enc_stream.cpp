#include "codec/enc/enc_stream.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "codec/common/version.h"

#include "codec/common/mesh_neighbours.h"
#include "format/container_writer.h"
#include "format/format_shared.h"

namespace mpca::enc {
namespace {

// Predictor 2 (linear) is a version 2.0 feature (spec section 9): a 1.0
// file uses predictors 0 and 1 only, so that 0.1.0-era decoders read it.
uint8_t MaxPredictor(const StreamContents& c) { return c.multipart ? format::kPredictLinear : format::kPredictDelta; }

std::vector<uint8_t> PartTable(const StreamContents& c, int level, bool rans, bool* rans_used) {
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
  for (const QuantizedArray* a : {&ids, &weights}) {
    bool took = false;
    WriteQuantizedArray(w, *a, level, format::kPredictLinear, nullptr, nullptr, rans, &took);
    *rans_used |= took;
  }
  return w.Take();
}

// The file in the layout `c` asks for, or, with `modern`, in the parts
// layout of versions 4 and 5 (one part of every vertex for a single-part
// model) with predictor 3 tried on each MEAN and BASE array when
// `c.mesh_prediction` and width 8 (rANS) on every array when `c.rans`:
// version 5 when some array takes width 8, else 4. *used tells whether the
// modern file pays (else it is not finished and the caller writes the older
// layout).
std::vector<uint8_t> Write(const StreamContents& given, bool modern, bool* used) {
  using namespace format;
  const StreamContents* source = &given;
  StreamContents one_part;
  if (modern && !given.multipart) {  // a version 4 or 5 file always has a part table
    one_part = given;
    one_part.multipart = true;
    PartStream& p = one_part.parts[0];
    p.vertices.resize(given.vertex_count);
    for (uint32_t v = 0; v < given.vertex_count; ++v) p.vertices[v] = v;
    p.weights.assign(given.vertex_count, int32_t(std::lround(1.0f / kWeightStep)));
    source = &one_part;
  }
  const StreamContents& c = *source;
  if (!c.multipart && c.parts.size() != 1) throw std::logic_error("a version 1 stream has one part");
  const int level = c.zstd_level;
  const uint8_t max_predictor = MaxPredictor(c);
  const bool rans = modern && c.rans;
  bool mesh = modern && c.mesh_prediction && c.triangles && !c.triangles->empty();
  ByteWriter mean, bases, coefficients, part_maps, global_maps;
  bool any_maps = false, rans_used = false;
  // What the modern layout buys: the bytes saved over what the older one
  // would do (in the trial compression, where every candidate stands on
  // the same footing), and whether any array's final choice needs it
  // (predictor 3 or width 8: a trial winner can lose to zstd's slow level).
  size_t saved = 0;
  bool took = false;
  // Every array is written through here: width 8 is tried only in a
  // modern file, and any array taking it makes the file version 5.
  auto write = [&](ByteWriter& out, const QuantizedArray& a, uint8_t predictors, const MeshElements* elements) {
    bool coded = false;
    size_t by = 0;
    const uint8_t predictor =
        WriteQuantizedArray(out, a, level, predictors, elements, modern ? &by : nullptr, rans, &coded);
    rans_used |= coded;
    took |= coded || predictor == kPredictMesh;
    saved += by;
  };
  std::vector<MeshElements> elements;
  if (mesh) {
    // Each part's lists of earlier neighbours, and the work a decoder will
    // spend on them; over the bound the file is written without predictor 3.
    const MeshAdjacency adjacency = AdjacencyOf(*c.triangles, c.vertex_count);
    const bool all = !given.multipart;  // one part of every vertex in input order
    uint64_t work = 0;
    for (const PartStream& p : c.parts) {
      elements.push_back(ElementsOf(adjacency, all ? nullptr : &p.vertices, c.vertex_count));
      work += elements.back().work + (3 + 3 * uint64_t(p.component_count)) * elements.back().indices.size();
    }
    if (work > kMaxMeshPredictionWork) {
      mesh = false;
      elements.clear();
    }
  }
  auto not_modern = [&] {
    if (used) *used = false;
    return std::vector<uint8_t>();
  };
  if (modern && !mesh && !rans) return not_modern();
  for (size_t i = 0; i < c.parts.size(); ++i) {
    const PartStream& p = c.parts[i];
    const uint8_t predictors = modern ? (mesh ? kPredictMesh : kPredictLinear) : max_predictor;
    const MeshElements* lists = mesh ? &elements[i] : nullptr;
    write(mean, p.mean, predictors, lists);
    write(bases, p.bases, predictors, lists);
  }
  // Without width 8 only the means and bases can take a modern tool: when
  // none does, the rest is not compressed for nothing.
  if (modern && !rans && !(took && saved > 0)) return not_modern();
  std::vector<uint8_t> part_table;
  if (c.multipart) {
    part_table = PartTable(c, level, rans, &rans_used);
    took |= rans_used;
  }
  for (const PartStream& p : c.parts) {
    write(coefficients, p.coefficients, max_predictor, nullptr);
    if (p.own_alignment) {
      write(part_maps, p.alignment, max_predictor, nullptr);
      any_maps = true;
    }
  }
  if (c.aligned) write(global_maps, c.alignment, max_predictor, nullptr);
  // The modern layout is kept where some array needs it and the savings
  // pay for it; a single-part model also pays for the part table it needs.
  const bool modern_used = modern && took && saved > (given.multipart ? 0 : part_table.size());
  if (used) *used = modern_used;
  if (modern && !modern_used) return {};

  ContainerWriter file(rans_used ? 5 : modern ? 4 : c.multipart ? 2 : 1, 0);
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
  if (c.aligned) file.AddChunk(kChunkAlignment, true, global_maps.bytes());
  if (c.multipart) file.AddChunk(kChunkParts, true, part_table);
  file.AddChunk(kChunkMean, true, mean.bytes());
  file.AddChunk(kChunkBases, true, bases.bytes());
  file.AddChunk(kChunkCoefficients, true, coefficients.bytes());
  if (any_maps) file.AddChunk(kChunkPartAlignment, true, part_maps.bytes());
  if (!c.metadata.empty()) file.AddChunk(kChunkMetadata, false, MetadataPayload(c.metadata));
  return file.Finish();
}

}  // namespace

std::vector<uint8_t> WriteStream(const StreamContents& c) {
  if ((c.mesh_prediction && c.triangles && !c.triangles->empty()) || c.rans) {
    bool used = false;
    std::vector<uint8_t> modern_file = Write(c, true, &used);
    if (used) return modern_file;
  }
  return Write(c, false, nullptr);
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
