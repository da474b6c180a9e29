#include "corpus/generator.h"

#include <cmath>

namespace mpca::corpus {

Animation GenerateCreature(const CreatureOptions& o) {
  const double pi = 3.14159265358979323846;
  const uint32_t body = o.rings * o.sides;
  const uint32_t ball_rings = 6, ball_sides = 8;
  const uint32_t ball = ball_rings * ball_sides + 2;
  Animation a;
  a.vertex_count = body + ball + 1;  // + one unused vertex
  a.frame_count = o.frames;
  a.fps = o.fps;
  a.source = "generated:creature";
  a.positions.resize(size_t(a.vertex_count) * 3 * o.frames);

  auto quad = [&](uint32_t v00, uint32_t v01, uint32_t v10, uint32_t v11) {
    a.triangles.insert(a.triangles.end(), {v00, v10, v11, v00, v11, v01});
  };
  for (uint32_t r = 0; r + 1 < o.rings; ++r)
    for (uint32_t s = 0; s < o.sides; ++s) {
      uint32_t s1 = (s + 1) % o.sides;
      quad(r * o.sides + s, r * o.sides + s1, (r + 1) * o.sides + s, (r + 1) * o.sides + s1);
    }
  const uint32_t top = body + ball_rings * ball_sides, bottom = top + 1;
  for (uint32_t r = 0; r + 1 < ball_rings; ++r)
    for (uint32_t s = 0; s < ball_sides; ++s) {
      uint32_t s1 = (s + 1) % ball_sides;
      quad(body + r * ball_sides + s, body + r * ball_sides + s1, body + (r + 1) * ball_sides + s,
           body + (r + 1) * ball_sides + s1);
    }
  for (uint32_t s = 0; s < ball_sides; ++s) {
    uint32_t s1 = (s + 1) % ball_sides;
    a.triangles.insert(a.triangles.end(), {top, body + s1, body + s});
    a.triangles.insert(a.triangles.end(),
                       {bottom, body + (ball_rings - 1) * ball_sides + s, body + (ball_rings - 1) * ball_sides + s1});
  }

  for (uint32_t f = 0; f < o.frames; ++f) {
    const double t = f / o.fps;
    const double heading = 0.3 * std::sin(0.7 * t);
    const double ch = std::cos(heading), sh = std::sin(heading);
    const double forward = 0.8 * t;
    float* p = a.Frame(f);
    auto put = [&](uint32_t v, double x, double y, double z) {
      // Global motion: forward travel and a slow turn about the vertical axis.
      p[3 * v] = float(ch * x - sh * z + forward);
      p[3 * v + 1] = float(y);
      p[3 * v + 2] = float(sh * x + ch * z);
    };
    for (uint32_t r = 0; r < o.rings; ++r) {
      const double u = double(r) / (o.rings - 1);  // 0 head .. 1 tail
      const double x = 4.0 * u - 2.0;
      const double bend = 0.6 * u * u * std::sin(2 * pi * (0.9 * t - u));
      const double slope = 0.6 * (2 * u * std::sin(2 * pi * (0.9 * t - u)) - u * u * 2 * pi * std::cos(2 * pi * (0.9 * t - u))) / 4.0;
      const double radius = 0.35 * (1 - 0.6 * u) * (1 + 0.12 * std::sin(2 * pi * 1.3 * t + 3 * u));
      const double nx = -slope / std::sqrt(1 + slope * slope), nz = 1 / std::sqrt(1 + slope * slope);
      for (uint32_t s = 0; s < o.sides; ++s) {
        const double phi = 2 * pi * s / o.sides;
        const double cy = radius * std::cos(phi), cz = radius * std::sin(phi);
        put(r * o.sides + s, x + cz * nx, cy, bend + cz * nz);
      }
    }
    const double bounce = std::fabs(std::sin(pi * 1.1 * t));
    const double squash = 1 - 0.25 * (1 - bounce);
    for (uint32_t r = 0; r < ball_rings; ++r) {
      const double theta = pi * (r + 1) / (ball_rings + 1);
      for (uint32_t s = 0; s < ball_sides; ++s) {
        const double phi = 2 * pi * s / ball_sides;
        put(body + r * ball_sides + s, 0.3 * std::sin(theta) * std::cos(phi) / std::sqrt(squash) + 0.5,
            0.3 * std::cos(theta) * squash + 0.3 + 1.2 * bounce,
            0.3 * std::sin(theta) * std::sin(phi) / std::sqrt(squash) + 1.5);
      }
    }
    put(top, 0.5, 0.3 * squash + 0.3 + 1.2 * bounce, 1.5);
    put(bottom, 0.5, -0.3 * squash + 0.3 + 1.2 * bounce, 1.5);
    put(a.vertex_count - 1, 0.0, -1.0, 0.0);  // unused by any face, still round-trips
  }
  return a;
}

std::vector<uint32_t> GridTriangles(uint32_t side) {
  std::vector<uint32_t> triangles;
  for (uint32_t y = 0; y + 1 < side; ++y)
    for (uint32_t x = 0; x + 1 < side; ++x) {
      const uint32_t v = y * side + x;
      triangles.insert(triangles.end(), {v, v + 1, v + side, v + 1, v + side + 1, v + side});
    }
  return triangles;
}

}  // namespace mpca::corpus
