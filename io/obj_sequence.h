// OBJ sequences: a directory of .obj files in natural name order, or a
// printf pattern such as "frames/%04d.obj".
#pragma once
#include <string>
#include <vector>

#include "codec/common/animation.h"

namespace mpca::io {

bool IsFramePattern(const std::string& path);  // holds a printf integer conversion
std::vector<std::string> ListObjSequence(const std::string& directory_or_pattern);

// Every frame must repeat the first frame's vertex count and faces; the
// error names the first frame that differs.
Animation ReadObjSequence(const std::string& directory_or_pattern);

// Frames [first, first + count) of a listed sequence into out (3 *
// vertex_count floats each), each checked against the first frame's
// vertex count and faces; errors name the frame's number in the sequence.
// What a windowed encode reads one window at a time.
void ReadObjFrames(const std::vector<std::string>& files, uint32_t vertex_count,
                   const std::vector<uint32_t>& triangles, uint32_t first, uint32_t count, float* out);

// Writes every frame as a pattern-named file (or directory/NNNN.obj),
// numbered from `first_number`, each file all-or-nothing.
void WriteObjSequence(const std::string& directory_or_pattern, const Animation& animation,
                      uint32_t first_number = 0);

}  // namespace mpca::io
