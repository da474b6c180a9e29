#include "codec/render/render.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stb_image_write.h>

#include "codec/common/animation.h"
#include "io/file_util.h"

namespace mpca::tools {
namespace {

struct Projected {
  double x, y, z;
};

}  // namespace

Image Render(const std::vector<float>& positions, const std::vector<uint32_t>& tri,
             const std::vector<Rgb>& colours, const View& view, int width, int height,
             const std::vector<EdgeColour>& edges, double fit_span) {
  Image img;
  img.width = width;
  img.height = height;
  img.rgb.assign(size_t(width) * height * 3, 255);
  const size_t n = positions.size() / 3;
  std::vector<Projected> q(n);
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (size_t i = 0; i < n; ++i) {
    const double x = positions[3 * i], y = positions[3 * i + 1], z = positions[3 * i + 2];
    q[i] = {x * view.right[0] + y * view.right[1] + z * view.right[2],
            x * view.up[0] + y * view.up[1] + z * view.up[2],
            x * view.forward[0] + y * view.forward[1] + z * view.forward[2]};
    lo[0] = std::min(lo[0], q[i].x); hi[0] = std::max(hi[0], q[i].x);
    lo[1] = std::min(lo[1], q[i].y); hi[1] = std::max(hi[1], q[i].y);
  }
  const double span = fit_span > 0 ? fit_span : std::max(hi[0] - lo[0], hi[1] - lo[1]);
  const double scale = span > 0 ? 0.9 * std::min(width, height) / span : 1;
  const double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
  for (auto& v : q) {
    v.x = width / 2.0 + (v.x - cx) * scale;
    v.y = height / 2.0 - (v.y - cy) * scale;
  }
  std::vector<double> depth(size_t(width) * height, INFINITY);
  auto plot = [&](int x, int y, double z, const Rgb& c) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    const size_t at = size_t(y) * width + size_t(x);
    if (z >= depth[at]) return;
    depth[at] = z;
    for (int k = 0; k < 3; ++k) img.rgb[3 * at + size_t(k)] = c[size_t(k)];
  };
  auto line = [&](const Projected& a, const Projected& b, double lift, const Rgb& colour) {
    const int steps = int(std::ceil(std::max(std::abs(b.x - a.x), std::abs(b.y - a.y)))) + 1;
    for (int s = 0; s <= steps; ++s) {
      const double t = double(s) / steps;
      plot(int(a.x + t * (b.x - a.x)), int(a.y + t * (b.y - a.y)), a.z + t * (b.z - a.z) - lift, colour);
    }
  };
  for (size_t t = 0; t + 2 < tri.size(); t += 3) {
    const Projected &a = q[tri[t]], &b = q[tri[t + 1]], &c = q[tri[t + 2]];
    // Flat shading from the face normal in view space (two-sided).
    const double ux = b.x - a.x, uy = b.y - a.y, uz = (b.z - a.z) * scale;
    const double vx = c.x - a.x, vy = c.y - a.y, vz = (c.z - a.z) * scale;
    const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
    const double shade = len > 0 ? 0.35 + 0.65 * std::abs(nz) / len : 0.6;
    Rgb colour{};
    for (int k = 0; k < 3; ++k) {
      double sum = double(colours[tri[t]][size_t(k)]) + colours[tri[t + 1]][size_t(k)] + colours[tri[t + 2]][size_t(k)];
      colour[size_t(k)] = uint8_t(std::clamp(sum / 3 * shade, 0.0, 255.0));
    }
    if (std::abs(nz) < 1.0) {
      // Under a pixel of area (edge-on, or collapsed in the data: the
      // walker's legs are zero-area strips): drawn as its edges, so that
      // thin parts still show.
      line(a, b, 0, colour);
      line(b, c, 0, colour);
      line(c, a, 0, colour);
      continue;
    }
    const int x0 = std::max(0, int(std::floor(std::min({a.x, b.x, c.x}))));
    const int x1 = std::min(width - 1, int(std::ceil(std::max({a.x, b.x, c.x}))));
    const int y0 = std::max(0, int(std::floor(std::min({a.y, b.y, c.y}))));
    const int y1 = std::min(height - 1, int(std::ceil(std::max({a.y, b.y, c.y}))));
    const double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (area == 0) continue;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w0 = ((b.x - px) * (c.y - py) - (b.y - py) * (c.x - px)) / area;
        const double w1 = ((c.x - px) * (a.y - py) - (c.y - py) * (a.x - px)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        plot(x, y, w0 * a.z + w1 * b.z + w2 * c.z, colour);
      }
  }
  // Edges: drawn slightly towards the viewer so that visible ones win the
  // depth test against their own faces.
  const double bias = 1e-3 * span;
  for (const EdgeColour& e : edges) line(q[e.a], q[e.b], bias, e.colour);
  return img;
}

Image RenderStrip(const std::vector<std::vector<float>>& frames, const std::vector<uint32_t>& triangles,
                  const std::vector<Rgb>& colours, const View& view, int panel) {
  // The common scale: the largest projected extent of any one frame.
  double span = 0;
  for (const auto& p : frames) {
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (size_t i = 0; i + 2 < p.size(); i += 3) {
      const double x = p[i] * view.right[0] + p[i + 1] * view.right[1] + p[i + 2] * view.right[2];
      const double y = p[i] * view.up[0] + p[i + 1] * view.up[1] + p[i + 2] * view.up[2];
      lo[0] = std::min(lo[0], x); hi[0] = std::max(hi[0], x);
      lo[1] = std::min(lo[1], y); hi[1] = std::max(hi[1], y);
    }
    span = std::max({span, hi[0] - lo[0], hi[1] - lo[1]});
  }
  Image strip;
  strip.width = panel * int(frames.size());
  strip.height = panel;
  strip.rgb.assign(size_t(strip.width) * size_t(strip.height) * 3, 255);
  for (size_t k = 0; k < frames.size(); ++k) {
    const Image one = Render(frames[k], triangles, colours, view, panel, panel, {}, span);
    for (int y = 0; y < panel; ++y)
      std::copy_n(one.rgb.begin() + std::ptrdiff_t(size_t(y) * size_t(panel) * 3), size_t(panel) * 3,
                  strip.rgb.begin() + std::ptrdiff_t((size_t(y) * size_t(strip.width) + k * size_t(panel)) * 3));
  }
  return strip;
}

std::vector<Rgb> NeighbourDistinctColours(const std::vector<uint32_t>& part_of_vertex,
                                          const std::vector<uint32_t>& triangles, uint32_t part_count) {
  std::vector<std::vector<uint32_t>> adjacent(part_count);
  for (size_t t = 0; t + 2 < triangles.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = part_of_vertex[triangles[t + size_t(k)]], b = part_of_vertex[triangles[t + size_t((k + 1) % 3)]];
      if (a != b && a < part_count && b < part_count) {
        adjacent[a].push_back(b);
        adjacent[b].push_back(a);
      }
    }
  for (auto& list : adjacent) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  std::vector<uint32_t> order(part_count);
  for (uint32_t p = 0; p < part_count; ++p) order[p] = p;
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t x, uint32_t y) { return adjacent[x].size() > adjacent[y].size(); });
  // Of the colours its neighbours do not have, each part takes the least
  // used so far, so that parts apart from each other still differ.
  size_t palette = 12;
  for (const auto& list : adjacent) palette = std::max(palette, list.size() + 1);
  std::vector<int> colour(part_count, -1);
  std::vector<size_t> uses(palette, 0);
  for (uint32_t p : order) {
    std::vector<char> taken(palette, 0);
    for (uint32_t q : adjacent[p])
      if (colour[q] >= 0) taken[size_t(colour[q])] = 1;
    size_t best = palette;
    for (size_t c = 0; c < palette; ++c)
      if (!taken[c] && (best == palette || uses[c] < uses[best])) best = c;
    colour[p] = int(best);
    ++uses[best];
  }
  std::vector<Rgb> out(part_count);
  for (uint32_t p = 0; p < part_count; ++p) out[p] = PartColour(uint32_t(colour[p]));
  return out;
}

Rgb PartColour(uint32_t part) {
  // Hues a golden angle apart: neighbouring ids get distinct colours.
  const double h = std::fmod(part * 137.508, 360.0) / 60.0, s = 0.65, v = 0.95;
  const double c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = v - c;
  double r = 0, g = 0, b = 0;
  switch (int(h)) {
    case 0: r = c; g = x; break;
    case 1: r = x; g = c; break;
    case 2: g = c; b = x; break;
    case 3: g = x; b = c; break;
    case 4: r = x; b = c; break;
    default: r = c; b = x; break;
  }
  return {uint8_t(255 * (r + m)), uint8_t(255 * (g + m)), uint8_t(255 * (b + m))};
}

Rgb HeatColour(double t) {
  t = std::clamp(t, 0.0, 1.0);
  const double r = std::clamp(1.5 - std::abs(4 * t - 3), 0.0, 1.0);
  const double g = std::clamp(1.5 - std::abs(4 * t - 2), 0.0, 1.0);
  const double b = std::clamp(1.5 - std::abs(4 * t - 1), 0.0, 1.0);
  return {uint8_t(255 * r), uint8_t(255 * g), uint8_t(255 * b)};
}

void WritePng(const std::string& path, const Image& image) {
  std::vector<uint8_t> png;
  auto sink = [](void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    out->insert(out->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
  };
  if (!stbi_write_png_to_func(sink, &png, image.width, image.height, 3, image.rgb.data(), image.width * 3))
    throw Error(path + ": cannot encode PNG");
  io::WriteFileAtomically(path, png);
}

}  // namespace mpca::tools
