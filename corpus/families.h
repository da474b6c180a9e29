// Generated animations of the kinds the shared corpus lacks, so that the
// encoder's defaults are measured on more than the corpus: cloth, water,
// soft bodies, skinned single-mesh characters, still and noisy meshes.
// Deterministic (a fixed-seed generator for the noise) and sized by the
// caller, so a test can make small ones and a benchmark large ones.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "codec/common/animation.h"

namespace mpca::corpus {

enum class Family {
  kRigidPieces,  // separate boxes, each moving rigidly (components, own maps)
  kBiped,        // one connected skinned mesh: torso, head, two-segment arms and legs
  kQuadruped,    // one connected skinned mesh: body, neck + head, tail, four two-segment legs
  kWaves,        // a grid displaced in place by travelling waves (water)
  kFlag,         // a grid pinned along one edge, fluttering in wind
  kDrape,        // a grid falling onto a sphere and settling over it
  kSoftBody,     // a sphere bouncing with squash, stretch and surface jiggle
  kNoisyStill,   // a still mesh with small independent noise on every vertex
  kNearStill,    // a mesh that barely moves (a slow, tiny sway)
  kCrossing,     // the rigid pieces carried together along a path across the scene, turning (parts share motion)
  kSeamedBiped,  // the biped as a textured export has it: vertices split where its UV charts meet (SplitAtSeams)
};

struct FamilyOptions {
  uint32_t resolution = 24;  // grid side, or rings of the sphere-based meshes
  uint32_t frames = 60;
  double fps = 30.0;
};

// Every family, and its name as mpca-gen spells it.
const std::vector<Family>& AllFamilies();
std::string FamilyName(Family family);
// Throws Error for an unknown name.
Family FamilyFromName(const std::string& name);

Animation GenerateFamily(Family family, const FamilyOptions& options);

// The animation with its vertices split where box-projected UV charts
// meet, as an exporter writes a textured mesh: each triangle's chart is
// the dominant axis (with sign) of its normal in frame 0, and a vertex on
// triangles of several charts becomes one copy per chart (the copies move
// together exactly). Vertices are numbered chart by chart, in order of
// first use, as exporters lay out UV islands.
Animation SplitAtSeams(const Animation& animation);

}  // namespace mpca::corpus
