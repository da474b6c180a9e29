// glTF 2.0 (.gltf / .glb) animation evaluated into world-space vertex
// positions: node hierarchy, TRS channels (LINEAR, STEP, CUBICSPLINE),
// quaternion slerp, skins with inverse bind matrices, morph-target weights.
//
// Conventions (those of ../shared/corpus/README.md and its three.js bakes):
// frame k is at t = min(k / fps, duration) for k = 0 .. round(duration * fps);
// vertices are those of every triangle primitive of every mesh in the
// default scene, in depth-first pre-order of the nodes, primitives in order,
// each primitive's vertices in accessor order; skinned meshes ignore their
// own node transform, as the glTF specification says.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "codec/common/animation.h"

namespace mpca::io {

struct GltfOptions {
  double fps = 30.0;
  std::string clip = "0";  // a clip's name, or its index
  // Largest baked animation (frames x vertices x 3) accepted; a file
  // asking for more is refused before anything is sampled.
  double max_coordinates = 4e9;
};

Animation ReadGltf(const std::string& path, const GltfOptions& options);

// A clip loaded and checked once, then sampled a range of frames at a time
// (what a windowed encode reads, so that the bake is never held whole).
// ReadGltf is this with one range of every frame.
class GltfClip {
 public:
  GltfClip(const std::string& path, const GltfOptions& options);
  ~GltfClip();
  GltfClip(const GltfClip&) = delete;
  GltfClip& operator=(const GltfClip&) = delete;
  uint32_t vertex_count() const;
  uint32_t frame_count() const;
  const std::vector<uint32_t>& triangles() const;
  // Frames [first, first + count) into out, 3 * vertex_count floats each.
  void Bake(uint32_t first, uint32_t count, float* out) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace mpca::io
