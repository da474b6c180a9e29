// PC2 point caches (Blender / 3ds Max): a 32-byte header, then float32 xyz
// per point per sample, little-endian.
#pragma once
#include <string>

#include "codec/common/animation.h"

namespace mpca::io {

// Reads positions only; the caller supplies topology. The header's counts
// must agree with the file size exactly, so a lying header allocates nothing.
Animation ReadPc2(const std::string& path);

// The header alone, checked against the file size; then any frame range,
// so that long caches can be read a window at a time.
struct Pc2Info {
  uint32_t points = 0, samples = 0;
};
Pc2Info ReadPc2Info(const std::string& path);
void ReadPc2Frames(const std::string& path, const Pc2Info& info, uint32_t first, uint32_t count, float* out);
// Writes every frame; the header's start frame is `start_frame`.
void WritePc2(const std::string& path, const Animation& animation, uint32_t start_frame = 0);

}  // namespace mpca::io
