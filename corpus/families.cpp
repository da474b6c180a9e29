#include "corpus/families.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "corpus/generator.h"

namespace mpca::corpus {
namespace {

constexpr double kPi = 3.14159265358979323846;

using Vec3 = std::array<double, 3>;
Vec3 operator+(Vec3 a, Vec3 b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3 operator-(Vec3 a, Vec3 b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 operator*(double s, Vec3 a) { return {s * a[0], s * a[1], s * a[2]}; }
double Dot(Vec3 a, Vec3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 Cross(Vec3 a, Vec3 b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
Vec3 Normalized(Vec3 a) { return (1 / std::sqrt(Dot(a, a))) * a; }

// Rotation of p by `angle` about the unit `axis` through `centre` (Rodrigues).
Vec3 Rotate(Vec3 p, Vec3 centre, Vec3 axis, double angle) {
  const Vec3 v = p - centre;
  const double c = std::cos(angle), s = std::sin(angle);
  return centre + (c * v + s * Cross(axis, v) + ((1 - c) * Dot(axis, v)) * axis);
}

double Smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// A UV sphere: `rings` latitude rings of 2*rings vertices and two poles,
// closed and connected. Returns unit directions; faces go to *triangles.
std::vector<Vec3> UnitSphere(uint32_t rings, std::vector<uint32_t>* triangles, uint32_t base = 0) {
  const uint32_t sides = 2 * rings;
  std::vector<Vec3> dirs;
  for (uint32_t r = 0; r < rings; ++r) {
    const double theta = kPi * (r + 1) / (rings + 1);
    for (uint32_t s = 0; s < sides; ++s) {
      const double phi = 2 * kPi * s / sides;
      dirs.push_back({std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)});
    }
  }
  const uint32_t top = base + rings * sides, bottom = top + 1;
  dirs.push_back({0, 1, 0});
  dirs.push_back({0, -1, 0});
  for (uint32_t r = 0; r + 1 < rings; ++r)
    for (uint32_t s = 0; s < sides; ++s) {
      const uint32_t s1 = (s + 1) % sides;
      const uint32_t a = base + r * sides + s, b = base + r * sides + s1;
      const uint32_t c = base + (r + 1) * sides + s, d = base + (r + 1) * sides + s1;
      triangles->insert(triangles->end(), {a, b, d, a, d, c});
    }
  for (uint32_t s = 0; s < sides; ++s) {
    const uint32_t s1 = (s + 1) % sides;
    triangles->insert(triangles->end(), {top, base + s1, base + s});
    const uint32_t last = base + (rings - 1) * sides;
    triangles->insert(triangles->end(), {bottom, last + s, last + s1});
  }
  return dirs;
}

Animation Empty(uint32_t vertices, const FamilyOptions& o, const std::string& name) {
  Animation a;
  a.vertex_count = vertices;
  a.frame_count = o.frames;
  a.fps = o.fps;
  a.source = "generated:" + name;
  a.positions.resize(size_t(vertices) * 3 * o.frames);
  return a;
}

void Put(Animation& a, uint32_t f, uint32_t v, Vec3 p) {
  float* out = a.Frame(f) + 3 * size_t(v);
  for (int i = 0; i < 3; ++i) out[i] = float(p[size_t(i)]);
}

// A limb grown out of the body sphere around `axis`: one or two segments
// that swing about `swing` at the root and at the middle joint.
struct Limb {
  Vec3 axis;
  double length, amplitude_root, amplitude_joint, phase;
  Vec3 swing;
  bool two_segments;
};

// One connected skinned mesh: a sphere whose caps around each limb's axis
// are pulled out into tubes, skinned to a body and per-limb bones with
// smooth weights near the joints, walking forward and turning.
Animation Skinned(const std::vector<Limb>& limbs, Vec3 body_scale, const FamilyOptions& o, const std::string& name) {
  std::vector<uint32_t> triangles;
  const std::vector<Vec3> dirs = UnitSphere(std::max<uint32_t>(o.resolution, 6), &triangles);
  const uint32_t n = uint32_t(dirs.size());
  Animation a = Empty(n, o, name);
  a.triangles = std::move(triangles);
  const double cap = std::cos(32 * kPi / 180), cap_radius = std::sin(32 * kPi / 180);
  // Rest pose: limb index (or -1 for the body) and position along it.
  std::vector<int> limb_of(n, -1);
  std::vector<double> along(n, 0);
  std::vector<Vec3> rest(n);
  for (uint32_t v = 0; v < n; ++v) {
    const Vec3 d = dirs[v];
    double best = cap;
    for (size_t l = 0; l < limbs.size(); ++l) {
      const double s = Dot(d, Normalized(limbs[l].axis));
      if (s > best) { best = s; limb_of[v] = int(l); }
    }
    const Vec3 body = {body_scale[0] * d[0], body_scale[1] * d[1], body_scale[2] * d[2]};
    if (limb_of[v] < 0) { rest[v] = body; continue; }
    const Limb& limb = limbs[size_t(limb_of[v])];
    const Vec3 axis = Normalized(limb.axis);
    const double u = (best - cap) / (1 - cap);
    const Vec3 root = {body_scale[0] * axis[0], body_scale[1] * axis[1], body_scale[2] * axis[2]};
    const Vec3 radial = (0.22 / cap_radius) * (d - best * axis);
    along[v] = u;
    rest[v] = root + (u * limb.length) * axis + radial;
    // Blend into the body over the first tenth so the root has no step.
    const double w = Smoothstep(0, 0.1, u);
    rest[v] = w * rest[v] + (1 - w) * body;
  }
  for (uint32_t f = 0; f < o.frames; ++f) {
    const double t = f / o.fps;
    const double heading = 0.4 * std::sin(0.5 * t), forward = 1.2 * t, bob = 0.05 * std::sin(4 * kPi * t);
    for (uint32_t v = 0; v < n; ++v) {
      Vec3 p = rest[v];
      if (limb_of[v] >= 0) {
        const Limb& limb = limbs[size_t(limb_of[v])];
        const Vec3 axis = Normalized(limb.axis);
        const Vec3 root = {body_scale[0] * axis[0], body_scale[1] * axis[1], body_scale[2] * axis[2]};
        const double u = along[v];
        const double gait = 2 * kPi * 1.1 * t + limb.phase;
        // Linear blend skinning: the middle joint's bone carries the root's
        // rotation and its own.
        const double root_angle = limb.amplitude_root * std::sin(gait);
        const Vec3 by_root = Rotate(p, root, limb.swing, root_angle);
        const double w_root = Smoothstep(0.02, 0.16, u);
        p = w_root * by_root + (1 - w_root) * p;
        if (limb.two_segments) {
          const Vec3 joint = Rotate(root + (0.5 * limb.length) * axis, root, limb.swing, root_angle);
          const Vec3 by_joint = Rotate(by_root, joint, limb.swing, limb.amplitude_joint * (1 + std::sin(gait - 1.2)));
          const double w_joint = Smoothstep(0.42, 0.58, u);
          p = w_joint * by_joint + (1 - w_joint) * p;
        }
      } else {
        const double breathe = 1 + 0.02 * std::sin(2 * kPi * 0.4 * t);
        p = {p[0], breathe * p[1], breathe * p[2]};
      }
      p = Rotate(p, {0, 0, 0}, {0, 1, 0}, heading);
      Put(a, f, v, p + Vec3{forward, bob, 0});
    }
  }
  return a;
}

Animation Biped(const FamilyOptions& o) {
  const Vec3 x = {1, 0, 0}, z = {0, 0, 1};
  const std::vector<Limb> limbs = {
      // Legs swing in the walking plane (about z), in opposite phase; arms
      // swing about their own length's normal, counter to the legs.
      {{0.35, -1, 0}, 1.6, 0.5, 0.6, 0, z, true},
      {{-0.35, -1, 0}, 1.6, 0.5, 0.6, kPi, z, true},
      {{1, -0.15, 0}, 1.3, 0.6, 0.5, kPi, x, true},
      {{-1, -0.15, 0}, 1.3, 0.6, 0.5, 0, x, true},
      {{0, 1, 0}, 0.7, 0.25, 0, 0.5, x, false},  // head nods
  };
  return Skinned(limbs, {0.55, 0.9, 0.4}, o, "biped");
}

Animation Quadruped(const FamilyOptions& o) {
  const Vec3 z = {0, 0, 1}, y = {0, 1, 0};
  const std::vector<Limb> limbs = {
      {{0.55, -1, 0.45}, 1.2, 0.45, 0.7, 0, z, true},  // legs, diagonal pairs in phase (trot)
      {{0.55, -1, -0.45}, 1.2, 0.45, 0.7, kPi, z, true},
      {{-0.55, -1, 0.45}, 1.2, 0.45, 0.7, kPi, z, true},
      {{-0.55, -1, -0.45}, 1.2, 0.45, 0.7, 0, z, true},
      {{1, 0.6, 0}, 1.0, 0.25, 0.3, 0.7, z, true},     // neck and head
      {{-1, 0.3, 0}, 1.1, 0.5, 0.6, 1.5, y, true},     // tail wags sideways
  };
  return Skinned(limbs, {1.3, 0.6, 0.55}, o, "quadruped");
}

Animation Grid(uint32_t side, const FamilyOptions& o, const std::string& name) {
  Animation a = Empty(side * side, o, name);
  a.triangles = GridTriangles(side);
  return a;
}

Animation Waves(const FamilyOptions& o) {
  const uint32_t side = std::max<uint32_t>(o.resolution, 4);
  Animation a = Grid(side, o, "waves");
  for (uint32_t f = 0; f < o.frames; ++f) {
    const double t = f / o.fps;
    for (uint32_t j = 0; j < side; ++j)
      for (uint32_t i = 0; i < side; ++i) {
        const double x = 4.0 * i / (side - 1) - 2, z = 4.0 * j / (side - 1) - 2;
        // Three travelling waves in different directions and speeds: a
        // surface whose rank grows with the clip, no global motion at all.
        const double h = 0.12 * std::sin(2.1 * x + 0.7 * z - 2.5 * t) + 0.07 * std::sin(-1.3 * x + 2.9 * z - 3.3 * t) +
                         0.04 * std::sin(4.7 * x - 3.1 * z - 5.1 * t + 1.0);
        Put(a, f, j * side + i, {x, h, z});
      }
  }
  return a;
}

Animation Flag(const FamilyOptions& o) {
  const uint32_t side = std::max<uint32_t>(o.resolution, 4);
  Animation a = Grid(side, o, "flag");
  for (uint32_t f = 0; f < o.frames; ++f) {
    const double t = f / o.fps;
    const double gust = 1 + 0.3 * std::sin(0.6 * t);
    for (uint32_t j = 0; j < side; ++j)
      for (uint32_t i = 0; i < side; ++i) {
        const double u = double(i) / (side - 1), v = double(j) / (side - 1);  // u from the pole
        const double wave = std::sin(6.0 * u - 7.0 * t + 1.5 * v) + 0.35 * std::sin(13.0 * u - 11.0 * t - 2.0 * v);
        const double amplitude = 0.25 * gust * std::pow(u, 1.3);
        const double sag = 0.25 * u * u * (1.2 - gust);  // the free edge droops when the wind drops
        Put(a, f, j * side + i, {2.0 * u * (1 - 0.04 * amplitude * amplitude), 1.4 * v - sag, amplitude * wave});
      }
  }
  return a;
}

double SmoothMax(double a, double b, double width) { return 0.5 * (a + b + std::sqrt((a - b) * (a - b) + width * width)); }

Animation Drape(const FamilyOptions& o) {
  const uint32_t side = std::max<uint32_t>(o.resolution, 4);
  Animation a = Grid(side, o, "drape");
  for (uint32_t f = 0; f < o.frames; ++f) {
    const double s = o.frames > 1 ? double(f) / (o.frames - 1) : 0;
    const double height = 1.6 - 3.2 * std::min(1.0, 1.4 * s);  // falls, then rests
    for (uint32_t j = 0; j < side; ++j)
      for (uint32_t i = 0; i < side; ++i) {
        const double x = 3.0 * i / (side - 1) - 1.5, z = 3.0 * j / (side - 1) - 1.5;
        const double r = std::sqrt(x * x + z * z);
        const double support = r < 1 ? std::sqrt(1 - r * r) : -1.8 * (r - 1);  // sphere, then hanging skirt
        const double y = std::max(-1.6, SmoothMax(height, support, 0.15));
        // Cloth pulled in as it hangs over the rim.
        const double pull = 1 - 0.12 * Smoothstep(0.9, 1.5, r) * Smoothstep(1.0, -1.0, height);
        Put(a, f, j * side + i, {pull * x, y, pull * z});
      }
  }
  return a;
}

Animation SoftBody(const FamilyOptions& o) {
  std::vector<uint32_t> triangles;
  const std::vector<Vec3> dirs = UnitSphere(std::max<uint32_t>(o.resolution, 4), &triangles);
  Animation a = Empty(uint32_t(dirs.size()), o, "soft-body");
  a.triangles = std::move(triangles);
  for (uint32_t f = 0; f < o.frames; ++f) {
    const double t = f / o.fps;
    const double bounce = std::fabs(std::sin(kPi * 0.9 * t));
    const double squash = 1 - 0.3 * (1 - bounce);
    for (uint32_t v = 0; v < dirs.size(); ++v) {
      const Vec3 d = dirs[v];
      const double theta = std::acos(std::clamp(d[1], -1.0, 1.0)), phi = std::atan2(d[2], d[0]);
      const double jiggle = 1 + 0.06 * std::sin(3 * theta + 5 * t) * std::cos(2 * phi - 3 * t) * (1.2 - bounce);
      Put(a, f, v, {jiggle * d[0] / std::sqrt(squash) + 0.7 * t, jiggle * d[1] * squash + 2.0 * bounce,
                    jiggle * d[2] / std::sqrt(squash)});
    }
  }
  return a;
}

// Pieces of RigidPieces (and of Crossing, which moves them), each the same sphere.
constexpr uint32_t kRigidPieces = 6;

Animation RigidPieces(const FamilyOptions& o) {
  const uint32_t pieces = kRigidPieces, rings = std::max<uint32_t>(o.resolution / 4, 3);
  std::vector<uint32_t> triangles;
  std::vector<Vec3> dirs;
  for (uint32_t p = 0; p < pieces; ++p) {
    const std::vector<Vec3> d = UnitSphere(rings, &triangles, uint32_t(dirs.size()));
    dirs.insert(dirs.end(), d.begin(), d.end());
  }
  Animation a = Empty(uint32_t(dirs.size()), o, "rigid-pieces");
  a.triangles = std::move(triangles);
  const uint32_t per = uint32_t(dirs.size() / pieces);
  for (uint32_t f = 0; f < o.frames; ++f) {
    const double t = f / o.fps;
    for (uint32_t v = 0; v < dirs.size(); ++v) {
      const uint32_t p = v / per;
      // An ellipsoid per piece, spun about its own axis and carried on its own path.
      const Vec3 shape = {0.5 * dirs[v][0], 0.25 * dirs[v][1], 0.35 * dirs[v][2]};
      const Vec3 axis = Normalized({std::sin(1.0 + p), 1.0, std::cos(2.0 * p)});
      const Vec3 centre = {2.0 * std::cos(0.6 * t + p) + p, 0.5 * std::sin(1.3 * t + 2.0 * p), 1.5 * std::sin(0.4 * t + p)};
      Put(a, f, v, Rotate(shape, {0, 0, 0}, axis, (0.8 + 0.3 * p) * t) + centre);
    }
  }
  return a;
}

// The rigid pieces carried by one frame that travels and turns, as a
// character crossing a scene (chickenCrossing): each part's own maps hold
// the carrier's motion, which the parts share. Piece p is scaled by
// 1 + 0.3p about its centre, so that the parts' maps are quantized at
// different steps (a map reference rescales between them, spec 4.9).
Animation Crossing(const FamilyOptions& o) {
  Animation a = RigidPieces(o);
  a.source = "generated:crossing";
  const uint32_t n = a.vertex_count, pieces = kRigidPieces, per = n / pieces;  // equal pieces
  for (uint32_t f = 0; f < o.frames; ++f) {
    const double t = f / o.fps, angle = 0.6 * t, c = std::cos(angle), s = std::sin(angle);
    for (uint32_t p = 0; p < pieces; ++p) {
      float* first = &a.positions[(size_t(f) * n + size_t(p) * per) * 3];
      Vec3 centre = {0, 0, 0};
      for (uint32_t v = 0; v < per; ++v)
        for (int k = 0; k < 3; ++k) centre[k] += first[3 * v + k] / double(per);
      const double scale = 1 + 0.3 * p;
      for (uint32_t v = 0; v < per; ++v) {
        float* q = first + 3 * v;
        const double x = centre[0] + scale * (q[0] - centre[0]), y = centre[1] + scale * (q[1] - centre[1]),
                     z = centre[2] + scale * (q[2] - centre[2]);
        q[0] = float(c * x + s * z + 2.4 * t);
        q[1] = float(y + 0.2 * std::sin(9.0 * t));
        q[2] = float(-s * x + c * z + 0.9 * t * std::sin(3.0 * t));
      }
    }
  }
  return a;
}

// xorshift64* and Box-Muller: the same noise on every platform.
struct Noise {
  uint64_t state = 0x9E3779B97F4A7C15ull;
  double Uniform() {
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    return double((state * 0x2545F4914F6CDD1Dull) >> 11) * (1.0 / 9007199254740992.0);
  }
  double Gaussian() { return std::sqrt(-2 * std::log(1 - Uniform())) * std::cos(2 * kPi * Uniform()); }
};

Animation Still(const FamilyOptions& o, bool noisy) {
  std::vector<uint32_t> triangles;
  const std::vector<Vec3> dirs = UnitSphere(std::max<uint32_t>(o.resolution, 4), &triangles);
  Animation a = Empty(uint32_t(dirs.size()), o, noisy ? "noisy-still" : "near-still");
  a.triangles = std::move(triangles);
  Noise noise;
  for (uint32_t f = 0; f < o.frames; ++f) {
    const double t = f / o.fps;
    for (uint32_t v = 0; v < dirs.size(); ++v) {
      Vec3 p = {dirs[v][0] * (1 + 0.3 * dirs[v][1]), 1.4 * dirs[v][1], dirs[v][2]};
      if (noisy) {
        p = p + Vec3{0.003 * noise.Gaussian(), 0.003 * noise.Gaussian(), 0.003 * noise.Gaussian()};
      } else {
        p = Rotate(p, {0, -1.4, 0}, {0, 0, 1}, 0.002 * std::sin(0.8 * t) * (p[1] + 1.4));
      }
      Put(a, f, v, p);
    }
  }
  return a;
}

}  // namespace

const std::vector<Family>& AllFamilies() {
  static const std::vector<Family> all = {Family::kRigidPieces, Family::kBiped,    Family::kQuadruped,
                                          Family::kWaves,       Family::kFlag,     Family::kDrape,
                                          Family::kSoftBody,    Family::kNoisyStill, Family::kNearStill,
                                          Family::kCrossing,    Family::kSeamedBiped};
  return all;
}

std::string FamilyName(Family family) {
  switch (family) {
    case Family::kRigidPieces: return "rigid-pieces";
    case Family::kBiped: return "biped";
    case Family::kQuadruped: return "quadruped";
    case Family::kWaves: return "waves";
    case Family::kFlag: return "flag";
    case Family::kDrape: return "drape";
    case Family::kSoftBody: return "soft-body";
    case Family::kNoisyStill: return "noisy-still";
    case Family::kNearStill: return "near-still";
    case Family::kCrossing: return "crossing";
    case Family::kSeamedBiped: return "seamed-biped";
  }
  return "?";
}

Family FamilyFromName(const std::string& name) {
  for (Family f : AllFamilies())
    if (FamilyName(f) == name) return f;
  std::string known;
  for (Family f : AllFamilies()) known += (known.empty() ? "" : ", ") + FamilyName(f);
  throw Error("unknown kind '" + name + "' (one of creature, " + known + ")");
}

Animation GenerateFamily(Family family, const FamilyOptions& o) {
  if (o.frames == 0) throw Error("a generated animation needs at least one frame");
  switch (family) {
    case Family::kRigidPieces: return RigidPieces(o);
    case Family::kBiped: return Biped(o);
    case Family::kQuadruped: return Quadruped(o);
    case Family::kWaves: return Waves(o);
    case Family::kFlag: return Flag(o);
    case Family::kDrape: return Drape(o);
    case Family::kSoftBody: return SoftBody(o);
    case Family::kNoisyStill: return Still(o, true);
    case Family::kNearStill: return Still(o, false);
    case Family::kCrossing: return Crossing(o);
    case Family::kSeamedBiped: {
      Animation a = SplitAtSeams(Biped(o));
      a.source = "seamed-biped";
      return a;
    }
  }
  throw Error("unknown generated family");
}

Animation SplitAtSeams(const Animation& in) {
  const size_t t_count = in.triangle_count();
  const float* p = in.Frame(0);
  std::vector<int> chart(t_count);
  for (size_t t = 0; t < t_count; ++t) {
    const uint32_t* c = &in.triangles[3 * t];
    double e1[3], e2[3];
    for (int k = 0; k < 3; ++k) {
      e1[k] = double(p[3 * c[1] + k]) - p[3 * c[0] + k];
      e2[k] = double(p[3 * c[2] + k]) - p[3 * c[0] + k];
    }
    const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(n[k]) > std::abs(n[axis])) axis = k;
    chart[t] = 2 * axis + (n[axis] < 0 ? 1 : 0);
  }
  // New ids chart by chart, each vertex of a chart once, in triangle order.
  std::vector<uint32_t> source;  // new vertex -> input vertex
  std::vector<uint32_t> triangles(in.triangles.size());
  std::vector<uint32_t> id(in.vertex_count);
  for (int c = 0; c < 6; ++c) {
    std::fill(id.begin(), id.end(), UINT32_MAX);
    for (size_t t = 0; t < t_count; ++t) {
      if (chart[t] != c) continue;
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = in.triangles[3 * t + k];
        if (id[v] == UINT32_MAX) id[v] = uint32_t(source.size()), source.push_back(v);
        triangles[3 * t + k] = id[v];
      }
    }
  }
  Animation out = SubAnimation(in, source);
  out.triangles = std::move(triangles);
  out.fps = in.fps;
  out.source = in.source;
  return out;
}

}  // namespace mpca::corpus
