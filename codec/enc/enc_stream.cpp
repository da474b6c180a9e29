#include "codec/enc/enc_stream.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "codec/common/version.h"

#include "codec/common/map_reference.h"
#include "codec/common/mesh_neighbours.h"
#include "format/container_writer.h"
#include "format/format_shared.h"

namespace mpca::enc {
namespace {

// Predictor 2 (linear) is a version 2.0 feature (spec section 9): a 1.0
// file uses predictors 0 and 1 only, so that 0.1.0-era decoders read it.
uint8_t MaxPredictor(const StreamContents& c) { return c.multipart ? format::kPredictLinear : format::kPredictDelta; }

// With `twins` (version 8), the parts' twins array follows the weights.
std::vector<uint8_t> PartTable(const StreamContents& c, int level, bool rans, bool* rans_used,
                               RansHistory* history, const std::vector<std::vector<uint32_t>>* twins) {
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
  QuantizedArray twin_offsets;
  twin_offsets.runs = 1;
  twin_offsets.steps = {1.0f};
  twin_offsets.run_length = twins ? ids.run_length : 0;
  if (twins)
    for (const std::vector<uint32_t>& t : *twins) twin_offsets.values.insert(twin_offsets.values.end(), t.begin(), t.end());
  for (const QuantizedArray* a : {&ids, &weights, &twin_offsets}) {
    if (a == &twin_offsets && !twins) break;
    bool took = false;
    WriteQuantizedArray(w, *a, level, format::kPredictLinear, nullptr, nullptr, rans, &took, history);
    *rans_used |= took;
  }
  return w.Take();
}

// Part p's maps with the runs of `mask` less their prediction from part
// `source`'s (spec 4.9): what a version 6 file stores for them.
QuantizedArray ReferencedMaps(const PartStream& p, const PartStream& source, uint32_t mask) {
  QuantizedArray d = p.alignment;
  const uint32_t length = d.run_length;
  for (uint32_t r = 0; r < d.runs; ++r) {
    if (!(mask >> r & 1u)) continue;
    int32_t* x = d.values.data() + size_t(r) * length;
    const int32_t* y = source.alignment.values.data() + size_t(r) * length;
    for (uint32_t t = 0; t < length; ++t)
      x[t] = int32_t(uint32_t(x[t]) - uint32_t(MapReferencePrediction(y[t], source.alignment.steps[r], d.steps[r])));
  }
  return d;
}

// A fast stand-in for a run's coded size, for ranking references only: the
// bit lengths of its residuals' zigzag codes under the better of the delta
// and linear predictors (an entropy count for every pair of parts and run
// cost several times more).
double RunCost(const int32_t* x, uint32_t length) {
  auto bits = [](uint32_t residual) {
    const uint32_t z = (residual << 1) ^ uint32_t(int32_t(residual) >> 31);
    return z ? 32 - __builtin_clz(z) : 0;
  };
  uint64_t delta = 0, linear = 0;
  for (uint32_t t = 0; t < length; ++t) {
    const uint32_t v = uint32_t(x[t]), p1 = t ? uint32_t(x[t - 1]) : 0, p2 = t >= 2 ? uint32_t(x[t - 2]) : 0;
    delta += bits(v - p1);
    linear += bits(v - (t >= 2 ? 2 * p1 - p2 : p1));
  }
  return double(std::min(delta, linear)) + length;  // + 1 a value: a zero residual costs a little too
}

struct MapReference {
  uint32_t source = 0;  // 0: none; s: part s - 1
  uint32_t mask = 0;
};

// The earlier part with maps of the same kind whose runs, subtracted as a
// version 6 file stores them (ReferencedMaps), leave part `i`'s maps the
// least RunCost, each run only where it saves; or none. The cost ranks;
// the caller measures the winner against the plain array.
MapReference ChooseMapReference(const StreamContents& c, size_t i) {
  const PartStream& p = c.parts[i];
  const uint32_t runs = p.alignment.runs, length = p.alignment.run_length;
  auto run_cost = [length](const QuantizedArray& a, uint32_t r) {
    return RunCost(a.values.data() + size_t(r) * length, length);
  };
  std::vector<double> own(runs);
  double best_cost = 0;
  for (uint32_t r = 0; r < runs; ++r) best_cost += own[r] = run_cost(p.alignment, r);
  MapReference best;
  for (size_t q = 0; q < i; ++q) {
    const PartStream& source = c.parts[q];
    if (!source.own_alignment || source.similarity != p.similarity) continue;
    const QuantizedArray from = ReferencedMaps(p, source, (1u << runs) - 1);
    double cost = 8.0 * kMapReferenceBytes;
    uint32_t mask = 0;
    for (uint32_t r = 0; r < runs; ++r) {
      const double referenced = run_cost(from, r);
      if (referenced < own[r]) mask |= 1u << r;
      cost += std::min(referenced, own[r]);
    }
    if (mask && cost < best_cost) best_cost = cost, best = {uint32_t(q + 1), mask};
  }
  return best;
}

// The file in the layout `c` asks for, or, with `modern`, in the parts
// layout of versions 4 and 5 (one part of every vertex for a single-part
// model) with predictor 3 tried on each MEAN and BASE array when
// `c.mesh_prediction` and width 8 (rANS) on every array when `c.rans`:
// version 5 when some array takes width 8, else 4. *used tells whether the
// modern file pays (else it is not finished and the caller writes the older
// layout).
// *twins_found (when given) tells whether some part had twins to offer.
std::vector<uint8_t> Write(const StreamContents& given, bool modern, bool* used, bool* twins_found = nullptr) {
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
  // Version 7: width-8 arrays may reuse an earlier array's tables in their
  // chunk; each chunk's arrays so far.
  const bool table_references = rans && c.table_references;
  RansHistory mean_tables, bases_tables, coefficient_tables, part_tables, map_tables;
  for (RansHistory* h : {&mean_tables, &bases_tables, &coefficient_tables, &part_tables, &map_tables})
    h->keep_width8 = c.keep_width8;
  auto tables = [table_references](RansHistory& h) { return table_references ? &h : nullptr; };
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
  bool welded_used = false;  // some array takes predictor 4: a version 8 file
  auto write = [&](ByteWriter& out, const QuantizedArray& a, uint8_t predictors, const MeshElements* elements,
                   RansHistory* history) {
    bool coded = false;
    size_t by = 0;
    const uint8_t predictor =
        WriteQuantizedArray(out, a, level, predictors, elements, modern ? &by : nullptr, rans, &coded, history);
    rans_used |= coded;
    welded_used |= predictor == kPredictWelded;
    took |= coded || predictor >= kPredictMesh;
    saved += by;
  };
  std::vector<MeshElements> elements;
  std::vector<std::vector<uint32_t>> twins;  // per part, when c.twins (PART's twins array, version 8)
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
    // Version 8: each part's twins (split copies) and its welded lists,
    // where the work stays within the bound too (else no part has them).
    if (mesh && c.twins) {
      twins.resize(c.parts.size());
      for (size_t i = 0; i < c.parts.size(); ++i) {
        const PartStream& p = c.parts[i];
        twins[i] = TwinsOf(p.mean, p.bases);
        work += AddTwins(adjacency, all ? nullptr : &p.vertices, c.vertex_count, twins[i], &elements[i]);
        work += (3 + 3 * uint64_t(p.component_count)) * elements[i].welded_indices.size();
      }
      if (work > kMaxMeshPredictionWork) {
        twins.clear();
        for (MeshElements& e : elements) e.representative.clear(), e.welded_offsets.clear(), e.welded_indices.clear();
      }
      if (twins_found)
        for (const MeshElements& e : elements) *twins_found |= !e.representative.empty();
    }
  }
  auto not_modern = [&] {
    if (used) *used = false;
    return std::vector<uint8_t>();
  };
  // Only the parts' maps (map references) can still take a modern tool
  // when neither mesh prediction nor width 8 is on.
  bool references_possible = false;
  for (size_t i = 1; c.map_references && i < c.parts.size(); ++i)
    references_possible |= c.parts[i].own_alignment;
  if (modern && !mesh && !rans && !references_possible) return not_modern();
  for (size_t i = 0; i < c.parts.size(); ++i) {
    const PartStream& p = c.parts[i];
    const uint8_t predictors = modern ? (mesh ? kPredictWelded : kPredictLinear) : max_predictor;
    const MeshElements* lists = mesh ? &elements[i] : nullptr;
    write(mean, p.mean, predictors, lists, tables(mean_tables));
    write(bases, p.bases, predictors, lists, tables(bases_tables));
  }
  // Without width 8 only the means and bases, and the parts' maps (map
  // references), can take a modern tool: when neither can, the rest is
  // not compressed for nothing.
  if (modern && !rans && !(took && saved > 0) && !references_possible) return not_modern();
  std::vector<uint8_t> part_table;
  if (c.multipart) {
    part_table = PartTable(c, level, rans, &rans_used, tables(part_tables), welded_used ? &twins : nullptr);
    took |= rans_used;
  }
  for (const PartStream& p : c.parts) write(coefficients, p.coefficients, max_predictor, nullptr, tables(coefficient_tables));
  const bool tables_elsewhere = mean_tables.referenced || bases_tables.referenced || coefficient_tables.referenced ||
                                part_tables.referenced;
  // A version 7 or 8 file has PALN in version 6's layout whatever it holds.
  const bool version6_maps = tables_elsewhere || welded_used;
  // PALN as version 5 has it, and, with map references, as version 6 does:
  // each part's maps coded plain and from its best reference, the smaller
  // kept, behind the reference's bytes. Version 6 is kept when it is the
  // smaller payload.
  std::vector<std::vector<uint8_t>> plain_maps(c.parts.size());  // each part's array as version 5 codes it
  for (size_t i = 0; i < c.parts.size(); ++i)
    if (c.parts[i].own_alignment) {
      ByteWriter plain;
      write(plain, c.parts[i].alignment, max_predictor, nullptr, nullptr);
      plain_maps[i] = plain.Take();
      part_maps.Bytes(plain_maps[i]);
      any_maps = true;
    }
  // PALN in version 6's layout: with map references, and in every version
  // 7 or 8 file (whose maps may reuse tables too). Each array is coded with
  // the history of the arrays before it in this layout.
  bool references_used = false, tables_used = tables_elsewhere;
  if (any_maps && modern && (c.map_references || table_references || welded_used)) {
    ByteWriter referenced_maps;
    for (size_t i = 0; i < c.parts.size(); ++i) {
      const PartStream& p = c.parts[i];
      if (!p.own_alignment) continue;
      const MapReference reference = c.map_references ? ChooseMapReference(c, i) : MapReference{};
      RansHistory plain_tables = map_tables, from_tables = map_tables;
      std::vector<uint8_t> plain = plain_maps[i];
      if (table_references) {
        ByteWriter w;
        WriteQuantizedArray(w, p.alignment, level, max_predictor, nullptr, nullptr, rans, nullptr, &plain_tables);
        plain = w.Take();
      }
      ByteWriter from;
      bool take = false;
      if (reference.source) {
        WriteQuantizedArray(from, ReferencedMaps(p, c.parts[reference.source - 1], reference.mask), level,
                            max_predictor, nullptr, nullptr, rans, nullptr, tables(from_tables));
        take = from.bytes().size() < plain.size();
      }
      referenced_maps.U32(take ? reference.source : 0);
      referenced_maps.U16(uint16_t(take ? reference.mask : 0));
      referenced_maps.Bytes(take ? from.bytes() : plain);
      if (table_references) map_tables = take ? std::move(from_tables) : std::move(plain_tables);
      references_used |= take;
    }
    const bool smaller = referenced_maps.bytes().size() < part_maps.bytes().size();
    if (version6_maps || ((references_used || map_tables.referenced) && smaller)) {
      // Version 6's layout (forced in a version 7 or 8 file); the saving adds to
      // what the plain arrays saved over the older layout.
      if (smaller) saved += part_maps.bytes().size() - referenced_maps.bytes().size();
      took = true;
      tables_used |= map_tables.referenced;
      part_maps = std::move(referenced_maps);
    } else {
      references_used = false;
    }
  }
  if (c.aligned) write(global_maps, c.alignment, max_predictor, nullptr, nullptr);
  // The modern layout is kept where some array needs it and the savings
  // pay for it; a single-part model also pays for the part table it needs.
  const bool modern_used = modern && took && saved > (given.multipart ? 0 : part_table.size());
  if (used) *used = modern_used;
  if (modern && !modern_used) return {};

  ContainerWriter file(welded_used ? 8 : tables_used ? 7 : references_used ? 6 : rans_used ? 5 : modern ? 4 : c.multipart ? 2 : 1, 0);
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
    bool used = false, twins_found = false;
    std::vector<uint8_t> modern_file = Write(c, true, &used, &twins_found);
    // Predictor 4 is chosen array by array, but its twins array in PART
    // is paid once for the file: a version 8 file is kept only where it
    // is smaller than the same file without twins, and where the twins
    // array made the modern layout not pay, it is tried without them.
    if (twins_found && (!used || modern_file[8] == 8)) {
      StreamContents without = c;
      without.twins = false;
      bool also = false;
      std::vector<uint8_t> other = Write(without, true, &also);
      if (also && (!used || other.size() <= modern_file.size())) return other;
    }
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
