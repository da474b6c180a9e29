// Opening a stream: walk the chunks, check the header against the limits,
// then decode each table with sizes fixed by the header.
#include <cmath>
#include <initializer_list>

#include "codec/dec_int_stream.h"
#include "codec/dec_model.h"
#include "codec/dec_topology.h"
#include "format/byte_reader.h"
#include "format/format_shared.h"

namespace mpca::dec {
namespace {

using format::ChunkView;

enum Slot { kHead, kTopo, kAlign, kMean, kBases, kCoef, kSlotCount };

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
  if (chunk.type == format::kChunkEnd || chunk.type == format::kChunkMetadata) return MPCA_OK;
  return (chunk.flags & format::kChunkFlagCritical) ? MPCA_ERROR_UNKNOWN_CRITICAL_CHUNK : MPCA_OK;
}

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
  if (m->method != format::kMethodPca) return MPCA_ERROR_MALFORMED;
  if (!(std::isfinite(m->fps) && m->fps > 0)) return MPCA_ERROR_MALFORMED;
  if (m->vertex_count == 0 || m->frame_count == 0) return MPCA_ERROR_MALFORMED;
  if (m->component_count > m->frame_count) return MPCA_ERROR_MALFORMED;
  if (m->vertex_count > options.max_vertices || m->frame_count > options.max_frames)
    return MPCA_ERROR_LIMIT_EXCEEDED;
  return MPCA_OK;
}

// A quantized-array chunk must hold exactly the array.
mpca_status DecodeArrayChunk(const ChunkView& chunk, uint32_t runs, uint32_t run_length,
                             Memory& memory, float* out) {
  format::ByteReader in(chunk.payload, chunk.length);
  mpca_status s = DecodeQuantizedArray(in, runs, run_length, memory, out);
  if (s != MPCA_OK) return s;
  return in.remaining() == 0 ? MPCA_OK : MPCA_ERROR_MALFORMED;
}

// Interleaves planar runs (all x, then all y, then all z) in place order:
// the stream keeps coordinates planar because each plane predicts better.
void PlanarToInterleaved(const float* planar, uint32_t n, float* xyz) {
  for (uint32_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) xyz[3 * i + c] = planar[uint64_t(c) * n + i];
}

}  // namespace

mpca_status OpenModel(const uint8_t* data, size_t size, const OpenOptions& options,
                      Memory& memory, Model* m) {
  Chunks chunks;
  format::WalkOptions walk;
  walk.verify_crc = options.verify_crc;
  format::ContainerVersion version;
  mpca_status s = format::WalkContainer(data, size, walk, &version, Collect, &chunks);
  m->version_major = version.major;
  m->version_minor = version.minor;
  if (s != MPCA_OK) return s;
  for (int slot : {kHead, kTopo, kMean, kBases, kCoef})
    if (!chunks.seen[slot]) return MPCA_ERROR_MISSING_CHUNK;
  if ((s = ParseHeader(chunks.slot[kHead], options, m)) != MPCA_OK) return s;
  if (m->aligned != chunks.seen[kAlign])
    return m->aligned ? MPCA_ERROR_MISSING_CHUNK : MPCA_ERROR_MALFORMED;

  const uint32_t n = m->vertex_count, frames = m->frame_count, k = m->component_count;
  // The triangle table is allocated only after Draco has decoded that many
  // faces, so a header cannot make the decoder reserve memory on its own.
  if ((s = DecodeTopology(chunks.slot[kTopo].payload, chunks.slot[kTopo].length, n,
                          m->triangle_count, memory, &m->triangles, &m->topology_coder)) != MPCA_OK)
    return s;

  if (!(m->mean = memory.Array<float>(uint64_t(n) * 3))) return memory.status();
  if (!(m->bases = memory.Array<float>(uint64_t(n) * 3 * k))) return memory.status();
  if (!(m->coefficients = memory.Array<float>(uint64_t(frames) * k))) return memory.status();

  // Planar staging for the per-vertex tables, sized for the larger one.
  float* planar = memory.Array<float>(uint64_t(n) * 3 * (k > 0 ? k : 1));
  if (!planar) return memory.status();
  s = DecodeArrayChunk(chunks.slot[kMean], 3, n, memory, planar);
  if (s == MPCA_OK) PlanarToInterleaved(planar, n, m->mean);
  if (s == MPCA_OK) s = DecodeArrayChunk(chunks.slot[kBases], 3 * k, n, memory, planar);
  if (s == MPCA_OK)
    for (uint32_t j = 0; j < k; ++j)
      PlanarToInterleaved(planar + uint64_t(j) * 3 * n, n, m->bases + uint64_t(j) * 3 * n);
  memory.Free(planar);
  if (s != MPCA_OK) return s;

  if (k > 0) {
    // Stored per component over time (runs of M); used per frame.
    float* by_component = memory.Array<float>(uint64_t(frames) * k);
    if (!by_component) return memory.status();
    s = DecodeArrayChunk(chunks.slot[kCoef], k, frames, memory, by_component);
    if (s == MPCA_OK)
      for (uint32_t j = 0; j < k; ++j)
        for (uint32_t f = 0; f < frames; ++f)
          m->coefficients[uint64_t(f) * k + j] = by_component[uint64_t(j) * frames + f];
    memory.Free(by_component);
    if (s != MPCA_OK) return s;
  }

  if (m->aligned) {
    float* by_entry = memory.Array<float>(uint64_t(frames) * format::kAlignEntries);
    if (!(m->alignment = memory.Array<float>(uint64_t(frames) * format::kAlignEntries)) ||
        !by_entry) {
      memory.Free(by_entry);
      return memory.status();
    }
    s = DecodeArrayChunk(chunks.slot[kAlign], format::kAlignEntries, frames, memory, by_entry);
    if (s == MPCA_OK)
      for (int e = 0; e < format::kAlignEntries; ++e)
        for (uint32_t f = 0; f < frames; ++f)
          m->alignment[uint64_t(f) * format::kAlignEntries + e] = by_entry[uint64_t(e) * frames + f];
    memory.Free(by_entry);
    if (s != MPCA_OK) return s;
  }
  return MPCA_OK;
}

void FreeModel(Memory& memory, Model* m) {
  memory.Free(m->mean);
  memory.Free(m->bases);
  memory.Free(m->coefficients);
  memory.Free(m->alignment);
  memory.Free(m->triangles);
  m->mean = m->bases = m->coefficients = m->alignment = nullptr;
  m->triangles = nullptr;
}

}  // namespace mpca::dec
