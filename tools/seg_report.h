// The files of mpca-seg that a rigging or LOD tool (parts.json) or a person
// (index.html) reads.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "codec/common/animation.h"
#include "codec/enc/enc_segment.h"

namespace mpca::tools {

// parts.json: for each part its vertices (input order), its border vertices
// (those sharing a mesh edge with another part) and its motion: complexity
// (mean, max) and displacement from the first frame (RMS, max, in scene
// units). up is 0, 1, 2 for x, y, z.
std::vector<uint8_t> PartsJson(const Animation& a, const enc::Segmentation& seg, int up);

// index.html beside the pictures: the pictures, and parts.glb in an
// interactive three.js view (loaded from a CDN, so that view needs a network;
// the pictures do not).
std::vector<uint8_t> IndexHtml(const std::string& input, uint32_t part_count, char up);

}  // namespace mpca::tools
