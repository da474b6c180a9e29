#include "codec/common/animation.h"

#include <cmath>

namespace mpca {

Animation SubAnimation(const Animation& a, const std::vector<uint32_t>& vertices) {
  Animation sub;
  sub.vertex_count = uint32_t(vertices.size());
  sub.frame_count = a.frame_count;
  sub.fps = a.fps;
  sub.source = a.source;
  sub.positions.resize(vertices.size() * 3 * a.frame_count);
  for (uint32_t f = 0; f < a.frame_count; ++f)
    for (size_t i = 0; i < vertices.size(); ++i)
      for (int c = 0; c < 3; ++c) sub.Frame(f)[3 * i + size_t(c)] = a.Frame(f)[3 * size_t(vertices[i]) + size_t(c)];
  return sub;
}

void Validate(const Animation& a) {
  const std::string what = a.source.empty() ? std::string("animation") : a.source;
  if (a.vertex_count == 0) throw Error(what + ": the mesh has no vertices");
  if (a.frame_count == 0) throw Error(what + ": the animation has no frames");
  if (a.positions.size() != size_t(a.vertex_count) * a.frame_count * 3)
    throw Error(what + ": position data does not match vertex and frame counts");
  if (a.triangles.size() % 3 != 0) throw Error(what + ": triangle list is not a multiple of 3");
  if (!(std::isfinite(a.fps) && a.fps > 0)) throw Error(what + ": frame rate must be positive");
  for (size_t i = 0; i < a.positions.size(); ++i) {
    if (!std::isfinite(a.positions[i])) {
      size_t v = i / 3;
      throw Error(what + ": non-finite coordinate at frame " + std::to_string(v / a.vertex_count) +
                  ", vertex " + std::to_string(v % a.vertex_count));
    }
  }
  for (size_t t = 0; t < a.triangles.size(); ++t)
    if (a.triangles[t] >= a.vertex_count)
      throw Error(what + ": face " + std::to_string(t / 3) + " uses vertex " +
                  std::to_string(a.triangles[t]) + " but the mesh has " +
                  std::to_string(a.vertex_count));
}

Animation SliceFrames(const Animation& a, uint32_t first, uint32_t count) {
  Animation s;
  s.vertex_count = a.vertex_count;
  s.frame_count = count;
  s.fps = a.fps;
  s.source = a.source;
  s.triangles = a.triangles;
  const size_t frame = size_t(a.vertex_count) * 3;
  s.positions.assign(a.positions.begin() + ptrdiff_t(first * frame),
                     a.positions.begin() + ptrdiff_t((size_t(first) + count) * frame));
  return s;
}

}  // namespace mpca
