// The C API over the decoder: argument checks, limits, and a catch-all so
// that no C++ exception (from Draco's use of the C++ heap) crosses into C.
#include <cstring>
#include <new>

#include "codec/dec_model.h"
#include "mpca/mpca.h"

struct mpca_decoder {
  mpca::dec::Memory memory;
  mpca::dec::Model model;
};

namespace {
constexpr uint64_t kDefaultMaxMemory = uint64_t(2) << 30;

template <class T>
T Tighten(T requested, T ceiling) { return requested != 0 && requested < ceiling ? requested : ceiling; }
}  // namespace

extern "C" {

const char* mpca_status_string(mpca_status status) {
  switch (status) {
    case MPCA_OK: return "ok";
    case MPCA_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case MPCA_ERROR_OUT_OF_RANGE: return "frame out of range";
    case MPCA_ERROR_BUFFER_TOO_SMALL: return "output buffer too small";
    case MPCA_ERROR_NOT_MPCA: return "not an mpca file (bad signature)";
    case MPCA_ERROR_UNSUPPORTED_VERSION: return "unsupported major version";
    case MPCA_ERROR_TRUNCATED: return "truncated file";
    case MPCA_ERROR_CRC_MISMATCH: return "chunk crc mismatch";
    case MPCA_ERROR_UNKNOWN_CRITICAL_CHUNK: return "unknown critical chunk";
    case MPCA_ERROR_MALFORMED: return "malformed chunk";
    case MPCA_ERROR_MISSING_CHUNK: return "required chunk missing";
    case MPCA_ERROR_DUPLICATE_CHUNK: return "duplicate chunk";
    case MPCA_ERROR_TRAILING_DATA: return "data after the end chunk";
    case MPCA_ERROR_ENTROPY: return "corrupt compressed stream";
    case MPCA_ERROR_TOPOLOGY: return "corrupt connectivity";
    case MPCA_ERROR_LIMIT_EXCEEDED: return "over the decoder's limits";
    case MPCA_ERROR_OUT_OF_MEMORY: return "out of memory";
  }
  return "unknown status";
}

mpca_status mpca_decoder_create(const void* data, size_t size, const mpca_allocator* allocator,
                                const mpca_limits* limits, mpca_decoder** out) {
  if (out == nullptr) return MPCA_ERROR_INVALID_ARGUMENT;
  *out = nullptr;
  if (data == nullptr && size != 0) return MPCA_ERROR_INVALID_ARGUMENT;
  if (allocator && (!allocator->alloc || !allocator->free)) return MPCA_ERROR_INVALID_ARGUMENT;
  mpca::dec::OpenOptions options;
  uint64_t max_memory = kDefaultMaxMemory;
  if (limits) {
    options.max_vertices = Tighten(limits->max_vertices, options.max_vertices);
    options.max_frames = Tighten(limits->max_frames, options.max_frames);
    max_memory = Tighten(limits->max_memory, max_memory);
  }
  mpca::dec::Memory bootstrap(allocator, max_memory);
  void* raw = bootstrap.Raw(sizeof(mpca_decoder));
  if (!raw) return bootstrap.status();
  mpca_decoder* d = new (raw) mpca_decoder{bootstrap, {}};
  mpca_status s;
  try {
    s = mpca::dec::OpenModel(static_cast<const uint8_t*>(data), size, options, d->memory, &d->model);
  } catch (const std::bad_alloc&) {
    s = MPCA_ERROR_OUT_OF_MEMORY;
  } catch (...) {
    s = MPCA_ERROR_MALFORMED;
  }
  if (s != MPCA_OK) {
    mpca_decoder_destroy(d);
    return s;
  }
  *out = d;
  return MPCA_OK;
}

void mpca_decoder_destroy(mpca_decoder* d) {
  if (!d) return;
  mpca::dec::Memory memory = d->memory;
  mpca::dec::FreeModel(memory, &d->model);
  d->~mpca_decoder();
  memory.Free(d);
}

mpca_status mpca_decoder_info(const mpca_decoder* d, mpca_info* out) {
  if (!d || !out) return MPCA_ERROR_INVALID_ARGUMENT;
  const mpca::dec::Model& m = d->model;
  std::memset(out, 0, sizeof *out);
  out->vertex_count = m.vertex_count;
  out->triangle_count = m.triangle_count;
  out->frame_count = m.frame_count;
  out->component_count = m.component_count;
  out->part_count = m.part_count;
  out->frames_per_second = m.fps;
  out->version_major = m.version_major;
  out->version_minor = m.version_minor;
  out->method = m.method;
  out->aligned = m.aligned ? 1 : 0;
  return MPCA_OK;
}

mpca_status mpca_decoder_part(const mpca_decoder* d, uint32_t index, mpca_part_info* out) {
  if (!d || !out) return MPCA_ERROR_INVALID_ARGUMENT;
  if (index >= d->model.part_count) return MPCA_ERROR_OUT_OF_RANGE;
  const mpca::dec::Part& p = d->model.parts[index];
  std::memset(out, 0, sizeof *out);
  out->vertex_count = p.vertex_count;
  out->shared_vertex_count = p.shared_count;
  out->component_count = p.component_count;
  out->own_alignment = p.alignment ? 1 : 0;
  out->stream_bytes = p.stream_bytes;
  return MPCA_OK;
}

mpca_status mpca_decoder_part_vertices(const mpca_decoder* d, uint32_t index, uint32_t* vertices,
                                       size_t capacity) {
  if (!d || !vertices) return MPCA_ERROR_INVALID_ARGUMENT;
  if (index >= d->model.part_count) return MPCA_ERROR_OUT_OF_RANGE;
  const mpca::dec::Part& p = d->model.parts[index];
  if (capacity < p.vertex_count) return MPCA_ERROR_BUFFER_TOO_SMALL;
  for (uint32_t i = 0; i < p.vertex_count; ++i) vertices[i] = p.vertices ? p.vertices[i] : i;
  return MPCA_OK;
}

mpca_status mpca_decoder_triangles(const mpca_decoder* d, uint32_t* indices, size_t capacity) {
  if (!d || (!indices && d->model.triangle_count)) return MPCA_ERROR_INVALID_ARGUMENT;
  size_t need = size_t(d->model.triangle_count) * 3;
  if (capacity < need) return MPCA_ERROR_BUFFER_TOO_SMALL;
  if (need) std::memcpy(indices, d->model.triangles, need * sizeof(uint32_t));
  return MPCA_OK;
}

mpca_status mpca_decoder_decode_frame(const mpca_decoder* d, uint32_t frame, float* positions,
                                      size_t stride_bytes, size_t buffer_bytes) {
  if (!d || !positions || stride_bytes < 12 || stride_bytes % 4 != 0)
    return MPCA_ERROR_INVALID_ARGUMENT;
  const mpca::dec::Model& m = d->model;
  if (frame >= m.frame_count) return MPCA_ERROR_OUT_OF_RANGE;
  uint64_t need = uint64_t(m.vertex_count - 1) * stride_bytes + 12;
  if (buffer_bytes < need) return MPCA_ERROR_BUFFER_TOO_SMALL;
  mpca::dec::ReconstructFrame(m, frame, positions, stride_bytes / 4);
  return MPCA_OK;
}

}  // extern "C"
