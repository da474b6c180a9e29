// One entry point for every input kind, chosen from the path: .pc2 (with an
// OBJ topology), .gltf / .glb, a single .obj, a directory of .obj frames, or
// a printf pattern of frames.
#pragma once
#include <string>

#include "codec/common/animation.h"

namespace mpca::io {

struct InputOptions {
  std::string topology;   // PC2 only; default: the .obj beside the .pc2
  double fps = 30.0;      // PC2 and OBJ carry no rate; glTF is sampled at it
  std::string clip = "0"; // glTF only
};

Animation ReadAnimation(const std::string& path, const InputOptions& options);

}  // namespace mpca::io
