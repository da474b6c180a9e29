/* mpca decoder C API. Compiles as C99 and as C++.
 *
 * Contract, for every function below:
 *   - no exceptions cross this boundary and no global state is kept;
 *   - every input buffer may come from an untrusted source: malformed input
 *     yields a status code, never a crash or an out-of-bounds access;
 *   - an open decoder is read-only: several threads may decode different
 *     (or the same) frames from one decoder at the same time, each into its
 *     own output buffer.
 */
#ifndef MPCA_MPCA_H_
#define MPCA_MPCA_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(_WIN32)
#define MPCA_API
#else
#define MPCA_API __attribute__((visibility("default")))
#endif

/* The library's version; mpca_version() returns the same numbers at run
 * time (major * 10000 + minor * 100 + patch). */
#define MPCA_VERSION_MAJOR 0
#define MPCA_VERSION_MINOR 3
#define MPCA_VERSION_PATCH 0
MPCA_API uint32_t mpca_version(void);

/* Status codes. Values are stable across releases; new codes are only added.
 * 0 is success; the others are grouped by kind. */
typedef enum mpca_status {
  MPCA_OK = 0,
  /* caller errors */
  MPCA_ERROR_INVALID_ARGUMENT = 1,
  MPCA_ERROR_OUT_OF_RANGE = 2,      /* frame index or time outside the sequence */
  MPCA_ERROR_BUFFER_TOO_SMALL = 3,
  MPCA_ERROR_NOT_YET_LOADED = 4,    /* a streamed file's frame whose window has not been appended yet */
  /* container errors */
  MPCA_ERROR_NOT_MPCA = 10,         /* signature missing */
  MPCA_ERROR_UNSUPPORTED_VERSION = 11, /* newer major version */
  MPCA_ERROR_TRUNCATED = 12,        /* data ends inside a structure */
  MPCA_ERROR_CRC_MISMATCH = 13,
  MPCA_ERROR_UNKNOWN_CRITICAL_CHUNK = 14,
  MPCA_ERROR_MALFORMED = 15,        /* a field holds an impossible value */
  MPCA_ERROR_MISSING_CHUNK = 16,
  MPCA_ERROR_DUPLICATE_CHUNK = 17,
  MPCA_ERROR_TRAILING_DATA = 18,
  /* payload errors */
  MPCA_ERROR_ENTROPY = 20,          /* a zstd stream did not decode as declared */
  MPCA_ERROR_TOPOLOGY = 21,         /* the Draco connectivity did not decode or disagrees */
  /* resource errors */
  MPCA_ERROR_LIMIT_EXCEEDED = 30,   /* a count is over the caller's limits */
  MPCA_ERROR_OUT_OF_MEMORY = 31
} mpca_status;

/* A short English name for a status ("crc mismatch"); never NULL. */
MPCA_API const char* mpca_status_string(mpca_status status);

/* Allocator hook: every allocation the decoder makes itself goes through it
 * (Draco's connectivity decoder, run once inside mpca_decoder_open, uses the
 * C++ heap). alloc returns NULL on failure. */
typedef struct mpca_allocator {
  void* opaque;
  void* (*alloc)(void* opaque, size_t size);
  void (*free)(void* opaque, void* address);
} mpca_allocator;

/* Limits that the caller can tighten. Zero in a field means the default,
 * which is also the ceiling (spec/mpca_format.md, "Decoder limits"). */
typedef struct mpca_limits {
  uint32_t max_vertices;    /* default 16 777 216 */
  uint32_t max_frames;      /* default 16 777 216 */
  uint64_t max_memory;      /* bytes live at once through the allocator (tables, scratch, zstd's
                               context, one max_align_t of bookkeeping per block), default 2 GiB */
  uint32_t max_triangles;   /* default 33 554 432; checked before Draco decodes the connectivity
                               (Draco's own working memory is outside the allocator hook) */
  uint32_t reserved;        /* set to 0 */
} mpca_limits;

typedef struct mpca_decoder mpca_decoder;

typedef struct mpca_info {
  uint32_t vertex_count;
  uint32_t triangle_count;
  uint32_t frame_count;
  uint32_t component_count; /* K, PCA bases */
  uint32_t part_count;      /* 1 for single-pass PCA */
  float frames_per_second;
  uint16_t version_major;   /* 1 to 8 (spec/mpca_format.md section 2): 4 adds mesh prediction, 5 rANS, 6 map references, 7 table references, 8 twins */
  uint16_t version_minor;
  uint8_t method;           /* 0 = single-pass PCA, 1 = per-part PCA, 2 = time windows (version 3) */
  uint8_t aligned;          /* 1 when any maps are applied: the global ALGN or a part's own PALN */
  uint32_t window_count;    /* time windows: 1 unless version 3 (component_count sums them; parts
                               are the first window's) */
  uint32_t frames_available; /* frames decodable now: frame_count, unless a stream is arriving */
  uint64_t bytes_read;       /* streaming: bytes of the file accepted so far (the next append starts
                                there); the file size otherwise */
} mpca_info;

/* Parses and validates a whole file held in memory. The caller keeps
 * ownership of `data`; the decoder does not reference it after returning.
 * `allocator` and `limits` may be NULL. On success *out is a decoder that
 * must be released with mpca_decoder_destroy; on failure *out is NULL. */
MPCA_API mpca_status mpca_decoder_create(const void* data, size_t size,
                                         const mpca_allocator* allocator,
                                         const mpca_limits* limits,
                                         mpca_decoder** out);
MPCA_API void mpca_decoder_destroy(mpca_decoder* decoder);

/* Streaming (version 3 files, whose time windows follow the header): opens a
 * prefix of the file that ends after whole chunks and holds at least the
 * first window, so playback can start before the rest arrives. Frames of
 * windows not yet appended give MPCA_ERROR_NOT_YET_LOADED. A complete file,
 * or a version 1 or 2 file, opens as with mpca_decoder_create. */
MPCA_API mpca_status mpca_decoder_create_streaming(const void* data, size_t size,
                                                   const mpca_allocator* allocator,
                                                   const mpca_limits* limits,
                                                   mpca_decoder** out);
/* Adds the bytes that follow what the decoder has read (mpca_info's
 * bytes_read): whole chunks (one or more windows, then the end chunk). On an
 * error, the chunks before the bad one stay accepted and bytes_read says
 * where the next append must start. The decoder checks each window's offset
 * and size against the seek table, not its content: bytes from elsewhere
 * that happen to match are not detected (each chunk's CRC still is). Not to
 * be called while another thread decodes with the same decoder. */
MPCA_API mpca_status mpca_decoder_append(mpca_decoder* decoder, const void* data, size_t size);

MPCA_API mpca_status mpca_decoder_info(const mpca_decoder* decoder, mpca_info* out);

typedef struct mpca_part_info {
  uint32_t vertex_count;        /* including vertices shared with other parts */
  uint32_t shared_vertex_count; /* vertices blended with another part */
  uint32_t component_count;     /* k_i */
  uint8_t own_alignment;        /* 1 when the part has its own affine maps */
  uint64_t stream_bytes;        /* bytes of the part's tables in the file */
} mpca_part_info;

/* Describes part `index` (< part_count). */
MPCA_API mpca_status mpca_decoder_part(const mpca_decoder* decoder, uint32_t index,
                                       mpca_part_info* out);

/* Copies part `index`'s input vertex ids (distinct, in the part's stream
 * order) into `vertices`, which holds `capacity` values (at least the
 * part's vertex_count). */
MPCA_API mpca_status mpca_decoder_part_vertices(const mpca_decoder* decoder, uint32_t index,
                                                uint32_t* vertices, size_t capacity);

/* Copies 3 * triangle_count vertex indices (counter-clockwise, as encoded)
 * into `indices`, which holds `capacity` uint32 values. */
MPCA_API mpca_status mpca_decoder_triangles(const mpca_decoder* decoder,
                                            uint32_t* indices, size_t capacity);

/* Reconstructs frame `frame` (0-based) without decoding any other frame:
 * vertex i's x, y, z floats go to (char*)positions + i * stride_bytes.
 * stride_bytes >= 12 and a multiple of 4; the buffer spans
 * (vertex_count - 1) * stride_bytes + 12 bytes, `buffer_bytes` says how many
 * it has. Allocates nothing. Cost O(vertex_count * component_count). */
MPCA_API mpca_status mpca_decoder_decode_frame(const mpca_decoder* decoder,
                                               uint32_t frame, float* positions,
                                               size_t stride_bytes, size_t buffer_bytes);

/* Decodes `count` consecutive frames from `first`: frame first + j goes to
 * (char*)positions + j * frame_stride_bytes, laid out as in
 * mpca_decoder_decode_frame. frame_stride_bytes >= the span of one frame
 * and a multiple of 4; `buffer_bytes` covers all of them. */
MPCA_API mpca_status mpca_decoder_decode_frames(const mpca_decoder* decoder, uint32_t first,
                                                uint32_t count, float* positions,
                                                size_t stride_bytes, size_t frame_stride_bytes,
                                                size_t buffer_bytes);

/* Reconstructs the mesh at `seconds`: frame f is shown at
 * f / frames_per_second, and between two frames each vertex moves on the
 * straight line between its two positions (so a game can play at any rate).
 * Valid times are 0 <= seconds <= (frame_count - 1) / frames_per_second, a
 * thousandth of a frame of slack at either end being clamped; others give
 * MPCA_ERROR_OUT_OF_RANGE. Layout, allocation and cost as decode_frame
 * (twice the arithmetic between frames). */
MPCA_API mpca_status mpca_decoder_decode_time(const mpca_decoder* decoder, double seconds,
                                              float* positions, size_t stride_bytes,
                                              size_t buffer_bytes);

/* Per-vertex normals from the topology: the area-weighted sum of the
 * normals of the triangles around each vertex, of unit length (0, 0, 0 for a
 * vertex on no triangle of non-zero area). `positions` is a decoded frame
 * (layout as decode_frame, `positions_bytes` long); normal i goes to
 * (char*)normals + i * normal_stride_bytes. The two may interleave in one
 * buffer (positions at offset 0, normals at 12, both strides 24). Allocates
 * nothing; cost O(vertex_count + triangle_count). */
MPCA_API mpca_status mpca_decoder_normals(const mpca_decoder* decoder, const float* positions,
                                          size_t position_stride_bytes, size_t positions_bytes,
                                          float* normals, size_t normal_stride_bytes,
                                          size_t normals_bytes);

#ifdef __cplusplus
}
#endif
#endif /* MPCA_MPCA_H_ */
