// Encoder side of quantized arrays (spec/mpca_format.md, "Quantized array").
#pragma once
#include <cstdint>
#include <vector>

#include "codec/enc/enc_rans.h"
#include "format/byte_writer.h"
#include "format/format_shared.h"

namespace mpca::enc {

struct QuantizedArray {
  uint32_t runs = 0, run_length = 0;
  std::vector<float> steps;   // one per run
  std::vector<int32_t> values;  // runs * run_length, run-major
};

// Rounds value / step to the nearest integer, clamped to the int32 range
// the stream can carry. A zero step quantizes everything to zero.
int32_t QuantizeValue(double value, double step);

// The mesh's adjacency (codec/common/mesh_neighbours.h), built once per
// encode and shared by every array predicted over it.
struct MeshAdjacency {
  std::vector<uint32_t> offsets, indices;
};
MeshAdjacency AdjacencyOf(const std::vector<uint32_t>& triangles, uint32_t vertex_count);

// Each element's earlier neighbours (element indices) of an array over a
// part's vertices, for predictor 3: element j's are
// indices[offsets[j] .. offsets[j + 1]). `work` counts the neighbour visits
// building them took (spec section 6 bounds the file's total).
struct MeshElements {
  std::vector<uint32_t> offsets, indices;
  uint64_t work = 0;
  // Predictor 4 (version 8), after AddTwins: each element's representative
  // and the representatives' lists of earlier welded neighbours; empty
  // when the part has no twins.
  std::vector<uint32_t> representative, welded_offsets, welded_indices;
};
// `vertices`: the part's input vertex ids in array order; null: every
// vertex in input order.
MeshElements ElementsOf(const MeshAdjacency& adjacency, const std::vector<uint32_t>* vertices, uint32_t vertex_count);

// The twins of a part's elements (PART's twins array, spec 4.8): t_j = j - j'
// for the latest earlier element j' whose values in every run of `mean`
// and `bases` equal element j's (split copies of a vertex), else 0.
std::vector<uint32_t> TwinsOf(const QuantizedArray& mean, const QuantizedArray& bases);

// Adds predictor 4's lists to `e` for the part's `twins` (none: e is left
// as it is); `vertices` as ElementsOf. Returns the neighbour visits.
uint64_t AddTwins(const MeshAdjacency& adjacency, const std::vector<uint32_t>* vertices, uint32_t vertex_count,
                  const std::vector<uint32_t>& twins, MeshElements* e);

// Appends the array; the predictor that compresses smaller is chosen and
// returned. Predictors above `max_predictor` are not tried (a version 1.0
// stream allows predictors 0 and 1 only); predictor 3 (mesh) is tried only
// with `mesh`, the vertices of the array's elements (run length = their count).
// With `rans` (a version 5 stream), width 8 (rANS) is tried too, and
// *rans_used tells whether it was taken. `saved`, when given: the bytes the
// choice saved, in the trial compression, over what a 1.0 or 2.0 array
// could do (zstd, predictors 0 to 2); 0 when it saved nothing.
// With `history` as well (a version 7 stream: the chunk's width-8 arrays
// so far), width 8 may reuse an earlier array's tables, and a width-8
// array is added to it.
uint8_t WriteQuantizedArray(format::ByteWriter& out, const QuantizedArray& array, int zstd_level,
                            uint8_t max_predictor = format::kPredictLinear, const MeshElements* mesh = nullptr,
                            size_t* saved = nullptr, bool rans = false, bool* rans_used = nullptr,
                            RansHistory* history = nullptr);

// Estimated bits of the array's values under its best predictor: the
// zero-order entropy of the residuals, a fast stand-in for the zstd size
// when the encoder compares candidate settings.
double EstimateBits(const QuantizedArray& array);

}  // namespace mpca::enc
