#include "codec/render/views.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace mpca::tools {
namespace {

// Standard deviation over frames of the clip's lowest and highest
// coordinate on `axis`, the smaller of the two, over the clip's extent.
double ExtremeSteadiness(const Animation& a, int axis) {
  const uint32_t n = a.vertex_count, m = a.frame_count;
  double lo_all = INFINITY, hi_all = -INFINITY, sum[2] = {0, 0}, sq[2] = {0, 0};
  for (uint32_t f = 0; f < m; ++f) {
    const float* p = a.Frame(f);
    double lo = INFINITY, hi = -INFINITY;
    for (uint32_t v = 0; v < n; ++v) {
      lo = std::min(lo, double(p[3 * v + uint32_t(axis)]));
      hi = std::max(hi, double(p[3 * v + uint32_t(axis)]));
    }
    lo_all = std::min(lo_all, lo);
    hi_all = std::max(hi_all, hi);
    sum[0] += lo; sq[0] += lo * lo;
    sum[1] += hi; sq[1] += hi * hi;
  }
  const double extent = hi_all - lo_all;
  if (!(extent > 0) || m == 0) return INFINITY;
  double best = INFINITY;
  for (int s = 0; s < 2; ++s) {
    const double mean = sum[s] / m;
    best = std::min(best, std::sqrt(std::max(0.0, sq[s] / m - mean * mean)));
  }
  return best / extent;
}

}  // namespace

int DetectUpAxis(const Animation& a, bool from_gltf) {
  if (from_gltf || a.vertex_count == 0 || a.frame_count == 0) return 1;
  double rest_extent[3];
  for (int c = 0; c < 3; ++c) {
    double lo = INFINITY, hi = -INFINITY;
    for (uint32_t v = 0; v < a.vertex_count; ++v) {
      lo = std::min(lo, double(a.positions[3 * v + uint32_t(c)]));
      hi = std::max(hi, double(a.positions[3 * v + uint32_t(c)]));
    }
    rest_extent[c] = hi - lo;
  }
  const int thinnest = int(std::min_element(rest_extent, rest_extent + 3) - rest_extent);
  int candidates[2], count = 0;
  for (int c = 0; c < 3; ++c)
    if (c != thinnest) candidates[count++] = c;
  const double s0 = ExtremeSteadiness(a, candidates[0]), s1 = ExtremeSteadiness(a, candidates[1]);
  if (thinnest != 1) {  // y is a candidate: it stays up unless the other is twice as steady
    const int other = candidates[0] == 1 ? candidates[1] : candidates[0];
    const double sy = candidates[0] == 1 ? s0 : s1, so = candidates[0] == 1 ? s1 : s0;
    return so < 0.5 * sy ? other : 1;  // equal (one frame: all 0) keeps y
  }
  // y is the thinnest (a +z model's depth): z unless x is twice as steady;
  // a single frame (every steadiness 0) keeps z, Blender's up.
  const double sx = candidates[0] == 0 ? s0 : s1, sz = candidates[0] == 0 ? s1 : s0;
  return sx < 0.5 * sz ? 0 : 2;
}

int UpAxisFromName(const std::string& name, const Animation& a, bool from_gltf) {
  if (name == "auto") return DetectUpAxis(a, from_gltf);
  if (name == "x") return 0;
  if (name == "y") return 1;
  if (name == "z") return 2;
  throw Error("--up: '" + name + "' is not one of auto, x, y, z");
}

std::array<View, 3> UprightViews(const std::vector<float>& rest, int up_axis) {
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  up(up_axis) = 1;
  // Principal axes of the rest pose in the horizontal plane.
  const size_t n = rest.size() / 3;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) c += Eigen::Vector3d(rest[3 * i], rest[3 * i + 1], rest[3 * i + 2]);
  c /= double(std::max<size_t>(n, 1));
  const Eigen::Vector3d e1 = Eigen::Vector3d::Unit((up_axis + 1) % 3), e2 = Eigen::Vector3d::Unit((up_axis + 2) % 3);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(rest[3 * i], rest[3 * i + 1], rest[3 * i + 2]) - c;
    const Eigen::Vector2d h(d.dot(e1), d.dot(e2));
    cov += h * h.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);  // ascending
  const Eigen::Vector2d thin = es.eigenvectors().col(0), wide = es.eigenvectors().col(1);
  auto horizontal = [&](const Eigen::Vector2d& h) { return Eigen::Vector3d(h(0) * e1 + h(1) * e2).normalized(); };
  auto make = [&](const Eigen::Vector3d& forward) {
    const Eigen::Vector3d right = up.cross(forward).normalized();
    return View{{right.x(), right.y(), right.z()}, {up.x(), up.y(), up.z()}, {forward.x(), forward.y(), forward.z()}};
  };
  const Eigen::Vector3d front = horizontal(thin), side = horizontal(wide);
  return {make(front), make(side), make((front + side).normalized())};
}

}  // namespace mpca::tools
