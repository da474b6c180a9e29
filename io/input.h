// One entry point for every input kind, chosen from the path: .pc2 (with an
// OBJ topology), .gltf / .glb, a single .obj, a directory of .obj frames, or
// a printf pattern of frames.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "io/gltf_reader.h"
#include "io/pc2.h"

#include "codec/common/animation.h"

namespace mpca::io {

struct InputOptions {
  std::string topology;   // PC2 only; default: the .obj beside the .pc2
  double fps = 30.0;      // PC2 and OBJ carry no rate; glTF is sampled at it
  std::string clip = "0"; // glTF only
};

Animation ReadAnimation(const std::string& path, const InputOptions& options);

// An input read a range of frames at a time: PC2 caches and OBJ sequences
// from their files on each call, glTF sampled from its clip loaded once
// (memory is one range, not the sequence); a single OBJ is one frame. Each
// range is validated with frame numbers of the whole input.
class FrameReader {
 public:
  FrameReader(const std::string& path, const InputOptions& options);
  uint32_t vertex_count() const { return head_.vertex_count; }
  uint32_t frame_count() const { return head_.frame_count; }
  size_t triangle_count() const { return head_.triangle_count(); }
  Animation Read(uint32_t first, uint32_t count) const;

 private:
  std::string path_;
  bool pc2_ = false;
  Pc2Info info_;
  std::vector<std::string> obj_frames_;  // an OBJ sequence's files, in frame order
  std::shared_ptr<const GltfClip> gltf_;
  Animation head_;   // counts, triangles, fps and source; all frames unless pc2_
};

}  // namespace mpca::io
