// The per-part map trial: parts of a layout may trade the global maps (or
// none) for their own, similarity or affine, where the estimated rate says
// so (spec/decomposition.md, "Choices by rate").
#pragma once
#include <memory>

#include "codec/enc/enc_layout.h"

namespace mpca::enc {

// Whether parts may trade the global maps (or none) for their own.
bool MayTryOwnMaps(const Animation& a, const EncodeOptions& o);

// The per-part map trial: a part's own maps can make a rigid part nearly
// static; they are kept where the estimated rate, maps included, beats
// what the part has now (the global maps, or none). Updates the layout's
// parts, candidates, allocation and estimate. `global_frames` are the
// layout's (only their maps' cost is read). Only a winner's PCA is kept
// past its part's trial.
void TryOwnMaps(const Animation& a, const EncodeOptions& o, double budget,
                const std::shared_ptr<const Prepared>& global_frames, Layout* layout);

}  // namespace mpca::enc
