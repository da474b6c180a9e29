// The project's own test animations: deterministic, procedural, and small
// enough to generate inside a test. Nothing here reads ../shared/corpus.
#pragma once
#include <cstdint>
#include <vector>

#include "codec/common/animation.h"

namespace mpca::corpus {

struct CreatureOptions {
  uint32_t rings = 24;     // body tube: rings along its length
  uint32_t sides = 12;     // vertices around each ring
  uint32_t frames = 60;
  double fps = 30.0;
};

// A tube "body" that swims with a travelling bend and a breathing swell,
// moving forward and turning, plus a separate ball that bounces beside it:
// two connected components, articulated and soft motion, global motion for
// the alignment to remove, and one vertex no face uses.
Animation GenerateCreature(const CreatureOptions& options);

// The size `mpca-enc --demo` encodes: 819 vertices, 120 frames.
inline CreatureOptions DemoCreature() { return {48, 16, 120, 30.0}; }

// Two counter-clockwise triangles per cell of a side x side vertex grid
// (vertex y * side + x): the smallest mesh with a surface.
std::vector<uint32_t> GridTriangles(uint32_t side);

}  // namespace mpca::corpus
