// The in-memory animation every reader produces and the encoder consumes:
// a fixed-connectivity mesh with one position per vertex per frame.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace mpca {

// Errors carry one line for the user: "what: problem".
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Animation {
  uint32_t vertex_count = 0;
  uint32_t frame_count = 0;
  std::vector<float> positions;     // [frame][vertex][xyz]
  std::vector<uint32_t> triangles;  // 3 indices per triangle
  double fps = 30.0;
  std::string source;               // file name, for metadata and messages

  const float* Frame(uint32_t f) const { return positions.data() + size_t(f) * vertex_count * 3; }
  float* Frame(uint32_t f) { return positions.data() + size_t(f) * vertex_count * 3; }
  size_t triangle_count() const { return triangles.size() / 3; }
};

// The animation of the given vertices only (in that order), without faces.
Animation SubAnimation(const Animation& animation, const std::vector<uint32_t>& vertices);

// Frames [first, first + count) with the same faces, rate and source.
Animation SliceFrames(const Animation& animation, uint32_t first, uint32_t count);

// Throws Error naming the first problem: no vertices or frames, a size that
// disagrees with the counts, a non-finite coordinate (with its frame and
// vertex), a triangle index out of range, a non-positive frame rate.
void Validate(const Animation& animation);

}  // namespace mpca
