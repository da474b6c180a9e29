// Version 3: a file of time windows (spec/mpca_format.md section 4.10).
// HEAD, TOPO and the seek table WNDX come first; each WIND chunk holds a
// complete version 1 or 2 stream for a range of frames, without TOPO, which
// is opened with the outer model's connectivity. A streamed prefix opens
// with the windows it holds; AppendChunks adds later ones as they arrive.
#include <cstring>

#include "codec/dec/dec_model.h"
#include "codec/dec/dec_topology.h"
#include "format/byte_reader.h"
#include "format/format_shared.h"

namespace mpca::dec {
namespace {

using format::ChunkView;

struct Walk {
  const OpenOptions* options;
  Memory* memory;
  Model* m;
  bool seen_head = false, seen_topo = false, seen_index = false;
  uint64_t accepted_end = 0;  // file offset just past the last chunk accepted
};

mpca_status ParseIndex(const ChunkView& chunk, Memory& memory, Model* m) {
  const uint32_t w = m->window_count;
  if (uint64_t(chunk.length) != uint64_t(w) * format::kWindowEntrySize) return MPCA_ERROR_MALFORMED;
  // Each array is made valid before the next is asked for: FreeModel walks
  // `windows` on any failure.
  if (!(m->windows = memory.Array<Model>(w))) return memory.status();
  for (uint32_t i = 0; i < w; ++i) m->windows[i] = Model();
  m->window_first = memory.Array<uint32_t>(w);
  m->window_offset = memory.Array<uint64_t>(w);
  m->window_size = memory.Array<uint64_t>(w);
  if (!m->window_first || !m->window_offset || !m->window_size) return memory.status();
  format::ByteReader in(chunk.payload, chunk.length);
  uint64_t next_frame = 0, next_offset = chunk.offset + format::kChunkHeaderSize + chunk.length +
                                         format::kChunkTrailerSize;
  for (uint32_t i = 0; i < w; ++i) {
    const uint32_t first = in.U32(), count = in.U32();
    const uint64_t offset = in.U64(), size = in.U64();
    // Windows tile the frames in order, and their chunks follow the index
    // back to back: the table is checked whole before any window is read.
    if (first != next_frame || count == 0 || offset != next_offset ||
        size < format::kChunkHeaderSize + format::kChunkTrailerSize + format::kFileHeaderSize ||
        size > UINT64_MAX - offset)
      return MPCA_ERROR_MALFORMED;
    m->window_first[i] = first;
    m->windows[i].frame_count = count;
    m->window_offset[i] = offset;
    m->window_size[i] = size;
    next_frame += count;
    next_offset = offset + size;
  }
  if (next_frame != m->frame_count) return MPCA_ERROR_MALFORMED;
  return MPCA_OK;
}

mpca_status OpenWindow(const ChunkView& chunk, const OpenOptions& options, Memory& memory, Model* m) {
  if (m->windows_loaded >= m->window_count) return MPCA_ERROR_MALFORMED;  // more windows than WNDX lists
  const uint32_t w = m->windows_loaded;
  if (chunk.offset != m->window_offset[w] ||
      format::kChunkHeaderSize + uint64_t(chunk.length) + format::kChunkTrailerSize != m->window_size[w])
    return MPCA_ERROR_MALFORMED;
  OpenOptions inner = options;
  inner.streaming = false;
  inner.outer = m;
  inner.outer_frames = m->windows[w].frame_count;
  Model& window = m->windows[w];
  window = Model();
  const mpca_status s = OpenModel(chunk.payload, chunk.length, inner, memory, &window);
  if (s != MPCA_OK) {
    FreeModel(memory, &window);
    window.frame_count = inner.outer_frames;
    return s;
  }
  ++m->windows_loaded;
  return MPCA_OK;
}

mpca_status VisitChunk(Walk& walk, const ChunkView& chunk) {
  Model* m = walk.m;
  switch (chunk.type) {
    case format::kChunkHeader: {
      if (walk.seen_head) return MPCA_ERROR_DUPLICATE_CHUNK;
      walk.seen_head = true;
      if (chunk.length < format::kHeaderV3PayloadSize) return MPCA_ERROR_MALFORMED;
      if (mpca_status s = ParseHeader(chunk, *walk.options, m); s != MPCA_OK) return s;
      if (m->aligned) return MPCA_ERROR_MALFORMED;  // maps live in the windows
      format::ByteReader in(chunk.payload + format::kHeaderPayloadSize, 4);
      m->window_count = in.U32();
      if (m->window_count == 0 || m->window_count > m->frame_count) return MPCA_ERROR_MALFORMED;
      return MPCA_OK;
    }
    case format::kChunkTopology:
      if (walk.seen_topo) return MPCA_ERROR_DUPLICATE_CHUNK;
      walk.seen_topo = true;
      return DecodeTopology(chunk.payload, chunk.length, m->vertex_count, m->triangle_count, *walk.memory,
                            &m->triangles, &m->topology_coder);
    case format::kChunkWindowIndex:
      if (walk.seen_index) return MPCA_ERROR_DUPLICATE_CHUNK;
      if (!walk.seen_topo) return MPCA_ERROR_MISSING_CHUNK;  // spec 4.10: HEAD, TOPO, WNDX, then windows
      walk.seen_index = true;
      return ParseIndex(chunk, *walk.memory, m);
    case format::kChunkWindow:
      if (!walk.seen_index) return MPCA_ERROR_MISSING_CHUNK;
      return OpenWindow(chunk, *walk.options, *walk.memory, m);
    case format::kChunkMetadata:
      if (m->seen_metadata) return MPCA_ERROR_DUPLICATE_CHUNK;  // across appends too
      m->seen_metadata = true;
      return MPCA_OK;
    case format::kChunkEnd: {
      if (m->windows_loaded != m->window_count) return MPCA_ERROR_MISSING_CHUNK;
      uint64_t components = 0;
      for (uint32_t w = 0; w < m->window_count; ++w) components += m->windows[w].component_count;
      return components == m->component_count ? MPCA_OK : MPCA_ERROR_MALFORMED;
    }
    case format::kChunkAlignment: case format::kChunkMean: case format::kChunkBases:
    case format::kChunkCoefficients: case format::kChunkParts: case format::kChunkPartAlignment:
      return MPCA_ERROR_MALFORMED;  // tables live inside the windows
    default:
      return (chunk.flags & format::kChunkFlagCritical) ? MPCA_ERROR_UNKNOWN_CRITICAL_CHUNK : MPCA_OK;
  }
}

mpca_status Visit(void* context, const ChunkView& chunk) {
  Walk& walk = *static_cast<Walk*>(context);
  const mpca_status s = VisitChunk(walk, chunk);
  // The end chunk counts as read only once the walker has checked it
  // (empty, nothing after it): see the callers.
  if (s == MPCA_OK && chunk.type != format::kChunkEnd)
    walk.accepted_end = chunk.offset + format::kChunkHeaderSize + chunk.length + format::kChunkTrailerSize;
  return s;
}

}  // namespace

mpca_status OpenWindowedModel(const uint8_t* data, size_t size, const OpenOptions& options, Memory& memory,
                              Model* m) {
  m->version_major = 3;
  m->version_minor = uint16_t(data[10] | data[11] << 8);
  Walk walk{&options, &memory, m};
  format::WalkOptions walk_options;
  walk_options.verify_crc = options.verify_crc;
  walk_options.allow_unterminated = options.streaming;
  bool ended = false;
  const mpca_status s = format::WalkChunks(data + format::kFileHeaderSize, size - format::kFileHeaderSize,
                                           format::kFileHeaderSize, true, walk_options, Visit, &walk, &ended);
  if (s != MPCA_OK) return s;
  // A stream opens once its first window is in; a whole file needs them all.
  if (!walk.seen_topo || !walk.seen_index || m->windows_loaded == 0) return ended ? MPCA_ERROR_MISSING_CHUNK
                                                                                 : MPCA_ERROR_TRUNCATED;
  m->ended = ended;
  m->next_offset = size;
  return MPCA_OK;
}

mpca_status AppendChunks(const uint8_t* data, size_t size, const OpenOptions& options, Memory& memory,
                         Model* m) {
  if (m->window_count == 0 || m->ended) return MPCA_ERROR_INVALID_ARGUMENT;  // nothing more can follow
  Walk walk{&options, &memory, m, true, true, true, m->next_offset};
  format::WalkOptions walk_options;
  walk_options.verify_crc = options.verify_crc;
  walk_options.allow_unterminated = true;
  bool ended = false;
  const mpca_status s =
      format::WalkChunks(data, size, size_t(m->next_offset), false, walk_options, Visit, &walk, &ended);
  // Chunks before a bad one stay accepted (their windows usable); the next
  // append continues after the last accepted chunk (mpca_info.bytes_read).
  m->next_offset = s == MPCA_OK ? m->next_offset + size : walk.accepted_end;
  if (s == MPCA_OK) m->ended = ended;
  return s;
}

uint32_t FramesAvailable(const Model& m) {
  if (m.window_count == 0) return m.frame_count;
  if (m.windows_loaded == 0) return 0;
  const uint32_t last = m.windows_loaded - 1;
  return m.window_first[last] + m.windows[last].frame_count;
}

const Model& ModelOfFrame(const Model& m, uint32_t frame, uint32_t* local) {
  if (m.window_count == 0) {
    *local = frame;
    return m;
  }
  // Binary search over the loaded windows' first frames.
  uint32_t lo = 0, hi = m.windows_loaded;
  while (hi - lo > 1) {
    const uint32_t mid = lo + (hi - lo) / 2;
    if (m.window_first[mid] <= frame) lo = mid; else hi = mid;
  }
  *local = frame - m.window_first[lo];
  return m.windows[lo];
}

}  // namespace mpca::dec
