// Eq. 6 boundary smoothing (codec/enc/enc_boundary.h), checked on grids
// whose right answer is known without the code: where the two sides move
// alike, a jagged cut straightens (one change of part per row); where they
// move differently, the cut moves onto the motion boundary, never off it.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "codec/common/metrics.h"
#include "codec/enc/enc_boundary.h"
#include "codec/enc/enc_mesh_graph.h"
#include "codec/enc/enc_motion_analysis.h"
#include "codec/enc/decode_animation.h"
#include "codec/enc/encoder.h"
#include "corpus/families.h"
#include "corpus/generator.h"

using namespace mpca;

namespace {

constexpr uint32_t kSide = 16;

// A flat grid that slides sideways; columns >= `split` (when `split` <
// kSide) also move up and twist on their own, a tear in the motion between
// columns split - 1 and split.
Animation Grid(uint32_t split, uint32_t frames = 12) {
  Animation a;
  a.vertex_count = kSide * kSide;
  a.frame_count = frames;
  a.triangles = corpus::GridTriangles(kSide);
  for (uint32_t f = 0; f < frames; ++f)
    for (uint32_t v = 0; v < a.vertex_count; ++v) {
      const double x = v % kSide, y = v / kSide, t = double(f) / frames;
      const double lift = x >= split ? 3 * std::sin(3 * t) + 0.5 * y / kSide * std::cos(4 * t) : 0.0;
      a.positions.push_back(float(x + 0.5 * std::sin(2 * t) + 0.1 * std::cos(5 * t) * y / kSide));
      a.positions.push_back(float(y));
      a.positions.push_back(float(lift));
    }
  return a;
}

// Left and right of a cut at column 8 that zig-zags by two columns row by row.
enc::Segmentation Jagged(const Animation& a, const enc::MeshGraph& g) {
  enc::Segmentation seg;
  seg.part_count = 2;
  seg.part_of_group.assign(g.group_count(), 0);
  seg.part_of_vertex.assign(a.vertex_count, 0);
  for (uint32_t v = 0; v < a.vertex_count; ++v) {
    const uint32_t x = v % kSide, y = v / kSide;
    const uint32_t cut = y % 2 ? 10 : 6;
    seg.part_of_vertex[v] = x >= cut ? 1 : 0;
    seg.part_of_group[g.group_of[v]] = seg.part_of_vertex[v];
  }
  seg.analysis = enc::AnalyseMotion(a, g, {}, BoundingDiagonal(a), enc::MotionOptions());
  return seg;
}

int ChangesAlongRow(const enc::Segmentation& seg, uint32_t y) {
  int changes = 0;
  for (uint32_t x = 1; x < kSide; ++x)
    changes += seg.part_of_vertex[y * kSide + x] != seg.part_of_vertex[y * kSide + x - 1];
  return changes;
}

}  // namespace

TEST(BoundarySmoothing, AJaggedCutBetweenPartsThatMoveAlikeStraightens) {
  const Animation a = Grid(kSide);  // no hinge: one motion everywhere
  const enc::MeshGraph g = enc::BuildWeldedGraph(a);
  enc::Segmentation seg = Jagged(a, g);
  const double before = enc::BorderLength(a, seg.part_of_vertex);
  enc::SmoothBoundaries(a, g, &seg);
  const double after = enc::BorderLength(a, seg.part_of_vertex);
  EXPECT_LT(after, 0.8 * before);
  size_t left = 0;
  for (uint32_t y = 0; y < kSide; ++y) {
    EXPECT_EQ(ChangesAlongRow(seg, y), 1) << "row " << y;
    for (uint32_t x = 0; x < kSide; ++x) left += seg.part_of_vertex[y * kSide + x] == 0;
  }
  // Both parts are kept, at no less than half their first size (6-10 columns each).
  EXPECT_GE(left, size_t(kSide) * 3);
  EXPECT_LE(left, size_t(kSide) * 13);
}

TEST(BoundarySmoothing, TheCutMovesOntoTheMotionBoundaryNotOffIt) {
  const Animation a = Grid(8);  // columns 8.. hinge up
  const enc::MeshGraph g = enc::BuildWeldedGraph(a);
  enc::Segmentation seg = Jagged(a, g);
  auto wrong = [&] {
    size_t w = 0;
    for (uint32_t v = 0; v < a.vertex_count; ++v) w += seg.part_of_vertex[v] != (v % kSide >= 8 ? 1u : 0u);
    return w;
  };
  const size_t before = wrong();
  ASSERT_GT(before, 0u);
  enc::SmoothBoundaries(a, g, &seg);
  EXPECT_LT(wrong(), before / 2);

  // Started on the motion boundary, smoothing leaves it there.
  for (uint32_t v = 0; v < a.vertex_count; ++v) {
    seg.part_of_vertex[v] = v % kSide >= 8 ? 1 : 0;
    seg.part_of_group[g.group_of[v]] = seg.part_of_vertex[v];
  }
  enc::SmoothBoundaries(a, g, &seg);
  EXPECT_EQ(wrong(), 0u);
}

TEST(BoundarySmoothing, BorderLengthIsCutLengthOverRootArea) {
  // A straight cut across the (slightly sheared, flat) grid: the summed
  // length of the edges joining the two sides, over the root of the area,
  // (side - 1)^2 (a shear keeps area).
  const Animation a = Grid(kSide, 1);
  std::vector<uint32_t> part(a.vertex_count);
  for (uint32_t v = 0; v < a.vertex_count; ++v) part[v] = v % kSide >= 8 ? 1 : 0;
  const double measured = enc::BorderLength(a, part);
  // Counted here from the triangles: edges joining the two sides.
  double cut = 0;
  std::set<std::pair<uint32_t, uint32_t>> seen;
  for (size_t t = 0; t + 2 < a.triangles.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      uint32_t x = a.triangles[t + size_t(k)], y = a.triangles[t + size_t((k + 1) % 3)];
      if (x > y) std::swap(x, y);
      if (part[x] == part[y] || !seen.insert({x, y}).second) continue;
      double d2 = 0;
      for (int c = 0; c < 3; ++c) {
        const double d = double(a.positions[3 * x + uint32_t(c)]) - a.positions[3 * y + uint32_t(c)];
        d2 += d * d;
      }
      cut += std::sqrt(d2);
    }
  EXPECT_NEAR(measured, cut / (kSide - 1), 1e-5);
}

// Motion against geometry: a straight tear at column 8 with a notch, one
// vertex left of it (column 7, row 8) that moves with the right side. The
// notch lengthens the cut, so geometry alone would flatten it; the motion
// guard keeps it, and without the guard (any similarity allowed) it goes.
TEST(BoundarySmoothing, TheMotionGuardKeepsANotchThatGeometryWouldFlatten) {
  Animation a = Grid(kSide);
  const uint32_t notch = 8 * kSide + 7;
  auto right = [&](uint32_t v) { return v % kSide >= 8 || v == notch; };
  for (uint32_t f = 0; f < a.frame_count; ++f)
    for (uint32_t v = 0; v < a.vertex_count; ++v) {
      const double t = double(f) / a.frame_count;
      if (right(v)) a.positions[3 * (size_t(f) * a.vertex_count + v) + 2] = float(3 * std::sin(3 * t));
    }
  const enc::MeshGraph g = enc::BuildWeldedGraph(a);
  enc::Segmentation seg = Jagged(a, g);
  std::vector<uint32_t> truth(a.vertex_count);
  auto reset = [&] {
    for (uint32_t v = 0; v < a.vertex_count; ++v) {
      truth[v] = right(v) ? 1 : 0;
      seg.part_of_vertex[v] = truth[v];
      seg.part_of_group[g.group_of[v]] = truth[v];
    }
  };
  reset();
  enc::SmoothBoundaries(a, g, &seg);
  EXPECT_EQ(seg.part_of_vertex, truth);
  reset();
  enc::BoundaryOptions loose;
  loose.tolerance = 10;
  enc::SmoothBoundaries(a, g, &seg, loose);
  EXPECT_EQ(seg.part_of_vertex[notch], 0u) << "geometry alone flattens the notch";
}

// The codec option keeps the smoothed decomposition only where its file is
// no larger, and the file it keeps decodes within the target.
TEST(BoundarySmoothing, TheCodecOptionNeverMakesAFileLarger) {
  for (const corpus::Family family : {corpus::Family::kBiped, corpus::Family::kQuadruped}) {
    const Animation a = corpus::GenerateFamily(family, {16, 40, 30});
    EncodeOptions o;
    o.target_error = 0.5;
    o.smooth_boundaries = false;
    const EncodeResult plain = Encode(a, o);
    o.smooth_boundaries = true;
    const EncodeResult smoothed = Encode(a, o);
    EXPECT_LE(smoothed.bytes.size(), plain.bytes.size()) << corpus::FamilyName(family);
    const Animation back = DecodeAnimation(smoothed.bytes, "smoothed");
    EXPECT_LE(MeasureError(a, back.positions.data()).kg_percent, o.target_error) << corpus::FamilyName(family);
  }
}
