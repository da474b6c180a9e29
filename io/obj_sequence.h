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

// Writes every frame as a pattern-named file (or directory/NNNN.obj),
// numbered from `first_number`, each file all-or-nothing.
void WriteObjSequence(const std::string& directory_or_pattern, const Animation& animation,
                      uint32_t first_number = 0);

}  // namespace mpca::io
