// Refinement of one layout of parts: quantize, write, decode and measure
// until the target holds, requantizing maps and means as the step moves.
#pragma once
#include <memory>
#include <vector>

#include "codec/enc/enc_finish.h"
#include "codec/enc/enc_layout.h"

namespace mpca::enc {

// Where an encode of a layout ended: each part's maps and the budget and
// step its smallest file was made at. Eq. 6 smoothing keeps the parts and
// moves a few border vertices between them, so the smoothed layout's
// encode starts from here instead of repeating the per-part map trial and
// the search for the step (each round of which redoes every part's PCA).
struct LayoutStart {
  std::vector<char> own_alignment, similarity;  // per part
  std::vector<std::shared_ptr<const TimeSubspace>> own_subspace;  // per part, null for most
  double pca_budget = 0, noise_step = 0;
};

// The layout's smallest file that met the target (or the one nearest it),
// unfinished: FinishBest writes the kept candidate at the final zstd level.
// `start`, when given and of the layout's part count, replaces the map
// trial and the first step; `ended`, when given, receives this encode's.
Unfinished EncodeLayout(const Animation& a, const EncodeOptions& o, const MeshGraph& graph, Layout layout,
                          double budget, const LayoutStart* start = nullptr, LayoutStart* ended = nullptr);

}  // namespace mpca::enc
