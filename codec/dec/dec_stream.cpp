// Opening a stream: walk the chunks, check the header against the limits,
// then decode each table with sizes fixed by the header and the part table.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <initializer_list>

#include "codec/dec/dec_int_stream.h"
#include "codec/dec/dec_model.h"
#include "codec/dec/dec_topology.h"
#include "codec/common/mesh_neighbours.h"
#include "codec/common/similarity_map.h"
#include "format/byte_reader.h"
#include "format/format_shared.h"

namespace mpca::dec {
namespace {

using format::ChunkView;

enum Slot { kHead, kTopo, kAlign, kMean, kBases, kCoef, kParts, kPartAlign, kMeta, kSlotCount };

struct Chunks {
  ChunkView slot[kSlotCount];
  bool seen[kSlotCount] = {};
};

int SlotOf(uint32_t type) {
  switch (type) {
    case format::kChunkHeader: return kHead;
    case format::kChunkTopology: return kTopo;
    case format::kChunkAlignment: return kAlign;
    case format::kChunkMean: return kMean;
    case format::kChunkBases: return kBases;
    case format::kChunkCoefficients: return kCoef;
    case format::kChunkParts: return kParts;
    case format::kChunkPartAlignment: return kPartAlign;
    case format::kChunkMetadata: return kMeta;  // ancillary, but known: at most once (spec 3)
    default: return -1;
  }
}

mpca_status Collect(void* context, const ChunkView& chunk) {
  Chunks& chunks = *static_cast<Chunks*>(context);
  int slot = SlotOf(chunk.type);
  if (slot >= 0) {
    if (chunks.seen[slot]) return MPCA_ERROR_DUPLICATE_CHUNK;
    chunks.seen[slot] = true;
    chunks.slot[slot] = chunk;
    return MPCA_OK;
  }
  if (chunk.type == format::kChunkEnd) return MPCA_OK;
  return (chunk.flags & format::kChunkFlagCritical) ? MPCA_ERROR_UNKNOWN_CRITICAL_CHUNK : MPCA_OK;
}

// Interleaves planar runs (all x, then all y, then all z): the stream keeps
// coordinates planar because each plane predicts better.
void PlanarToInterleaved(const float* planar, uint32_t n, float* xyz) {
  for (uint32_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) xyz[3 * i + c] = planar[uint64_t(c) * n + i];
}

// A part's twins (spec 4.8): each an integer t in [0, j] at element j;
// the representatives are kept only when some t is not 0.
mpca_status PartTwins(const float* twins, Memory& memory, Part* part) {
  const uint32_t n = part->vertex_count;
  bool any = false;
  for (uint32_t j = 0; j < n; ++j) {
    const float t = twins[j];
    if (!(t >= 0 && double(t) <= double(j)) || t != std::floor(t)) return MPCA_ERROR_MALFORMED;
    any |= t != 0;
  }
  if (!any) return MPCA_OK;
  uint32_t* rep = part->representative = memory.Array<uint32_t>(n);
  if (!rep) return memory.status();
  for (uint32_t j = 0; j < n; ++j) rep[j] = uint32_t(twins[j]);
  Representatives(rep, n, rep);  // in place: element j reads only its own offset and earlier results
  return MPCA_OK;
}

// Version 2 part table: counts, then every part's vertex ids and blend
// weights as two quantized arrays over all memberships (version 8: and
// their twin offsets, a third).
mpca_status ParsePartTable(const ChunkView& chunk, Memory& memory, Model* m) {
  format::ByteReader in(chunk.payload, chunk.length);
  const uint32_t count = in.U32();
  if (!in.ok()) return MPCA_ERROR_TRUNCATED;
  if (count == 0 || count > m->vertex_count) return MPCA_ERROR_MALFORMED;
  if (uint64_t(count) * 9 > in.remaining()) return MPCA_ERROR_TRUNCATED;
  if (!(m->parts = memory.Array<Part>(count))) return memory.status();
  for (uint32_t p = 0; p < count; ++p) m->parts[p] = Part();
  m->part_count = count;
  uint64_t memberships = 0, components = 0;
  for (uint32_t p = 0; p < count; ++p) {
    Part& part = m->parts[p];
    part.vertex_count = in.U32();
    part.component_count = in.U32();
    part.flags = in.U8();
    if (part.vertex_count == 0 || part.vertex_count > m->vertex_count ||
        part.component_count > m->frame_count)
      return MPCA_ERROR_MALFORMED;
    // Similarity (bit 1) qualifies the part's own maps (bit 0): alone it
    // names maps that are not there (spec 4.8).
    if ((part.flags & format::kPartFlagSimilarity) && !(part.flags & format::kPartFlagAligned))
      return MPCA_ERROR_MALFORMED;
    memberships += part.vertex_count;
    components += part.component_count;
  }
  if (components != m->component_count) return MPCA_ERROR_MALFORMED;
  if (memberships > UINT32_MAX) return MPCA_ERROR_MALFORMED;
  // Every vertex is in some part: fewer memberships than vertices is a
  // forged count, refused before the per-vertex tables are allocated.
  if (memberships < m->vertex_count) return MPCA_ERROR_MALFORMED;

  const ArrayRules rules{false, m->version_major >= 5};
  RansHistory part_tables(memory);  // version 7: the ids' tables, for the weights
  RansHistory* tables = m->version_major >= 7 ? &part_tables : nullptr;
  mpca_status s = CheckQuantizedArray(in, 1, uint32_t(memberships), rules);
  if (s != MPCA_OK) return s;
  float* ids = memory.Array<float>(memberships);
  float* weights = nullptr;
  float* total = nullptr;
  uint32_t* seen = nullptr;  // last part (+1) holding each vertex
  s = ids ? DecodeQuantizedArray(in, 1, uint32_t(memberships), memory, ids, nullptr, rules.rans, nullptr, nullptr,
                                 tables)
          : memory.status();
  if (s == MPCA_OK) s = CheckQuantizedArray(in, 1, uint32_t(memberships), rules);
  if (s == MPCA_OK) {
    weights = memory.Array<float>(memberships);
    total = memory.Array<float>(m->vertex_count);
    seen = memory.Array<uint32_t>(m->vertex_count);
    if (!weights || !total || !seen) s = memory.status();
  }
  if (s == MPCA_OK)
    s = DecodeQuantizedArray(in, 1, uint32_t(memberships), memory, weights, nullptr, rules.rans, nullptr, nullptr,
                             tables);
  // Version 8: the twins array (spec 4.8), checked and kept as each part's
  // representatives further down.
  float* twins = nullptr;
  if (s == MPCA_OK && m->version_major >= 8) {
    s = CheckQuantizedArray(in, 1, uint32_t(memberships), rules);
    if (s == MPCA_OK && !(twins = memory.Array<float>(memberships))) s = memory.status();
    if (s == MPCA_OK)
      s = DecodeQuantizedArray(in, 1, uint32_t(memberships), memory, twins, nullptr, rules.rans, nullptr, nullptr,
                               tables);
  }
  part_tables.Release();
  if (s == MPCA_OK && in.remaining() != 0) s = MPCA_ERROR_MALFORMED;
  // Ids below N and distinct within a part (in any order: encoders order
  // them for prediction); weights positive; every vertex covered.
  uint64_t at = 0;
  for (uint32_t v = 0; s == MPCA_OK && v < m->vertex_count; ++v) total[v] = 0, seen[v] = 0;
  for (uint32_t p = 0; s == MPCA_OK && p < count; ++p) {
    Part& part = m->parts[p];
    part.vertices = memory.Array<uint32_t>(part.vertex_count);
    part.weights = memory.Array<float>(part.vertex_count);
    if (!part.vertices || !part.weights) { s = memory.status(); break; }
    for (uint32_t i = 0; i < part.vertex_count; ++i, ++at) {
      const float id = ids[at], w = weights[at];
      if (!(id >= 0 && id < float(m->vertex_count)) || id != std::floor(id) || seen[uint32_t(id)] == p + 1 ||
          !(w > 0 && std::isfinite(w))) {
        s = MPCA_ERROR_MALFORMED;
        break;
      }
      seen[uint32_t(id)] = p + 1;
      part.vertices[i] = uint32_t(id);
      part.weights[i] = w;
      total[part.vertices[i]] += w;
    }
    if (s == MPCA_OK && twins) s = PartTwins(twins + (at - part.vertex_count), memory, &part);
  }
  for (uint32_t v = 0; s == MPCA_OK && v < m->vertex_count; ++v)
    if (!(total[v] > 0)) s = MPCA_ERROR_MALFORMED;
  // Normalise, count vertices that belong to more than one part, and mark
  // how each entry is written (Part::write; seen[v] is now 1 until written).
  for (uint32_t v = 0; s == MPCA_OK && v < m->vertex_count; ++v) seen[v] = 1;
  for (uint32_t p = 0; s == MPCA_OK && p < count; ++p) {
    Part& part = m->parts[p];
    if (!(part.write = memory.Array<uint32_t>(part.vertex_count))) { s = memory.status(); break; }
    for (uint32_t i = 0; i < part.vertex_count; ++i) {
      const uint32_t v = part.vertices[i];
      if (part.weights[i] < total[v]) ++part.shared_count;
      part.weights[i] /= total[v];
      part.write[i] = seen[v];
      seen[v] = 0;
    }
    // Runs of copies, counted from the back: entry i continues entry i + 1's.
    for (uint32_t i = part.vertex_count; i-- > 0;) {
      if (part.write[i] == 0 || part.weights[i] != 1.0f) continue;
      const bool next = i + 1 < part.vertex_count && part.write[i + 1] > 1 &&
                        part.vertices[i + 1] == part.vertices[i] + 1;
      part.write[i] = next ? part.write[i + 1] + 1 : 2;
    }
  }
  memory.Free(ids);
  memory.Free(weights);
  memory.Free(twins);
  memory.Free(total);
  memory.Free(seen);
  return s;
}

// Scratch that goes back to the decoder's allocator however a scope ends.
struct Freed {
  Memory& memory;
  void* p = nullptr;
  ~Freed() { memory.Free(p); }
};

// Version 4: the mesh's adjacency, which predictor 3 of every part's MEAN
// and BASE arrays reads (built once from the triangles TOPO decoded), and
// a vertex -> element map that each part fills and clears in turn. The
// caller frees the three arrays.
struct Adjacency {
  uint32_t* offsets = nullptr;
  uint32_t* indices = nullptr;
  uint32_t* local = nullptr;
};

mpca_status BuildModelAdjacency(const Model& m, Memory& memory, Adjacency* a) {
  Freed cursor_scratch{memory};
  uint32_t* cursor = memory.Array<uint32_t>(m.vertex_count);
  cursor_scratch.p = cursor;
  a->offsets = memory.Array<uint32_t>(uint64_t(m.vertex_count) + 1);
  a->indices = memory.Array<uint32_t>(m.triangle_count ? AdjacencySlots(m.triangle_count) : 1);
  a->local = memory.Array<uint32_t>(m.vertex_count);
  if (!cursor || !a->offsets || !a->indices || !a->local) return memory.status();
  BuildAdjacency(m.triangles, m.triangle_count, m.vertex_count, a->offsets, a->indices, cursor);
  for (uint32_t v = 0; v < m.vertex_count; ++v) a->local[v] = kNotInList;
  return MPCA_OK;
}

// Version 7: the width-8 arrays so far of MEAN, BASE and COEF (each null
// before version 7).
struct ChunkTables {
  RansHistory* mean = nullptr;
  RansHistory* bases = nullptr;
  RansHistory* coefficients = nullptr;
};

// One part's mean, bases and coefficients, read from the three chunk readers.
// With `mesh` (version 4) the mean and bases may use predictor 3.
mpca_status DecodePartTables(format::ByteReader& mean_in, format::ByteReader& bases_in,
                             format::ByteReader& coef_in, uint32_t frames, Memory& memory, Part* part,
                             const MeshLists* mesh, bool rans, const ChunkTables& tables) {
  const uint32_t n = part->vertex_count, k = part->component_count;
  const size_t before = mean_in.position() + bases_in.position() + coef_in.position();
  const ArrayRules rules{mesh != nullptr, rans, mesh && mesh->welded};
  mpca_status s = CheckQuantizedArray(mean_in, 3, n, rules);
  if (s == MPCA_OK) s = CheckQuantizedArray(bases_in, 3 * k, n, rules);
  if (s == MPCA_OK) s = CheckQuantizedArray(coef_in, k, frames, {false, rans});
  if (s != MPCA_OK) return s;
  if (!(part->mean = memory.Array<float>(uint64_t(n) * 3))) return memory.status();
  if (!(part->bases = memory.Array<float>(uint64_t(n) * 3 * k))) return memory.status();
  if (!(part->coefficients = memory.Array<float>(uint64_t(frames) * k))) return memory.status();
  float* planar = memory.Array<float>(uint64_t(n) * 3 * (k > 0 ? k : 1));
  if (!planar) return memory.status();
  s = DecodeQuantizedArray(mean_in, 3, n, memory, planar, mesh, rans, nullptr, nullptr, tables.mean);
  if (s == MPCA_OK) PlanarToInterleaved(planar, n, part->mean);
  if (s == MPCA_OK)
    s = DecodeQuantizedArray(bases_in, 3 * k, n, memory, planar, mesh, rans, nullptr, nullptr, tables.bases);
  if (s == MPCA_OK)
    for (uint32_t j = 0; j < k; ++j)
      for (uint32_t c = 0; c < 3; ++c)
        for (uint32_t i = 0; i < n; ++i)
          part->bases[BasisIndex(n, k, j, 3 * uint64_t(i) + c)] = planar[(uint64_t(j) * 3 + c) * n + i];
  memory.Free(planar);
  if (s != MPCA_OK) return s;
  // Stored per component over time (runs of M); used per frame.
  float* by_component = memory.Array<float>(uint64_t(frames) * k);
  if (!by_component) return memory.status();
  s = DecodeQuantizedArray(coef_in, k, frames, memory, by_component, nullptr, rans, nullptr, nullptr,
                           tables.coefficients);
  if (s == MPCA_OK)
    for (uint32_t j = 0; j < k; ++j)
      for (uint32_t f = 0; f < frames; ++f)
        part->coefficients[uint64_t(f) * k + j] = by_component[uint64_t(j) * frames + f];
  memory.Free(by_component);
  part->stream_bytes = mean_in.position() + bases_in.position() + coef_in.position() - before;
  return s;
}

// Version 8, a part with twins: its welded lists (predictor 4) into
// *lists, the visits added to *work as for the plain lists; the lists in
// scratch[3] and scratch[4] (freed by the caller, after the part's
// arrays), the grouping they are built from freed here.
mpca_status BuildWeldedLists(const Adjacency& adjacency, const uint32_t* local, const Part& part, uint64_t max_work,
                             Memory& memory, Freed* scratch, MeshLists* lists, uint64_t* work) {
  const uint32_t n = part.vertex_count;
  *work += PartListWork(adjacency.offsets, part.vertices, n);
  if (*work > max_work) return MPCA_ERROR_LIMIT_EXCEEDED;
  uint32_t* member_offsets = memory.Array<uint32_t>(uint64_t(n) + 1);
  scratch[0].p = member_offsets;
  uint32_t* members = member_offsets ? memory.Array<uint32_t>(n) : nullptr;
  scratch[1].p = members;
  uint32_t* stamp = members ? memory.Array<uint32_t>(n) : nullptr;
  scratch[2].p = stamp;
  uint32_t* offsets = stamp ? memory.Array<uint32_t>(uint64_t(n) + 1) : nullptr;
  scratch[3].p = offsets;
  if (!offsets) return memory.status();
  GroupMembers(part.representative, n, member_offsets, members);
  BuildWeldedNeighbours(adjacency.offsets, adjacency.indices, part.vertices, local, part.representative, member_offsets,
                        members, n, stamp, offsets, nullptr);
  *work += (3 + 3 * uint64_t(part.component_count)) * offsets[n];
  if (*work > max_work) return MPCA_ERROR_LIMIT_EXCEEDED;
  uint32_t* indices = memory.Array<uint32_t>(offsets[n] > 0 ? offsets[n] : 1);
  scratch[4].p = indices;
  if (!indices) return memory.status();
  BuildWeldedNeighbours(adjacency.offsets, adjacency.indices, part.vertices, local, part.representative, member_offsets,
                        members, n, stamp, offsets, indices);
  for (int i = 0; i < 3; ++i) memory.Free(scratch[i].p), scratch[i].p = nullptr;  // the grouping: built, not kept
  lists->representative = part.representative;
  lists->welded_offsets = offsets;
  lists->welded_indices = indices;
  return MPCA_OK;
}

// Version 4: one part's tables, its MEAN and BASE arrays predicted over
// the part's lists of earlier neighbours, built here once for all its runs
// and freed after. The work (the visits to build the lists, then one visit
// of the lists per run of MEAN and BASE) is added to *work and refused
// before it is spent when the file's total would pass the bound.
mpca_status DecodeMeshPredictedPart(format::ByteReader& mean_in, format::ByteReader& bases_in,
                                    format::ByteReader& coef_in, uint32_t frames, const Adjacency& adjacency,
                                    uint64_t max_work, bool rans, bool welded, const ChunkTables& tables,
                                    Memory& memory, Part* part, uint64_t* work) {
  const uint32_t n = part->vertex_count;
  *work += PartListWork(adjacency.offsets, part->vertices, n);
  if (*work > max_work) return MPCA_ERROR_LIMIT_EXCEEDED;
  if (part->vertices)
    for (uint32_t j = 0; j < n; ++j) adjacency.local[part->vertices[j]] = j;
  const uint32_t* local = part->vertices ? adjacency.local : nullptr;
  Freed offsets_scratch{memory}, indices_scratch{memory};
  uint32_t* offsets = memory.Array<uint32_t>(uint64_t(n) + 1);
  offsets_scratch.p = offsets;
  mpca_status s = offsets ? MPCA_OK : memory.status();
  if (s == MPCA_OK) {
    BuildEarlierNeighbours(adjacency.offsets, adjacency.indices, part->vertices, local, n, offsets, nullptr);
    *work += (3 + 3 * uint64_t(part->component_count)) * offsets[n];
    if (*work > max_work) s = MPCA_ERROR_LIMIT_EXCEEDED;
  }
  uint32_t* indices = nullptr;
  if (s == MPCA_OK) {
    indices = memory.Array<uint32_t>(offsets[n] > 0 ? offsets[n] : 1);
    indices_scratch.p = indices;
    if (!indices) s = memory.status();
  }
  MeshLists lists;
  Freed welded_scratch[5] = {{memory}, {memory}, {memory}, {memory}, {memory}};
  if (s == MPCA_OK) {
    BuildEarlierNeighbours(adjacency.offsets, adjacency.indices, part->vertices, local, n, offsets, indices);
    lists.offsets = offsets;
    lists.indices = indices;
    lists.welded = welded;
    if (part->representative)
      s = BuildWeldedLists(adjacency, local, *part, max_work, memory, welded_scratch, &lists, work);
  }
  if (s == MPCA_OK) s = DecodePartTables(mean_in, bases_in, coef_in, frames, memory, part, &lists, rans, tables);
  memory.Free(part->representative);  // needed only for MEAN and BASE
  part->representative = nullptr;
  if (part->vertices)
    for (uint32_t j = 0; j < n; ++j) adjacency.local[part->vertices[j]] = kNotInList;
  return s;
}

// Each aligned part's map integers and steps while PALN is decoded, for
// the parts after it that reference them (version 6); freed after PALN.
struct MapIntegers {
  Memory& memory;
  int32_t** values = nullptr;
  float** steps = nullptr;
  uint32_t count = 0;
  mpca_status Allocate(const Model& m) {
    if (!(values = memory.Array<int32_t*>(m.part_count)) || !(steps = memory.Array<float*>(m.part_count)))
      return memory.status();
    count = m.part_count;
    for (uint32_t p = 0; p < count; ++p) values[p] = nullptr, steps[p] = nullptr;
    return MPCA_OK;
  }
  // Part p's arrays (entries runs of frames), once its quantized array has
  // passed its checks, so that a forged part table without matching
  // payload allocates nothing; its integers and steps are decoded into them.
  mpca_status AllocatePart(uint32_t p, int entries, uint32_t frames, IntegerOutput* out) {
    if (!(values[p] = memory.Array<int32_t>(uint64_t(entries) * frames)) || !(steps[p] = memory.Array<float>(entries)))
      return memory.status();
    *out = {values[p], steps[p]};
    return MPCA_OK;
  }
  ~MapIntegers() {
    for (uint32_t p = 0; p < count; ++p) memory.Free(values[p]), memory.Free(steps[p]);
    memory.Free(values);
    memory.Free(steps);
  }
};

// Alignment maps for `frames` frames, stored per entry over time: twelve
// affine entries, or seven similarity parameters expanded to matrices.
// Version 6: `reference` predicts runs from an earlier part's maps, and
// with `keep` part `part`'s integers and steps are kept for later parts.
mpca_status DecodeMaps(format::ByteReader& in, uint32_t frames, bool similarity, bool rans, Memory& memory,
                       float** out, const RunReference* reference = nullptr, MapIntegers* keep = nullptr,
                       uint32_t part = 0, RansHistory* tables = nullptr) {
  const int entries = similarity ? kSimilarityEntries : format::kAlignEntries;
  if (mpca_status s = CheckQuantizedArray(in, uint32_t(entries), frames, {false, rans}); s != MPCA_OK) return s;
  float* by_entry = memory.Array<float>(uint64_t(frames) * uint64_t(entries));
  IntegerOutput integers;
  if (!by_entry || !(*out = memory.Array<float>(uint64_t(frames) * format::kAlignEntries)) ||
      (keep && keep->AllocatePart(part, entries, frames, &integers) != MPCA_OK)) {
    memory.Free(by_entry);
    return memory.status();
  }
  mpca_status s = DecodeQuantizedArray(in, uint32_t(entries), frames, memory, by_entry, nullptr, rans, reference,
                                       keep ? &integers : nullptr, tables);
  if (s == MPCA_OK) {
    for (uint32_t f = 0; f < frames; ++f) {
      float* map = *out + uint64_t(f) * format::kAlignEntries;
      if (similarity) {
        double q[kSimilarityEntries];
        for (int e = 0; e < kSimilarityEntries; ++e) q[e] = by_entry[uint64_t(e) * frames + f];
        if (!(std::abs(q[6]) < 80)) { s = MPCA_ERROR_MALFORMED; break; }  // scale within e^+-80
        SimilarityToMatrix(q, map);
      } else {
        for (int e = 0; e < format::kAlignEntries; ++e) map[e] = by_entry[uint64_t(e) * frames + f];
      }
    }
  }
  memory.Free(by_entry);
  return s;
}

// A version 6 PALN entry's reference (spec 4.9): none (source 0, mask 0),
// or an earlier part with its own maps of the same kind and a mask of
// that kind's runs, not empty.
mpca_status CheckMapReference(const Model& m, uint32_t part, uint32_t source, uint32_t mask) {
  if (source == 0) return mask == 0 ? MPCA_OK : MPCA_ERROR_MALFORMED;
  if (source - 1 >= part) return MPCA_ERROR_MALFORMED;
  const uint8_t own = m.parts[part].flags, from = m.parts[source - 1].flags;
  if (!(from & format::kPartFlagAligned)) return MPCA_ERROR_MALFORMED;
  if ((own & format::kPartFlagSimilarity) != (from & format::kPartFlagSimilarity)) return MPCA_ERROR_MALFORMED;
  const int entries = (own & format::kPartFlagSimilarity) ? kSimilarityEntries : format::kAlignEntries;
  if (mask == 0 || mask >> entries) return MPCA_ERROR_MALFORMED;
  return MPCA_OK;
}

}  // namespace

mpca_status ParseHeader(const ChunkView& chunk, const OpenOptions& options, Model* m) {
  if (chunk.length < format::kHeaderPayloadSize) return MPCA_ERROR_MALFORMED;
  format::ByteReader in(chunk.payload, chunk.length);
  m->vertex_count = in.U32();
  m->frame_count = in.U32();
  m->triangle_count = in.U32();
  m->fps = in.F32();
  m->method = in.U8();
  uint8_t flags = in.U8();
  in.U16();  // reserved
  m->component_count = in.U32();
  m->aligned = (flags & format::kHeaderFlagAligned) != 0;
  // Later minor versions may append fields: the rest of the payload is ignored.
  const uint8_t expected_method = m->version_major == 1   ? format::kMethodPca
                                  : m->version_major == 3 ? format::kMethodWindows
                                                          : format::kMethodParts;  // 2 and 4 to 8
  if (m->method != expected_method) return MPCA_ERROR_MALFORMED;
  if (!(std::isfinite(m->fps) && m->fps > 0)) return MPCA_ERROR_MALFORMED;
  if (m->vertex_count == 0 || m->frame_count == 0) return MPCA_ERROR_MALFORMED;
  if (m->vertex_count > options.max_vertices || m->frame_count > options.max_frames ||
      m->triangle_count > options.max_triangles)
    return MPCA_ERROR_LIMIT_EXCEEDED;
  return MPCA_OK;
}

mpca_status OpenModel(const uint8_t* data, size_t size, const OpenOptions& options,
                      Memory& memory, Model* m) {
  // Version 3 has its own chunk set (windows); its windows are 1.0 or 2.0 streams.
  if (data && size >= format::kFileHeaderSize && std::memcmp(data, format::kMagic, sizeof format::kMagic) == 0 &&
      data[8] == 3 && data[9] == 0) {
    if (options.outer) return MPCA_ERROR_MALFORMED;  // a window is a version 1 or 2 stream
    return OpenWindowedModel(data, size, options, memory, m);
  }
  m->next_offset = size;  // a version 1 or 2 file is read whole
  Chunks chunks;
  format::WalkOptions walk;
  walk.verify_crc = options.verify_crc;
  format::ContainerVersion version;
  mpca_status s = format::WalkContainer(data, size, walk, &version, Collect, &chunks);
  m->version_major = version.major;
  m->version_minor = version.minor;
  if (s != MPCA_OK) return s;
  const bool parts = version.major >= 2;  // 2 or 4 to 8 (3 is opened above)
  const bool mesh_prediction = version.major >= 4;
  const bool rans = version.major >= 5;  // width 8 in any array
  const bool map_references = version.major >= 6;  // PALN runs from earlier parts' maps
  const bool table_references = version.major >= 7;  // width 8 with an earlier array's tables
  const bool welded = version.major >= 8;  // predictor 4 and PART's twins
  const Model* outer = options.outer;
  if (outer && version.major != 1 && version.major != 2) return MPCA_ERROR_MALFORMED;  // spec 4.10
  // A window's stream uses the outer file's connectivity and metadata.
  if (outer && (chunks.seen[kTopo] || chunks.seen[kMeta])) return MPCA_ERROR_MALFORMED;
  for (int slot : {kHead, kTopo, kMean, kBases, kCoef})
    if (!chunks.seen[slot] && !(slot == kTopo && outer)) return MPCA_ERROR_MISSING_CHUNK;
  if (parts != chunks.seen[kParts]) return parts ? MPCA_ERROR_MISSING_CHUNK : MPCA_ERROR_MALFORMED;
  if (!parts && chunks.seen[kPartAlign]) return MPCA_ERROR_MALFORMED;  // PALN is a version 2 chunk
  if ((s = ParseHeader(chunks.slot[kHead], options, m)) != MPCA_OK) return s;
  if (!parts && m->component_count > m->frame_count) return MPCA_ERROR_MALFORMED;
  if (m->aligned != chunks.seen[kAlign])
    return m->aligned ? MPCA_ERROR_MISSING_CHUNK : MPCA_ERROR_MALFORMED;

  const uint32_t n = m->vertex_count, frames = m->frame_count;
  if (outer) {
    if (n != outer->vertex_count || m->triangle_count != outer->triangle_count || m->fps != outer->fps ||
        frames != options.outer_frames)
      return MPCA_ERROR_MALFORMED;
    m->triangles = outer->triangles;
    m->topology_coder = outer->topology_coder;
    m->shares_triangles = true;
  } else if ((s = DecodeTopology(chunks.slot[kTopo].payload, chunks.slot[kTopo].length, n, m->triangle_count,
                                 memory, &m->triangles, &m->topology_coder)) != MPCA_OK) {
    // The triangle table is allocated only after Draco has decoded that many
    // faces, so a header cannot make the decoder reserve memory on its own.
    return s;
  }
  if (m->aligned) {
    format::ByteReader in(chunks.slot[kAlign].payload, chunks.slot[kAlign].length);
    if ((s = DecodeMaps(in, frames, false, rans, memory, &m->alignment)) != MPCA_OK) return s;
    if (in.remaining() != 0) return MPCA_ERROR_MALFORMED;
  }

  if (parts) {
    if ((s = ParsePartTable(chunks.slot[kParts], memory, m)) != MPCA_OK) return s;
    // A version 4 file of one part holding every vertex in input order (a
    // single-pass PCA that takes mesh prediction) reconstructs as a version
    // 1 file does: into the output, without the blend.
    Part& only = m->parts[0];
    bool identity = mesh_prediction && m->part_count == 1 && only.vertex_count == n;
    for (uint32_t i = 0; identity && i < n; ++i) identity = only.vertices[i] == i;
    if (identity) {
      memory.Free(only.vertices);
      memory.Free(only.weights);
      memory.Free(only.write);
      only.vertices = nullptr;
      only.weights = nullptr;
      only.write = nullptr;
    }
  } else {
    if (!(m->parts = memory.Array<Part>(1))) return memory.status();
    m->parts[0] = Part();
    m->part_count = 1;
    m->parts[0].vertex_count = n;
    m->parts[0].component_count = m->component_count;
  }
  format::ByteReader mean_in(chunks.slot[kMean].payload, chunks.slot[kMean].length);
  format::ByteReader bases_in(chunks.slot[kBases].payload, chunks.slot[kBases].length);
  format::ByteReader coef_in(chunks.slot[kCoef].payload, chunks.slot[kCoef].length);
  RansHistory mean_tables(memory), bases_tables(memory), coefficient_tables(memory);
  ChunkTables tables;
  if (table_references) tables = {&mean_tables, &bases_tables, &coefficient_tables};
  Adjacency adjacency;
  uint64_t work = 0;  // neighbour visits, bounded by kMaxMeshPredictionWork (spec 6)
  if (mesh_prediction && (s = BuildModelAdjacency(*m, memory, &adjacency)) != MPCA_OK) {
    memory.Free(adjacency.offsets);
    memory.Free(adjacency.indices);
    memory.Free(adjacency.local);
    return s;
  }
  for (uint32_t p = 0; p < m->part_count; ++p) {
    if (!mesh_prediction) {
      if ((s = DecodePartTables(mean_in, bases_in, coef_in, frames, memory, &m->parts[p], nullptr, rans, tables)) !=
          MPCA_OK)
        return s;
      continue;
    }
    Part& part = m->parts[p];
    const uint64_t max_work = std::min(options.max_mesh_prediction_work, kMaxMeshPredictionWork);
    s = DecodeMeshPredictedPart(mean_in, bases_in, coef_in, frames, adjacency, max_work, rans, welded, tables, memory,
                                &part, &work);
    if (s != MPCA_OK) break;
  }
  memory.Free(adjacency.offsets);
  memory.Free(adjacency.indices);
  memory.Free(adjacency.local);
  for (RansHistory* h : {&mean_tables, &bases_tables, &coefficient_tables}) h->Release();
  if (s != MPCA_OK) return s;
  if (mean_in.remaining() || bases_in.remaining() || coef_in.remaining()) return MPCA_ERROR_MALFORMED;

  if (parts) {
    // PALN holds one map array per part whose flag asks for it, in part order.
    bool any = false;
    for (uint32_t p = 0; p < m->part_count; ++p) any |= (m->parts[p].flags & format::kPartFlagAligned) != 0;
    if (any != chunks.seen[kPartAlign]) return any ? MPCA_ERROR_MISSING_CHUNK : MPCA_ERROR_MALFORMED;
    if (any) {
      format::ByteReader in(chunks.slot[kPartAlign].payload, chunks.slot[kPartAlign].length);
      MapIntegers integers{memory};
      RansHistory map_tables(memory);
      if (map_references && (s = integers.Allocate(*m)) != MPCA_OK) return s;
      for (uint32_t p = 0; p < m->part_count; ++p) {
        if (!(m->parts[p].flags & format::kPartFlagAligned)) continue;
        const size_t before = in.position();
        const bool similarity = (m->parts[p].flags & format::kPartFlagSimilarity) != 0;
        RunReference reference;
        const RunReference* referenced = nullptr;
        if (map_references) {
          const uint32_t source = in.U32();
          reference.mask = in.U16();
          if (!in.ok()) return MPCA_ERROR_TRUNCATED;
          if ((s = CheckMapReference(*m, p, source, reference.mask)) != MPCA_OK) return s;
          if (source) {
            reference.values = integers.values[source - 1];
            reference.steps = integers.steps[source - 1];
            referenced = &reference;
          }
        }
        if ((s = DecodeMaps(in, frames, similarity, rans, memory, &m->parts[p].alignment, referenced,
                            map_references ? &integers : nullptr, p,
                            table_references ? &map_tables : nullptr)) != MPCA_OK)
          return s;
        m->parts[p].stream_bytes += in.position() - before;
      }
      if (in.remaining() != 0) return MPCA_ERROR_MALFORMED;
    }
  }
  return MPCA_OK;
}

void FreeModel(Memory& memory, Model* m) {
  for (uint32_t w = 0; m->windows && w < m->window_count; ++w) FreeModel(memory, &m->windows[w]);
  memory.Free(m->windows);
  memory.Free(m->window_first);
  memory.Free(m->window_offset);
  memory.Free(m->window_size);
  m->windows = nullptr;
  m->window_first = nullptr;
  m->window_offset = nullptr;
  m->window_size = nullptr;
  m->window_count = m->windows_loaded = 0;
  for (uint32_t p = 0; m->parts && p < m->part_count; ++p) {
    Part& part = m->parts[p];
    for (void* array : {static_cast<void*>(part.vertices), static_cast<void*>(part.weights),
                        static_cast<void*>(part.write),
                        static_cast<void*>(part.mean), static_cast<void*>(part.bases),
                        static_cast<void*>(part.coefficients), static_cast<void*>(part.alignment),
                        static_cast<void*>(part.representative)})
      memory.Free(array);
  }
  memory.Free(m->parts);
  memory.Free(m->alignment);
  if (!m->shares_triangles) memory.Free(m->triangles);
  m->parts = nullptr;
  m->part_count = 0;
  m->alignment = nullptr;
  m->triangles = nullptr;
}

}  // namespace mpca::dec
