// Quantized arrays: `runs` runs of `run_length` integers, each run with its
// own step, stored as an integer stream (spec/mpca_format.md, "Quantized
// array"). Decoding checks every size against the chunk before allocating.
#pragma once
#include <cstdint>

#include "codec/dec/dec_memory.h"
#include "codec/dec/dec_rans.h"
#include "format/byte_reader.h"

namespace mpca::dec {

// Each element's earlier neighbours (element indices) of an array over a
// part's vertices, for predictor 3 (codec/common/mesh_neighbours.h):
// element j's are indices[offsets[j] .. offsets[j + 1]).
struct MeshLists {
  const uint32_t* offsets = nullptr;
  const uint32_t* indices = nullptr;
  // Version 8: predictor 4 is allowed. Its representatives and welded
  // lists (codec/common/mesh_neighbours.h) when the part has twins; null
  // when it has none, where predictor 4 is predictor 3.
  bool welded = false;
  const uint32_t* representative = nullptr;
  const uint32_t* welded_offsets = nullptr;
  const uint32_t* welded_indices = nullptr;
};

// What an array may use besides version 1 and 2's predictors and widths:
// predictor 3 (a version 4 or 5 MEAN or BASE array) and width 8 (any array
// of a version 5 file).
struct ArrayRules {
  bool mesh = false;
  bool rans = false;
  bool welded = false;  // predictor 4 too (a version 8 MEAN or BASE array)
};

// A version 6 PALN array's runs predicted from an earlier part's maps
// (spec section 4.9): run r, where bit r of `mask` is set, adds to each
// decoded integer the source's integer of the same element, rescaled from
// the source's step to this run's (MapReferencePrediction).
struct RunReference {
  const int32_t* values = nullptr;  // the source's integers, runs x run_length
  const float* steps = nullptr;     // the source's steps, one per run
  uint32_t mask = 0;
};

// The integers and steps of an array as decoded (before the steps multiply
// them), for an array a later one may reference; each runs * run_length and
// runs entries, owned by the caller.
struct IntegerOutput {
  int32_t* values = nullptr;
  float* steps = nullptr;
};

// Reads a quantized array whose shape the header already fixed and writes
// out[r * run_length + i] = q * step[r] into `out` (runs * run_length floats).
// Predictor 3 is accepted only with `mesh` (a version 4 to 7 MEAN or BASE
// array), width 8 only with `rans` (version 5 and later). With `history`
// (version 7: the chunk's width-8 arrays so far) a width-8 array may code
// with an earlier one's tables, and is added to it.
mpca_status DecodeQuantizedArray(format::ByteReader& in, uint32_t runs, uint32_t run_length,
                                 Memory& memory, float* out, const MeshLists* mesh = nullptr, bool rans = false,
                                 const RunReference* reference = nullptr, const IntegerOutput* integers = nullptr,
                                 RansHistory* history = nullptr);

// The checks of DecodeQuantizedArray that need no memory, on a copy of the
// reader: callers run it before allocating the array's destination, so
// counts a header forged without matching payload allocate nothing.
mpca_status CheckQuantizedArray(format::ByteReader in, uint32_t runs, uint32_t run_length,
                                const ArrayRules& rules = {});

}  // namespace mpca::dec
