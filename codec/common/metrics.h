// Distortion and rate measures, shared by the encoder, the tools and the
// tests so that every number printed is computed one way.
#pragma once
#include <cstddef>

#include "codec/common/animation.h"

namespace mpca {

// ||A - E(A)||_F^2 with E(A) each frame's centroid repeated over its
// vertices: the KG error's denominator (Karni & Gotsman 2004).
double KgDenominator(const Animation& original);

// Bounding-box diagonal over all frames.
double BoundingDiagonal(const Animation& animation);

struct ErrorReport {
  double kg_percent = 0;        // 100 ||A - A~||_F / ||A - E(A)||_F
  double max_error = 0;         // largest vertex distance over all frames
  double bbox_diagonal = 0;     // of the original over all frames
  double max_error_ratio = 0;   // max_error / bbox_diagonal
  double rms_error = 0;
};

// `decoded` has the original's layout: [frame][vertex][xyz].
ErrorReport MeasureError(const Animation& original, const float* decoded);

// Bits per vertex per frame.
double Bpvf(size_t bytes, uint32_t vertex_count, uint32_t frame_count);

}  // namespace mpca
