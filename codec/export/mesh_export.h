// A mesh with per-vertex colours as PLY (vertex colours) and as a glTF
// binary (COLOR_0), for viewing a decomposition in any mesh viewer.
#pragma once
#include <string>
#include <vector>

#include "codec/render/render.h"

namespace mpca::tools {

void WriteColouredPly(const std::string& path, const std::vector<float>& positions,
                      const std::vector<uint32_t>& triangles, const std::vector<Rgb>& colours);
// With part ids, each vertex also carries `_PART` and the mesh's extras name the parts.
void WriteColouredGlb(const std::string& path, const std::vector<float>& positions,
                      const std::vector<uint32_t>& triangles, const std::vector<Rgb>& colours,
                      const std::vector<uint32_t>& part_of_vertex = {});

}  // namespace mpca::tools
