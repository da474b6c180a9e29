// Which way is up, and the views of a character a person expects: front,
// side and three-quarter, upright, the whole model in frame.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "codec/common/animation.h"
#include "codec/render/render.h"

namespace mpca::tools {

// 0 = x, 1 = y, 2 = z; always the positive direction.
// glTF is +y by its specification. Otherwise (PC2, OBJ: Blender writes +z,
// most other tools +y) the axis is measured: never the rest pose's thinnest
// axis (a body's depth, a cloth's normal), and of the other two the one
// whose lowest or highest point stays put over the clip (ground contact, a
// pinned edge), +y (else +z) unless the other is at least twice as steady;
// a single frame keeps +y, or +z when y is the thinnest. The rule
// and what it gave on the corpus are in docs/segmentation-pictures.md.
int DetectUpAxis(const Animation& a, bool from_gltf);

// Parses "auto", "x", "y" or "z" (mpca-seg --up); throws Error otherwise.
int UpAxisFromName(const std::string& name, const Animation& a, bool from_gltf);

// Front (looking along the thinnest horizontal axis of the rest pose: the
// fullest silhouette), side (along the longest) and three-quarter (45
// degrees between), each with `up` pointing up in the picture.
std::array<View, 3> UprightViews(const std::vector<float>& rest, int up);

}  // namespace mpca::tools
