// Wavefront OBJ: vertex positions ("v") and faces ("f", 1-based or negative
// relative indices, v/vt/vn forms). Polygons are fan-triangulated; every
// other statement is ignored.
#pragma once
#include <string>
#include <vector>

#include "codec/common/animation.h"

namespace mpca::io {

struct ObjMesh {
  std::vector<float> positions;     // xyz per vertex
  std::vector<uint32_t> triangles;  // after triangulation
  size_t face_count = 0;            // faces as written, before triangulation
  uint32_t vertex_count() const { return uint32_t(positions.size() / 3); }
};

ObjMesh ReadObj(const std::string& path);
// Writes one frame of `animation` with its triangles.
void WriteObjFrame(const std::string& path, const Animation& animation, uint32_t frame);

}  // namespace mpca::io
