// Version 6 map references (spec/mpca_format.md, section 4.9): a part's
// PALN run may be predicted from the same run of an earlier part's maps,
// which on a body whose parts move together removes most of what the
// part's own maps would code. Shared by the encoder and the decoder so
// that both predict alike.
#pragma once
#include <cmath>
#include <cstdint>

namespace mpca {

// A referenced run's prediction of one element: the source part's integer
// `source` (its final value, after its own reference), rescaled from the
// source run's step to this run's in binary64, rounded half up and clamped
// to int32. Both steps are finite and >= 0 (the quantized array's rule); a
// run of step 0 is predicted by 0. No FMA can form here: the sum's other
// operand is a quotient.
inline int32_t MapReferencePrediction(int32_t source, float source_step, float step) {
  if (!(step > 0)) return 0;
  const double p = std::floor(double(source) * double(source_step) / double(step) + 0.5);
  if (p >= 2147483647.0) return INT32_MAX;
  if (p <= -2147483648.0) return INT32_MIN;
  return int32_t(p);
}

// Bytes before each part's PALN array in a version 6 file: the source part
// (u32: 0 none, s: part s - 1) and the mask of referenced runs (u16).
inline constexpr uint32_t kMapReferenceBytes = 6;

}  // namespace mpca
