// Per-frame affine alignment (Alexa & Mueller 2000): T_k maps frame k onto
// the first frame, centred on its centroid, in the least-squares sense. The
// stream stores the inverse D_k = T_k^-1, the map the decoder applies.
#pragma once
#include <array>
#include <vector>

#include "codec/common/animation.h"

namespace mpca::enc {

using AffineMap = std::array<double, 12>;  // row-major 3x4 [L | t]

AffineMap IdentityMap();

// D_k for every frame. A frame whose fit is ill-conditioned (a collapsed or
// degenerate frame) gets a translation-only map instead. Frames are fitted
// independently, on up to `threads` threads (0 = all cores): the same maps
// for any count.
std::vector<AffineMap> FitAlignment(const Animation& animation, int threads = 1);

// Similarity parameters (rotation vector, translation, ln scale; see
// codec/common/similarity_map.h) of the map from the first frame, centred, to each
// frame, by Umeyama's least-squares fit.
using SimilarityParams = std::array<double, 7>;
std::vector<SimilarityParams> FitSimilarity(const Animation& animation);

// The inverse of an affine map; false when L is singular.
bool InvertMap(const AffineMap& map, AffineMap* inverse);

// out[3i..3i+2] = map(in[3i..3i+2]) for n points.
void ApplyMap(const AffineMap& map, const float* in, uint32_t n, double* out);

}  // namespace mpca::enc
