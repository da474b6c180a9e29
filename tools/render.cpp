#include "tools/render.h"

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

std::array<View, 2> PrincipalViews(const std::vector<float>& p) {
  const size_t n = p.size() / 3;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) c += Eigen::Vector3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
  c /= double(std::max<size_t>(n, 1));
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    Eigen::Vector3d d = Eigen::Vector3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]) - c;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);  // ascending
  Eigen::Vector3d small = es.eigenvectors().col(0), middle = es.eigenvectors().col(1), large = es.eigenvectors().col(2);
  // Both views keep the longest axis across the picture: one looks along
  // the thinnest axis (the fullest silhouette), one along the middle axis.
  auto make = [](Eigen::Vector3d forward, Eigen::Vector3d up) {
    // Keep "up" pointing up in the data's own convention (+y or +z).
    const double lean = std::abs(up.y()) >= std::abs(up.z()) ? up.y() : up.z();
    if (lean < 0) up = -up;
    Eigen::Vector3d right = up.cross(forward).normalized();
    return View{{right.x(), right.y(), right.z()}, {up.x(), up.y(), up.z()}, {forward.x(), forward.y(), forward.z()}};
  };
  (void)large;
  return {make(small, middle), make(middle, small)};
}

Image Render(const std::vector<float>& positions, const std::vector<uint32_t>& tri,
             const std::vector<Rgb>& colours, const View& view, int width, int height,
             const std::vector<EdgeColour>& edges) {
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
  const double span = std::max(hi[0] - lo[0], hi[1] - lo[1]);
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
  for (size_t t = 0; t + 2 < tri.size(); t += 3) {
    const Projected &a = q[tri[t]], &b = q[tri[t + 1]], &c = q[tri[t + 2]];
    // Flat shading from the face normal in view space (two-sided).
    const double ux = b.x - a.x, uy = b.y - a.y, uz = (b.z - a.z) * scale;
    const double vx = c.x - a.x, vy = c.y - a.y, vz = (c.z - a.z) * scale;
    const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
    if (len == 0) continue;
    const double shade = 0.35 + 0.65 * std::abs(nz) / len;
    Rgb colour{};
    for (int k = 0; k < 3; ++k) {
      double sum = double(colours[tri[t]][size_t(k)]) + colours[tri[t + 1]][size_t(k)] + colours[tri[t + 2]][size_t(k)];
      colour[size_t(k)] = uint8_t(std::clamp(sum / 3 * shade, 0.0, 255.0));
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
  for (const EdgeColour& e : edges) {
    const Projected &a = q[e.a], &b = q[e.b];
    const int steps = int(std::ceil(std::max(std::abs(b.x - a.x), std::abs(b.y - a.y)))) + 1;
    for (int s = 0; s <= steps; ++s) {
      const double t = double(s) / steps;
      plot(int(a.x + t * (b.x - a.x)), int(a.y + t * (b.y - a.y)), a.z + t * (b.z - a.z) - bias, e.colour);
    }
  }
  return img;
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
