// The C API over the decoder: argument checks, limits, and a catch-all so
// that no C++ exception (from Draco's use of the C++ heap) crosses into C.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <new>

#include "codec/dec/dec_model.h"
#include "mpca/mpca.h"

struct mpca_decoder {
  mpca::dec::Memory memory;
  mpca::dec::Model model;
  mpca::dec::OpenOptions options;  // kept for mpca_decoder_append
};

namespace {
constexpr uint64_t kDefaultMaxMemory = uint64_t(2) << 30;

// A span no buffer can have: what a product past 64 bits saturates to, so
// an absurd stride reads as "buffer too small", never as a wrapped size.
constexpr uint64_t kNoBuffer = UINT64_MAX;

// a * b + c, or kNoBuffer when it does not fit in 64 bits.
uint64_t CheckedSpan(uint64_t a, uint64_t b, uint64_t c) {
  if (a != 0 && b > (kNoBuffer - 1 - c) / a) return kNoBuffer;
  return a * b + c;
}

// Bytes a frame laid out with `stride` spans, or 0 when the stride is not
// a usable one (below 12 bytes or not float aligned).
uint64_t FrameSpan(const mpca::dec::Model& m, size_t stride) {
  if (stride < 12 || stride % 4 != 0) return 0;
  return m.vertex_count ? CheckedSpan(uint64_t(m.vertex_count - 1), stride, 12) : 0;
}

// The model whose parts mpca_decoder_part describes: the file's, or the
// first window's in a version 3 file.
const mpca::dec::Model& PartsModel(const mpca_decoder* d) {
  return d->model.window_count ? d->model.windows[0] : d->model;
}

template <class T>
T Tighten(T requested, T ceiling) { return requested != 0 && requested < ceiling ? requested : ceiling; }
}  // namespace

extern "C" {

uint32_t mpca_version(void) {
  return MPCA_VERSION_MAJOR * 10000u + MPCA_VERSION_MINOR * 100u + MPCA_VERSION_PATCH;
}

const char* mpca_status_string(mpca_status status) {
  switch (status) {
    case MPCA_OK: return "ok";
    case MPCA_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case MPCA_ERROR_OUT_OF_RANGE: return "frame out of range";
    case MPCA_ERROR_BUFFER_TOO_SMALL: return "output buffer too small";
    case MPCA_ERROR_NOT_YET_LOADED: return "frame not loaded yet (streaming)";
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

}  // extern "C"

namespace {
mpca_status Create(const void* data, size_t size, const mpca_allocator* allocator, const mpca_limits* limits,
                   bool streaming, mpca_decoder** out) {
  if (out == nullptr) return MPCA_ERROR_INVALID_ARGUMENT;
  *out = nullptr;
  if (data == nullptr && size != 0) return MPCA_ERROR_INVALID_ARGUMENT;
  if (allocator && (!allocator->alloc || !allocator->free)) return MPCA_ERROR_INVALID_ARGUMENT;
  mpca::dec::OpenOptions options;
  options.streaming = streaming;
  uint64_t max_memory = kDefaultMaxMemory;
  if (limits) {
    options.max_vertices = Tighten(limits->max_vertices, options.max_vertices);
    options.max_frames = Tighten(limits->max_frames, options.max_frames);
    options.max_triangles = Tighten(limits->max_triangles, options.max_triangles);
    if (limits->reserved != 0) return MPCA_ERROR_INVALID_ARGUMENT;
    max_memory = Tighten(limits->max_memory, max_memory);
  }
  mpca::dec::Memory bootstrap(allocator, max_memory);
  void* raw = bootstrap.Raw(sizeof(mpca_decoder));
  if (!raw) return bootstrap.status();
  mpca_decoder* d = new (raw) mpca_decoder{bootstrap, {}, options};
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
}  // namespace

extern "C" {

mpca_status mpca_decoder_create(const void* data, size_t size, const mpca_allocator* allocator,
                                const mpca_limits* limits, mpca_decoder** out) {
  return Create(data, size, allocator, limits, false, out);
}

mpca_status mpca_decoder_create_streaming(const void* data, size_t size, const mpca_allocator* allocator,
                                          const mpca_limits* limits, mpca_decoder** out) {
  return Create(data, size, allocator, limits, true, out);
}

mpca_status mpca_decoder_append(mpca_decoder* d, const void* data, size_t size) {
  if (!d || (data == nullptr && size != 0)) return MPCA_ERROR_INVALID_ARGUMENT;
  try {
    return mpca::dec::AppendChunks(static_cast<const uint8_t*>(data), size, d->options, d->memory, &d->model);
  } catch (const std::bad_alloc&) {
    return MPCA_ERROR_OUT_OF_MEMORY;
  } catch (...) {
    return MPCA_ERROR_MALFORMED;
  }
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
  // Any maps count: the mesh's global ones or a part's own (a file whose
  // every part has its own maps has no global ALGN but is aligned), in any
  // window opened.
  bool aligned = false;
  auto any_maps = [&aligned](const mpca::dec::Model& model) {
    aligned |= model.aligned;
    for (uint32_t p = 0; p < model.part_count; ++p) aligned |= model.parts[p].alignment != nullptr;
  };
  any_maps(m);
  for (uint32_t w = 0; w < m.windows_loaded; ++w) any_maps(m.windows[w]);
  out->aligned = aligned ? 1 : 0;
  out->part_count = PartsModel(d).part_count;
  out->window_count = m.window_count ? m.window_count : 1;
  out->frames_available = mpca::dec::FramesAvailable(m);
  out->bytes_read = m.next_offset;
  return MPCA_OK;
}

mpca_status mpca_decoder_part(const mpca_decoder* d, uint32_t index, mpca_part_info* out) {
  if (!d || !out) return MPCA_ERROR_INVALID_ARGUMENT;
  const mpca::dec::Model& m = PartsModel(d);
  if (index >= m.part_count) return MPCA_ERROR_OUT_OF_RANGE;
  const mpca::dec::Part& p = m.parts[index];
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
  const mpca::dec::Model& m = PartsModel(d);
  if (index >= m.part_count) return MPCA_ERROR_OUT_OF_RANGE;
  const mpca::dec::Part& p = m.parts[index];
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
  return mpca_decoder_decode_frames(d, frame, 1, positions, stride_bytes, 0, buffer_bytes);
}

mpca_status mpca_decoder_decode_frames(const mpca_decoder* d, uint32_t first, uint32_t count,
                                       float* positions, size_t stride_bytes,
                                       size_t frame_stride_bytes, size_t buffer_bytes) {
  if (!d || !positions) return MPCA_ERROR_INVALID_ARGUMENT;
  const mpca::dec::Model& m = d->model;
  const uint64_t span = FrameSpan(m, stride_bytes);
  if (span == 0) return MPCA_ERROR_INVALID_ARGUMENT;
  if (count > 1 && (frame_stride_bytes < span || frame_stride_bytes % 4 != 0))
    return MPCA_ERROR_INVALID_ARGUMENT;
  if (count == 0 || first >= m.frame_count || count > m.frame_count - first)
    return MPCA_ERROR_OUT_OF_RANGE;
  const uint64_t need = span == kNoBuffer ? kNoBuffer : CheckedSpan(uint64_t(count - 1), frame_stride_bytes, span);
  if (need == kNoBuffer || buffer_bytes < need) return MPCA_ERROR_BUFFER_TOO_SMALL;
  if (first + count > mpca::dec::FramesAvailable(m)) return MPCA_ERROR_NOT_YET_LOADED;
  for (uint32_t j = 0; j < count; ++j)
    mpca::dec::ReconstructFrame(m, first + j, positions + uint64_t(j) * (frame_stride_bytes / 4),
                                stride_bytes / 4);
  return MPCA_OK;
}

mpca_status mpca_decoder_decode_time(const mpca_decoder* d, double seconds, float* positions,
                                     size_t stride_bytes, size_t buffer_bytes) {
  if (!d || !positions || !std::isfinite(seconds)) return MPCA_ERROR_INVALID_ARGUMENT;
  const mpca::dec::Model& m = d->model;
  const uint64_t span = FrameSpan(m, stride_bytes);
  if (span == 0) return MPCA_ERROR_INVALID_ARGUMENT;
  if (span == kNoBuffer || buffer_bytes < span) return MPCA_ERROR_BUFFER_TOO_SMALL;
  constexpr double kSlack = 1e-3;  // of a frame: absorbs t = f / fps rounding
  const double last = double(m.frame_count - 1);
  double position = seconds * double(m.fps);
  if (position < -kSlack || position > last + kSlack) return MPCA_ERROR_OUT_OF_RANGE;
  position = position < 0 ? 0 : (position > last ? last : position);
  const uint32_t frame0 = uint32_t(position);  // <= last after the clamp
  const float alpha = float(position - frame0);
  const uint32_t frame1 = alpha > 0 ? frame0 + 1 : frame0;
  if (frame1 >= mpca::dec::FramesAvailable(m)) return MPCA_ERROR_NOT_YET_LOADED;
  mpca::dec::ReconstructBetween(m, frame0, frame1, alpha, positions, stride_bytes / 4);
  return MPCA_OK;
}

mpca_status mpca_decoder_normals(const mpca_decoder* d, const float* positions,
                                 size_t position_stride_bytes, size_t positions_bytes,
                                 float* normals, size_t normal_stride_bytes, size_t normals_bytes) {
  if (!d || !positions || !normals) return MPCA_ERROR_INVALID_ARGUMENT;
  const mpca::dec::Model& m = d->model;
  const uint64_t position_span = FrameSpan(m, position_stride_bytes);
  const uint64_t normal_span = FrameSpan(m, normal_stride_bytes);
  if (position_span == 0 || normal_span == 0) return MPCA_ERROR_INVALID_ARGUMENT;
  if (position_span == kNoBuffer || normal_span == kNoBuffer || positions_bytes < position_span ||
      normals_bytes < normal_span)
    return MPCA_ERROR_BUFFER_TOO_SMALL;
  const size_t ps = position_stride_bytes / 4, ns = normal_stride_bytes / 4;
  for (uint32_t v = 0; v < m.vertex_count; ++v) {
    float* n = normals + uint64_t(v) * ns;
    n[0] = n[1] = n[2] = 0.0f;
  }
  // Triangle indices were range-checked when the file was opened.
  for (uint32_t t = 0; t < m.triangle_count; ++t) {
    const uint32_t* tri = m.triangles + 3 * uint64_t(t);
    const float* a = positions + uint64_t(tri[0]) * ps;
    const float* b = positions + uint64_t(tri[1]) * ps;
    const float* c = positions + uint64_t(tri[2]) * ps;
    const float u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const float w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    // |u x w| is twice the area: the sum is area weighted.
    const float cross[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                            u[0] * w[1] - u[1] * w[0]};
    for (int corner = 0; corner < 3; ++corner) {
      float* n = normals + uint64_t(tri[corner]) * ns;
      n[0] += cross[0]; n[1] += cross[1]; n[2] += cross[2];
    }
  }
  for (uint32_t v = 0; v < m.vertex_count; ++v) {
    float* n = normals + uint64_t(v) * ns;
    const float length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (length > 0 && std::isfinite(length)) {
      const float inv = 1.0f / length;
      n[0] *= inv; n[1] *= inv; n[2] *= inv;
    } else {
      n[0] = n[1] = n[2] = 0.0f;
    }
  }
  return MPCA_OK;
}

}  // extern "C"
