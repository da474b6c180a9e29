// The decoded, dequantized contents of an mpca file: what reconstruction
// reads. A file is a set of parts (one, covering every vertex, in version
// 1 files); each part has its own PCA. Layouts: mean[3n] holds x y z per
// part vertex; the bases are in chunks of kBasisLanes coordinates (see
// BasisIndex); coefficients[M][k]; alignment maps are [M][12], the
// row-major 3x4 map [L | t] from aligned space to frame space.
#pragma once
#include <cstdint>

#include "codec/dec/dec_memory.h"
#include "format/container_reader.h"

namespace mpca::dec {

// Bases are stored chunk by chunk: kBasisLanes consecutive coordinates (x y
// z of successive vertices) of basis 0, the same coordinates of basis 1,
// ..., then the next chunk; the last, shorter chunk holds the remaining r
// coordinates the same way. Reconstruction sums a chunk over every basis
// reading memory in order, which a prefetcher follows (one plane per basis
// is k streams at once). Exactly 3n * k floats, no padding.
constexpr uint32_t kBasisLanes = 16;

// Index of coordinate `coord` (3 * vertex + axis) of basis j in a part of
// n vertices and k bases.
inline uint64_t BasisIndex(uint32_t n, uint32_t k, uint32_t j, uint64_t coord) {
  const uint64_t full = 3 * uint64_t(n) / kBasisLanes * kBasisLanes;  // coordinates in whole chunks
  if (coord < full) return (coord - coord % kBasisLanes) * k + uint64_t(j) * kBasisLanes + coord % kBasisLanes;
  return full * k + uint64_t(j) * (3 * uint64_t(n) - full) + (coord - full);
}

struct Part {
  uint32_t vertex_count = 0, component_count = 0;
  uint32_t shared_count = 0;         // vertices this part shares with another
  uint32_t* vertices = nullptr;      // input vertex ids, distinct; nullptr = all, in order
  float* weights = nullptr;          // blend weights normalised per vertex; nullptr = 1
  // With `vertices`, how the blend writes each entry (same bits as adding
  // into a zeroed output, without the zeroing pass or the read of it):
  //   0       a later part of the vertex: out += w x;
  //   1       the vertex's first part: out = 0 + w x;
  //   1 + L   first part and weight 1, and so are the next L - 1 entries,
  //           whose ids follow this one's: out[v .. v + L) = 0 + x, a copy.
  uint32_t* write = nullptr;
  float* mean = nullptr;
  float* bases = nullptr;            // 3n * k floats, laid out by BasisIndex
  float* coefficients = nullptr;
  float* alignment = nullptr;        // the part's own maps, or nullptr
  uint8_t flags = 0;                 // PART entry flags (own maps, similarity)
  // Version 8: each element's representative (PART's twins), until MEAN
  // and BASE are decoded; nullptr when the part has no twins.
  uint32_t* representative = nullptr;
  uint64_t stream_bytes = 0;         // bytes of this part's tables in the file
};

struct Model {
  uint16_t version_major = 0, version_minor = 0;
  uint32_t vertex_count = 0, frame_count = 0, triangle_count = 0, component_count = 0;
  float fps = 0;
  uint8_t method = 0;
  bool aligned = false;              // a global alignment (ALGN) is present
  uint8_t topology_coder = 0;

  float* alignment = nullptr;        // global maps, nullptr when !aligned
  uint32_t* triangles = nullptr;
  Part* parts = nullptr;
  uint32_t part_count = 0;

  // Version 3: time windows in frame order. Window w is a version 1 or 2
  // model of frames [window_first[w], window_first[w] + windows[w].frame_count)
  // that shares this model's triangles; this model has no parts of its own.
  Model* windows = nullptr;
  uint32_t* window_first = nullptr;
  uint64_t* window_offset = nullptr;  // file offset of each WIND chunk (WNDX)
  uint64_t* window_size = nullptr;    // and its framed size
  uint32_t window_count = 0;          // declared in HEAD and WNDX
  uint32_t windows_loaded = 0;        // opened so far: all, unless streaming
  uint64_t next_offset = 0;           // bytes of the file read (streaming: where the next append starts)
  bool ended = true;                  // the end chunk has been read
  bool seen_metadata = false;         // version 3: a META has been read (at most one, across appends)
  bool shares_triangles = false;      // a window: `triangles` belongs to the outer model
};

struct OpenOptions {
  uint32_t max_vertices = 1u << 24;
  uint32_t max_frames = 1u << 24;
  uint32_t max_triangles = 1u << 25;
  // Version 4: neighbour visits predictor 3 may take (spec section 6; the
  // format's bound, lowered only by tests).
  uint64_t max_mesh_prediction_work = uint64_t(1) << 32;
  bool verify_crc = true;  // false only in tests that exercise the payload parsers
  bool streaming = false;  // version 3: a prefix ending after whole chunks opens; AppendChunks adds the rest
  // Set when opening a version 3 window's stream: the outer file's model,
  // whose N, T, fps and triangles the window must use (no TOPO or META).
  const Model* outer = nullptr;
  uint32_t outer_frames = 0;  // the window's frame count from WNDX
};

// Parses and validates a whole file, filling `model` with arrays from
// `memory`. On failure the arrays already allocated stay owned by `model`
// and are released by FreeModel.
mpca_status OpenModel(const uint8_t* data, size_t size, const OpenOptions& options,
                      Memory& memory, Model* model);
void FreeModel(Memory& memory, Model* model);

// HEAD's fields (version set in `model` first), checked against the limits.
mpca_status ParseHeader(const format::ChunkView& chunk, const OpenOptions& options, Model* model);

// Version 3 (dec_windows.cpp): opening, and appending the chunks that follow
// a streamed prefix (whole chunks, continuing at model->next_offset).
mpca_status OpenWindowedModel(const uint8_t* data, size_t size, const OpenOptions& options, Memory& memory,
                              Model* model);
mpca_status AppendChunks(const uint8_t* data, size_t size, const OpenOptions& options, Memory& memory,
                         Model* model);
// Frames that can be reconstructed now (all, unless a stream is still arriving).
uint32_t FramesAvailable(const Model& model);
// The model that holds `frame` (the window, for version 3) and the frame's index in it.
const Model& ModelOfFrame(const Model& model, uint32_t frame, uint32_t* local);

// Frame `frame` into out + i * stride_floats (i < vertex_count, 3 floats
// each). No allocation; the caller has checked `frame`.
void ReconstructFrame(const Model& model, uint32_t frame, float* out, size_t stride_floats);
// (1 - alpha) * frame0 + alpha * frame1, vertex by vertex; same contract.
void ReconstructBetween(const Model& model, uint32_t frame0, uint32_t frame1, float alpha,
                        float* out, size_t stride_floats);

}  // namespace mpca::dec
