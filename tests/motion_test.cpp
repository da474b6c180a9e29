// The motion-based decomposition and the per-part codec: parts follow the
// motion, files decode to the target with vertex order kept, shared
// border vertices are no worse than the rest, and decomposition pays where
// the motion is articulated.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>

#include "codec/enc/decode_animation.h"
#include "codec/enc/enc_clip_grams.h"
#include "codec/enc/enc_pca.h"
#include "codec/enc/enc_mesh_graph.h"
#include "codec/enc/enc_segment.h"
#include "codec/enc/enc_topology.h"
#include "codec/enc/encoder.h"
#include "codec/enc/partition_metrics.h"
#include "codec/enc/enc_align.h"
#include "codec/common/similarity_map.h"
#include <Eigen/Dense>
#include "corpus/families.h"
#include "corpus/generator.h"
#include "io/input.h"
#include "mpca/mpca.h"
#include "tests/test_support.h"

namespace fs = std::filesystem;
using namespace mpca;

namespace {

std::string EntryPc2(const std::string& name) { return test::SharedCorpus() + "/" + name + "/" + name + ".pc2"; }

// Max vertex error on part seams (vertices in several parts, or on a
// triangle that spans parts) and elsewhere.
std::pair<double, double> SeamErrors(const Animation& a, const std::vector<uint8_t>& bytes) {
  mpca_decoder* d = nullptr;
  EXPECT_EQ(mpca_decoder_create(bytes.data(), bytes.size(), nullptr, nullptr, &d), MPCA_OK);
  mpca_info info;
  mpca_decoder_info(d, &info);
  std::vector<int> count(a.vertex_count, 0);
  std::vector<uint32_t> part_of(a.vertex_count, 0);
  for (uint32_t p = 0; p < info.part_count; ++p) {
    mpca_part_info part;
    mpca_decoder_part(d, p, &part);
    std::vector<uint32_t> ids(part.vertex_count);
    mpca_decoder_part_vertices(d, p, ids.data(), ids.size());
    for (uint32_t v : ids) {
      ++count[v];
      part_of[v] = p;
    }
  }
  mpca_decoder_destroy(d);
  std::vector<bool> seam(a.vertex_count);
  for (uint32_t v = 0; v < a.vertex_count; ++v) seam[v] = count[v] > 1;
  for (size_t t = 0; t + 2 < a.triangles.size(); t += 3) {
    const uint32_t x = a.triangles[t], y = a.triangles[t + 1], z = a.triangles[t + 2];
    if (part_of[x] != part_of[y] || part_of[y] != part_of[z]) seam[x] = seam[y] = seam[z] = true;
  }
  Animation decoded = DecodeAnimation(bytes, "seams");
  double on_seams = 0, other = 0;
  for (uint32_t f = 0; f < a.frame_count; ++f)
    for (uint32_t v = 0; v < a.vertex_count; ++v) {
      const float* p = a.Frame(f) + 3 * v;
      const float* q = decoded.Frame(f) + 3 * v;
      const double e = std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
      double& worst = seam[v] ? on_seams : other;
      worst = std::max(worst, e);
    }
  return {on_seams, other};
}

}  // namespace

TEST(PartitionMetrics, KnownValues) {
  std::vector<uint32_t> a = {0, 0, 0, 1, 1, 1, 2, 2, 2};
  std::vector<uint32_t> relabelled = {5, 5, 5, 3, 3, 3, 9, 9, 9};
  EXPECT_DOUBLE_EQ(AdjustedRandIndex(a, relabelled), 1.0);
  EXPECT_NEAR(NormalizedMutualInformation(a, relabelled), 1.0, 1e-12);
  std::vector<uint32_t> crossed = {0, 1, 2, 0, 1, 2, 0, 1, 2};  // independent of a
  EXPECT_LT(AdjustedRandIndex(a, crossed), 0.0);
  EXPECT_NEAR(NormalizedMutualInformation(a, crossed), 0.0, 1e-12);
  // One vertex moved, by hand from the contingency table {2,1 | 0,3 | 0,0,3}:
  // pairs within cells 1+3+3 = 7, rows 3*3 = 9, columns 1+6+3 = 10, C(9,2) = 36;
  // ARI = (7 - 9*10/36) / ((9+10)/2 - 9*10/36) = 4.5 / 7 = 9/14.
  std::vector<uint32_t> moved = {0, 0, 1, 1, 1, 1, 2, 2, 2};
  EXPECT_NEAR(AdjustedRandIndex(a, moved), 9.0 / 14.0, 1e-12);
}

TEST(Segmentation, ComponentsNeverShareAPart) {
  Animation a = test::MediumCreature();
  enc::MeshGraph g = enc::BuildWeldedGraph(a);
  ASSERT_GE(g.component_count, 2u);  // body and ball (and one unused vertex)
  enc::Segmentation s = enc::Segment(a, g, {}, 3);
  EXPECT_GE(s.part_count, 2u);
  // The body's and the ball's vertices (all faces' vertices) are in different parts.
  const uint32_t body_vertex = 0, ball_vertex = a.vertex_count - 3;
  EXPECT_NE(g.component[g.group_of[body_vertex]], g.component[g.group_of[ball_vertex]]);
  EXPECT_NE(s.part_of_vertex[body_vertex], s.part_of_vertex[ball_vertex]);
  EXPECT_EQ(s.part_of_vertex.size(), a.vertex_count);
}

TEST(Segmentation, SharedAnalysesGiveTheSameDecompositions) {
  // The codec segments under several growing settings with one cache of
  // motion analyses; each must equal the decomposition made without it
  // (the independent reference), whatever order the settings run in.
  Animation a = test::MediumCreature();
  enc::MeshGraph g = enc::BuildWeldedGraph(a);
  std::vector<enc::MotionOptions> settings(3);
  settings[1].grow_quantile = 0.3;
  settings[1].min_part_fraction = 0.02;
  settings[2].grow_quantile = 0.5;
  settings[2].min_part_fraction = 0.02;
  settings[2].complexity_threshold = 0.02;  // a different analysis: must not reuse the others'
  // Each analysis option on its own makes a different analysis.
  for (int field = 0; field < 4; ++field) {
    enc::MotionOptions s;
    if (field == 0) s.correlation_threshold = 0.8;
    if (field == 1) s.epsilon = 0.3;
    if (field == 2) s.analysis_energy = 0.9;
    if (field == 3) s.max_analysis_bases = 6;
    settings.push_back(s);
  }
  enc::AnalysisCache cache;
  for (int round = 0; round < 2; ++round)
    for (int i = int(settings.size()) - 1; i >= 0; --i) {
      const enc::Segmentation alone = enc::Segment(a, g, settings[size_t(i)], 3);
      const enc::Segmentation shared = enc::Segment(a, g, settings[size_t(i)], 3, &cache);
      EXPECT_EQ(shared.part_of_group, alone.part_of_group) << i;
      EXPECT_EQ(shared.analysis.similarity, alone.analysis.similarity) << i;
      EXPECT_EQ(shared.complexity, alone.complexity) << i;
    }
}

TEST(Segmentation, BlockedAnalysisMatchesTheWholeMatrixOne) {
  // Large subsets are analysed a block of rows at a time (no whole aligned
  // copy of the frames). The whole-matrix analysis is the reference: a
  // mesh spanning several blocks, blocks small enough that every subset
  // of the third pass is blocked too, with the last block shorter.
  const Animation a = corpus::GenerateFamily(corpus::Family::kBiped, {32, 40, 30.0});
  ASSERT_GT(a.vertex_count, 1000u);
  const enc::MeshGraph g = enc::BuildWeldedGraph(a);
  enc::MotionOptions whole, blocked;
  whole.analysis_block_rows = 0;
  blocked.analysis_block_rows = 3 * 97;
  ASSERT_NE(3 * g.group_count() % blocked.analysis_block_rows, 0u);
  const enc::Segmentation w = enc::Segment(a, g, whole, 3);
  const enc::Segmentation b = enc::Segment(a, g, blocked, 3);
  EXPECT_GT(w.part_count, 1u);
  EXPECT_EQ(b.part_of_group, w.part_of_group);
  ASSERT_EQ(b.analysis.similarity.size(), w.analysis.similarity.size());
  ASSERT_EQ(b.complexity.size(), w.complexity.size());
  for (size_t s = 0; s < w.complexity.size(); ++s) EXPECT_NEAR(b.complexity[s], w.complexity[s], 1e-9) << s;
  for (size_t s = 0; s < w.analysis.similarity.size(); ++s) {
    ASSERT_EQ(b.analysis.similarity[s].size(), w.analysis.similarity[s].size()) << s;
    for (size_t e = 0; e < w.analysis.similarity[s].size(); ++e)
      EXPECT_NEAR(b.analysis.similarity[s][e], w.analysis.similarity[s][e], 1e-9) << s << " " << e;
  }
}

TEST(Segmentation, WeldingJoinsSplitVertices) {
  Animation a = test::SmallCreature();
  // Split vertex 0 into a duplicate that faces use instead of the original.
  Animation split = a;
  split.vertex_count += 1;
  split.positions.clear();
  for (uint32_t f = 0; f < a.frame_count; ++f) {
    split.positions.insert(split.positions.end(), a.Frame(f), a.Frame(f) + 3 * a.vertex_count);
    split.positions.insert(split.positions.end(), a.Frame(f), a.Frame(f) + 3);
  }
  for (size_t t = 0; t < 6; ++t)
    if (split.triangles[t] == 0) split.triangles[t] = a.vertex_count;
  enc::MeshGraph g = enc::BuildMeshGraph(split, 1e-6);
  EXPECT_EQ(g.group_of[0], g.group_of[a.vertex_count]);
  EXPECT_EQ(g.group_count(), size_t(a.vertex_count));
}

TEST(MotionCodec, RoundTripMeetsTargetAndKeepsOrder) {
  Animation a = test::MediumCreature();
  for (double target : {0.5, 0.1}) {
    EncodeOptions o;
    o.target_error = target;
    EncodeResult r = EncodeMotion(a, o);
    ASSERT_EQ(r.method, Method::kMotion);
    ASSERT_GE(r.parts.size(), 2u);
    // A parts file: version 2.0, or its 4.0 to 8.0 forms with the coding tools.
    EXPECT_TRUE(r.bytes[8] == 2 || (r.bytes[8] >= 4 && r.bytes[8] <= 8)) << int(r.bytes[8]);
    Animation d = DecodeAnimation(r.bytes, "motion");
    EXPECT_LE(MeasureError(a, d.positions.data()).kg_percent, target);
    EXPECT_EQ(enc::CanonicalTriangles(d.triangles), enc::CanonicalTriangles(a.triangles));
  }
}

TEST(MotionCodec, TimeSubspaceShortcutMeetsTheTargetLikeTheFullSolve) {
  // Parts solve their PCA in the clip's time subspace from 128 frames on
  // (parts with their own maps: in the subspace of their first solve).
  // Against the full per-part solve (the reference): the decoded file meets
  // the target, measured here on the input, the size stays within 6 %, and
  // the bytes do not depend on the thread count. Under affine alignment the
  // subspace is re-projected when the maps are requantized.
  for (corpus::Family family : {corpus::Family::kBiped, corpus::Family::kQuadruped})
    for (Alignment align : {Alignment::kAuto, Alignment::kAffine}) {
      const Animation a = corpus::GenerateFamily(family, {12, 160, 30.0});
      EncodeOptions o;
      o.threads = 1;
      o.align = align;
      // Without the Eq. 6 confirmation encode: its step search lands
      // within about 2 % of size on its own, which would hide what the
      // subspace costs.
      o.smooth_boundaries = false;
      const std::string what = corpus::FamilyName(family) + (align == Alignment::kAffine ? " affine" : " auto");
      o.part_pca_subspace = false;
      const EncodeResult full = EncodeMotion(a, o);
      o.part_pca_subspace = true;
      const EncodeResult shortcut = EncodeMotion(a, o);
      ASSERT_EQ(shortcut.method, Method::kMotion) << what << ": the parts path must run";
      EXPECT_GT(shortcut.parts.size(), 1u) << what;
      EXPECT_TRUE(shortcut.target_met) << what;
      const Animation back = DecodeAnimation(shortcut.bytes, what);
      EXPECT_LE(MeasureError(a, back.positions.data()).kg_percent, o.target_error) << what;
      // Within 6 %: the two step searches stop anywhere in the accepted
      // band (90 to 100 % of the target), or under it where a search
      // swings, which alone moves a file's size by a few per cent. On the
      // biped here the shortcut's search swings between 0.87 and 1.1 of the
      // target (a small budget step changes a part's component count) and
      // keeps its file at 0.888 of it, 7598 bytes; the full solve's lands
      // at 0.904 and its extra round closer (spec/quantization.md) at
      // 0.972, 7195 bytes: 5.6 % apart, 3.4 % (7348 bytes) before that
      // round existed. So the bar also lets a shortcut regression of a
      // few per cent through; comparing files of equal landing would be
      // the stricter test. With the clip's subspace alone (before the
      // own-map parts' one) they were within 1 %, and on the corpus the two
      // shortcuts together change the default sizes by 0.993 to 1.013
      // (geometric mean 1.000).
      EXPECT_LE(double(shortcut.bytes.size()), 1.06 * double(full.bytes.size()))
          << what << ": errors " << shortcut.error.kg_percent << " and " << full.error.kg_percent;
      EXPECT_GE(double(shortcut.bytes.size()), 0.97 * double(full.bytes.size())) << what;
      o.threads = 2;
      EXPECT_TRUE(EncodeMotion(a, o).bytes == shortcut.bytes) << what << ": thread count changed the bytes";
    }
}

TEST(MotionCodec, SmoothedConfirmationStartsWhereTheFirstEncodeEnded) {
  // The Eq. 6 smoothed layout is encoded from the unsmoothed encode's end
  // (its parts' map choices and step), so its per-part map trial is not
  // run again; the file still meets the target, measured on the input, and
  // does not depend on the thread count. The encoder's progress lines are
  // the witness of the work done.
  const Animation a = corpus::GenerateFamily(corpus::Family::kBiped, {12, 160, 30.0});
  EncodeOptions o;
  o.threads = 1;
  std::vector<std::string> said;
  o.progress = [&said](const std::string& s) { said.push_back(s); };
  const EncodeResult r = EncodeMotion(a, o);
  auto count = [&said](const std::string& what) {
    return std::count_if(said.begin(), said.end(), [&](const std::string& s) { return s.find(what) != std::string::npos; });
  };
  ASSERT_EQ(count("parts: PCA per part"), 2) << "premise: the smoothed layout is encoded to confirm it";
  EXPECT_EQ(count("trying per-part maps"), 1) << "the confirmation repeated the map trial";
  EXPECT_TRUE(r.target_met);
  EXPECT_LE(MeasureError(a, DecodeAnimation(r.bytes, "confirmed").positions.data()).kg_percent, o.target_error);
  o.threads = 2;
  o.progress = nullptr;
  EXPECT_TRUE(EncodeMotion(a, o).bytes == r.bytes) << "thread count changed the bytes";
}

TEST(MotionCodec, PartsDecodeFramesIndependently) {
  Animation a = test::MediumCreature();
  EncodeResult r = EncodeMotion(a, {});
  Animation all = DecodeAnimation(r.bytes, "all");
  Animation one = DecodeAnimation(r.bytes, "one", 77, 1);
  for (size_t i = 0; i < size_t(3) * a.vertex_count; ++i) ASSERT_EQ(one.positions[i], all.Frame(77)[i]);
}

TEST(MotionCodec, FallsBackToOnePartWhereDecompositionDoesNotPay) {
  Animation a = test::SmallCreature();  // too small for parts to pay
  // The premise, measured: the per-part file is the larger one here.
  EncodeOptions pca;
  pca.method = Method::kPca;
  const EncodeResult single = Encode(a, pca), parts = EncodeMotion(a, {});
  ASSERT_GT(parts.bytes.size(), single.bytes.size());
  // What the user gets from the default: a one-part 1.0 file that meets the target.
  const EncodeResult r = Encode(a, {});
  mpca_decoder* d = nullptr;
  ASSERT_EQ(mpca_decoder_create(r.bytes.data(), r.bytes.size(), nullptr, nullptr, &d), MPCA_OK);
  mpca_info info;
  ASSERT_EQ(mpca_decoder_info(d, &info), MPCA_OK);
  mpca_decoder_destroy(d);
  EXPECT_EQ(info.part_count, 1u);
  EXPECT_EQ(info.version_major, 1);
  EXPECT_EQ(r.bytes, single.bytes);
  EXPECT_LE(MeasureError(a, DecodeAnimation(r.bytes, "fallback").positions.data()).kg_percent, 0.5);
}

struct RatioCase {
  const char* entry;
  double target;
  double bar;  // motion bytes / single-pass PCA bytes must not exceed it
};
void PrintTo(const RatioCase& c, std::ostream* os) { *os << c.entry << "@" << c.target; }

class MotionCorpus : public ::testing::TestWithParam<RatioCase> {};

// The seed paper's claim, and ours: at equal error, motion files are
// smaller than the best single-pass PCA file (its alignment chosen by rate,
// so the ratio measures the decomposition alone) on articulated
// characters; on single connected meshes (horse, cow) too. Bars sit above
// the ratios measured in bench/results.md with some room.
TEST_P(MotionCorpus, SmallerThanSinglePassPca) {
  MPCA_REQUIRE_CORPUS();
  const RatioCase c = GetParam();
  Animation a = io::ReadAnimation(EntryPc2(c.entry), {});
  EncodeOptions o;
  o.target_error = c.target;
  // The decomposition's gain alone, as the seed paper measures it: mesh
  // prediction (version 4) helps the single pass's whole-mesh bases more
  // than small parts' and has its own test (coding_tools_test).
  o.mesh_prediction = false;
  EncodeResult motion = Encode(a, o);
  // The best single pass, found here by forcing each alignment rather than
  // trusting the encoder's own choice between them.
  o.method = Method::kPca;
  o.align = Alignment::kNone;
  EncodeResult pca = Encode(a, o);
  o.align = Alignment::kAffine;
  EncodeResult affine = Encode(a, o);
  if (affine.bytes.size() < pca.bytes.size()) pca = affine;
  ASSERT_TRUE(motion.target_met && pca.target_met);
  const double ratio = double(motion.bytes.size()) / double(pca.bytes.size());
  std::printf("[ motion ] %-16s target %.1f%%: motion %zu bytes (%zu parts), pca %zu bytes, ratio %.3f\n", c.entry,
              c.target, motion.bytes.size(), motion.parts.size(), pca.bytes.size(), ratio);
  EXPECT_LE(ratio, c.bar) << c.entry << " at " << c.target << " %";
  // The horse is one connected mesh: the file written must be split into
  // parts (legs, head and neck, tail, body), as the seed paper's Fig. 6.
  if (std::string(c.entry) == "horse-gallop") {
    mpca_decoder* d = nullptr;
    ASSERT_EQ(mpca_decoder_create(motion.bytes.data(), motion.bytes.size(), nullptr, nullptr, &d), MPCA_OK);
    mpca_info info;
    ASSERT_EQ(mpca_decoder_info(d, &info), MPCA_OK);
    mpca_decoder_destroy(d);
    EXPECT_TRUE(info.version_major == 2 || info.version_major >= 4);  // parts layouts (2, 4, 5, 6)
    EXPECT_GE(info.part_count, 6u);
  }
  // Seams: vertices on part borders are no worse than the rest.
  if (motion.method == Method::kMotion) {
    auto [seams, other] = SeamErrors(a, motion.bytes);
    std::printf("[ seams  ] %-16s target %.1f%%: max error on seams %.4g, elsewhere %.4g, ratio %.2f\n", c.entry,
                c.target, seams, other, other > 0 ? seams / other : 0.0);
    // Connected meshes cut by quantile thresholds have long borders through
    // deforming skin: pcow at 0.5 % measures 1.54 (bench/results.md), so
    // their bar is 1.6; meshes cut along components keep 1.5.
    const bool connected = std::string(c.entry) == "horse-gallop" || std::string(c.entry) == "pcow";
    EXPECT_LE(seams, (connected ? 1.6 : 1.5) * other);
  }
}
INSTANTIATE_TEST_SUITE_P(Articulated, MotionCorpus,
                         ::testing::Values(RatioCase{"chickenCrossing", 0.5, 0.35}, RatioCase{"chickenCrossing", 0.1, 0.35},
                                           RatioCase{"CesiumMan", 0.5, 0.85}, RatioCase{"CesiumMan", 0.1, 0.85},
                                           RatioCase{"walker", 0.5, 0.7}, RatioCase{"walker", 0.1, 0.65},
                                           RatioCase{"horse-gallop", 0.5, 0.7}, RatioCase{"horse-gallop", 0.1, 0.7},
                                           RatioCase{"pcow", 0.5, 0.9}, RatioCase{"pcow", 0.1, 0.9}),
                         [](const auto& info) {
                           std::string name = info.param.entry;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name + (info.param.target == 0.5 ? "_0p5" : "_0p1");
                         });

// Cloth: the affine fit of each frame to the first turned the flag's
// in-place motion into rank (8.5 bpvf at 0.5 % in v0.3.0). The default must
// find the unaligned file, at most 1.0 bpvf, and meet the target.
TEST(MotionCorpus, FlagIsCodedWithoutAlignmentByDefault) {
  MPCA_REQUIRE_CORPUS();
  Animation a = io::ReadAnimation(EntryPc2("flag"), {});
  EncodeOptions o;
  o.target_error = 0.5;
  EncodeResult r = Encode(a, o);
  const Animation back = DecodeAnimation(r.bytes, "flag");
  EXPECT_LE(MeasureError(a, back.positions.data()).kg_percent, 0.5);
  const double bpvf = 8.0 * double(r.bytes.size()) / (double(a.vertex_count) * a.frame_count);
  EXPECT_LE(bpvf, 1.0);
}

// Rigid pieces with their own maps need no components (k = 0): all their
// error is in their maps and means, which follow the allocation's step. An
// allocation blind to that (maps and means a fixed cost) chose the step for
// no values at all and made a motion file larger than the single pass's
// (the default then wrote the single-pass file). The reference is that
// independent encoder: the default must come out well under it.
TEST(MotionCodec, RigidPiecesCostFarLessThanOnePca) {
  const Animation a = corpus::GenerateFamily(corpus::Family::kRigidPieces, {48, 200, 30});
  for (double target : {0.5, 0.1}) {
    EncodeOptions o;
    o.target_error = target;
    const EncodeResult r = Encode(a, o);
    o.method = Method::kPca;
    const EncodeResult single = Encode(a, o);
    ASSERT_TRUE(r.target_met && single.target_met) << target;
    EXPECT_LE(MeasureError(a, DecodeAnimation(r.bytes, "rigid pieces").positions.data()).kg_percent, target);
    std::printf("[ rigid  ] target %.1f%%: default %zu bytes (%zu parts), single pass %zu bytes, ratio %.3f\n", target,
                r.bytes.size(), r.parts.size(), single.bytes.size(), double(r.bytes.size()) / double(single.bytes.size()));
    EXPECT_LE(double(r.bytes.size()), 0.6 * double(single.bytes.size())) << target;
  }
}

// The map trial skips a part's own-map PCA where its maps and mean alone
// cost at least what the part has (OwnBuild). That bound is meant to be
// exact: the file must be the one made with every PCA, here on rigid
// pieces (similarity maps win at little more than their maps and mean
// cost) and on a connected biped. A bound off by 2x changes these files
// (checked); one off by 25 % does not, so this guards the bound's logic,
// not its last bit.
TEST(MotionCodec, SkippingMapTrialBuildsChangesNothing) {
  const Animation inputs[] = {corpus::GenerateFamily(corpus::Family::kRigidPieces, {48, 200, 30}),
                              corpus::GenerateFamily(corpus::Family::kBiped, {16, 60, 30})};
  for (const Animation& a : inputs) {
    EncodeOptions o;
    o.target_error = 0.1;
    const EncodeResult pruned = EncodeMotion(a, o);
    o.prune_map_trial = false;
    const EncodeResult full = EncodeMotion(a, o);
    EXPECT_EQ(pruned.bytes, full.bytes) << a.source;
  }
}

// The map trial solves its own-map PCAs in a sketched time subspace
// (EncodeOptions::sketch_map_trial): rigid pieces over 200 frames are the
// case it is for (every part tries its own maps). The sketch must be used
// (the progress report counts the PCAs made either way) and cost at most
// 1 % in size against the trial with every PCA in full.
TEST(MotionCodec, MapTrialSolvesItsPcasInASketchAtNoCostInSize) {
  const Animation a = corpus::GenerateFamily(corpus::Family::kRigidPieces, {48, 200, 30});
  struct Trial {
    EncodeResult result;
    int pcas = 0, sketched = 0;
  };
  auto encode = [&a](double target, bool sketch) {
    Trial t;
    EncodeOptions o;
    o.target_error = target;
    o.sketch_map_trial = sketch;
    o.progress = [&t](const std::string& s) {
      int parts = 0, pcas = 0, sketched = 0;
      if (std::sscanf(s.c_str(), "per-part maps of %d parts: %d PCAs, %d in a sketched", &parts, &pcas, &sketched) == 3)
        t.pcas += pcas, t.sketched += sketched;
    };
    t.result = EncodeMotion(a, o);
    return t;
  };
  for (double target : {0.5, 0.1}) {
    const Trial sketched = encode(target, true), full = encode(target, false);
    ASSERT_TRUE(sketched.result.target_met && full.result.target_met) << target;
    EXPECT_LE(MeasureError(a, DecodeAnimation(sketched.result.bytes, "rigid pieces").positions.data()).kg_percent,
              target);
    std::printf("[ sketch ] target %.1f%%: %d PCAs, %d sketched, %zu bytes; in full: %d PCAs, %zu bytes\n", target,
                sketched.pcas, sketched.sketched, sketched.result.bytes.size(), full.pcas, full.result.bytes.size());
    EXPECT_GT(full.pcas, 0) << target;
    EXPECT_EQ(full.sketched, 0) << target;
    // Every part of this clip needs few components: every PCA sketched, as
    // many as in full (a sketch thrown away for a full PCA would add one).
    EXPECT_EQ(sketched.sketched, sketched.pcas) << target;
    EXPECT_EQ(sketched.pcas, full.pcas) << target;
    EXPECT_LE(double(sketched.result.bytes.size()), 1.01 * double(full.result.bytes.size())) << target;
  }
}

// A default encode's two sides share the clip's Grams (enc_clip_grams.h):
// each side's file must be the one it makes alone, whichever side made the
// Grams, and the second side must really ask for them (else the rest would
// pass with no sharing at all). 140 frames: the motion side's subspace, the
// user of the shared Gram, starts at 128.
TEST(MotionCodec, SharedGramsMakeTheFilesEachSideMakesAlone) {
  const Animation a = corpus::GenerateCreature({24, 12, 140, 30.0});
  const EncodeOptions o;
  const std::vector<uint8_t> motion = EncodeMotion(a, o).bytes, single = EncodePca(a, o).bytes;
  {
    enc::ClipGrams grams;  // the single pass first, as in most default encodes
    EXPECT_TRUE(enc::FinishBest(EncodePcaCandidates(a, o, &grams), o).bytes == single);
    const size_t made = grams.made(), asked = grams.requests();
    EXPECT_EQ(made, 2u);  // with and without affine alignment
    EXPECT_TRUE(enc::FinishBest(EncodeMotionCandidates(a, o, &grams), o).bytes == motion);
    EXPECT_EQ(grams.made(), made) << "the motion side made its own Grams";
    EXPECT_GE(grams.requests() - asked, 2u) << "the motion side did not ask for the shared Grams";
  }
  {
    enc::ClipGrams grams;  // the motion side first (one thread, or a slow single pass)
    EXPECT_TRUE(enc::FinishBest(EncodeMotionCandidates(a, o, &grams), o).bytes == motion);
    const size_t made = grams.made(), asked = grams.requests();
    EXPECT_EQ(made, 2u);
    EXPECT_TRUE(enc::FinishBest(EncodePcaCandidates(a, o, &grams), o).bytes == single);
    EXPECT_EQ(grams.made(), made) << "the single pass made its own Grams";
    EXPECT_GE(grams.requests() - asked, 2u) << "the single pass did not ask for the shared Grams";
  }
}

// The default encode's bytes for one thread (the sides one after the
// other, the motion side making the Grams) and for several (side by side,
// the single pass usually first) on a clip where the shared Gram is used
// (140 frames) and spans several row blocks (over 1365 vertices).
TEST(MotionCodec, SharedGramsGiveTheSameFileForAnyThreadCount) {
  const Animation a = corpus::GenerateCreature({48, 30, 140, 30.0});
  ASSERT_GT(3 * a.vertex_count, uint32_t(enc::kRowBlock));
  EncodeOptions o;
  o.threads = 1;
  const std::vector<uint8_t> one = Encode(a, o).bytes;
  for (int threads : {2, 4}) {
    o.threads = threads;
    EXPECT_TRUE(Encode(a, o).bytes == one) << threads << " threads";
  }
}

// A part whose own-map allocation takes more than half of its sketch is
// solved again in full (SketchHolds): on the generated biped at 200 frames
// and 0.5 % a few parts do (2 when written, counted over every
// decomposition the trial runs on), most do not. Each redone part makes one
// PCA more than the trial in full, and the file stays within 1 % of the
// one made with every trial PCA in full.
TEST(MotionCodec, MapTrialSolvesAgainInFullWhereTheSketchIsTooNarrow) {
  const Animation a = corpus::GenerateFamily(corpus::Family::kBiped, {48, 200, 30});
  struct Trial {
    EncodeResult result;
    int pcas = 0, sketched = 0, redone = 0;
  };
  auto encode = [&a](bool sketch) {
    Trial t;
    EncodeOptions o;
    o.sketch_map_trial = sketch;
    o.progress = [&t](const std::string& s) {
      int parts = 0, pcas = 0, sketched = 0, redone = 0;
      if (std::sscanf(s.c_str(), "per-part maps of %d parts: %d PCAs, %d in a sketched subspace (%d", &parts, &pcas,
                      &sketched, &redone) == 4)
        t.pcas += pcas, t.sketched += sketched, t.redone += redone;
    };
    t.result = EncodeMotion(a, o);
    return t;
  };
  const Trial sketched = encode(true), full = encode(false);
  ASSERT_TRUE(sketched.result.target_met && full.result.target_met);
  EXPECT_LE(MeasureError(a, DecodeAnimation(sketched.result.bytes, "biped").positions.data()).kg_percent, 0.5);
  std::printf("[ sketch ] %d PCAs, %d sketched, %d solved again in full, %zu bytes; in full: %d PCAs, %zu bytes\n",
              sketched.pcas, sketched.sketched, sketched.redone, sketched.result.bytes.size(), full.pcas,
              full.result.bytes.size());
  EXPECT_GE(sketched.redone, 1);
  EXPECT_LT(sketched.redone, sketched.sketched / 2);  // a refusal that fired for every part would pass the rest
  EXPECT_EQ(full.sketched, 0);
  EXPECT_EQ(full.redone, 0);
  // Each part solved again makes one PCA (in full) beyond its sketch.
  EXPECT_EQ(sketched.pcas - sketched.sketched, sketched.redone);
  EXPECT_EQ(sketched.pcas, full.pcas + sketched.redone);
  EXPECT_LE(double(sketched.result.bytes.size()), 1.01 * double(full.result.bytes.size()));
}

// Large frames are encoded holding one copy at a time (the sides one after
// the other, the global alignments scored one after the other, unaligned
// frames made again when they win): the same bytes as side by side. Run
// here on small clips by lowering the threshold: rigid pieces over 140
// frames, whose unaligned frames win and are made again with their time
// subspace (without part maps too, so that the parts are cut from those
// frames), and a biped.
TEST(MotionCodec, OneCopyAtATimeMakesTheSameFile) {
  const Animation rigid = corpus::GenerateFamily(corpus::Family::kRigidPieces, {24, 140, 30});
  const Animation biped = corpus::GenerateFamily(corpus::Family::kBiped, {16, 60, 30});
  const struct {
    const Animation& a;
    bool part_maps;
  } inputs[] = {{rigid, true}, {rigid, false}, {biped, true}};
  for (const auto& [a, part_maps] : inputs) {
    EncodeOptions o;
    o.target_error = 0.1;
    o.threads = 2;
    o.part_alignment = part_maps;
    const EncodeResult side_by_side = Encode(a, o);
    o.one_copy_above = 0;
    const EncodeResult one_at_a_time = Encode(a, o);
    ASSERT_TRUE(side_by_side.target_met) << a.source;
    EXPECT_EQ(one_at_a_time.bytes, side_by_side.bytes) << a.source << (part_maps ? "" : ", no part maps");
  }
}

// The decomposition settings are ranked by estimate, first without part
// maps. On chickenCrossing at 0.1 % the 24-part setting ranks second
// without them and makes the smallest file with them: the default must
// find it. The reference is each setting forced by hand (which disables
// the search) and encoded to the end.
TEST(MotionCorpus, ChoosesTheSmallestDecompositionOnceItsPartsHaveMaps) {
  MPCA_REQUIRE_CORPUS();
  const Animation a = io::ReadAnimation(EntryPc2("chickenCrossing"), {});
  EncodeOptions o;
  o.target_error = 0.1;
  const EncodeResult chosen = Encode(a, o);
  ASSERT_TRUE(chosen.target_met);
  size_t best = SIZE_MAX;
  const double settings[3][2] = {{0, 0.05}, {0.3, 0.02}, {0.5, 0.02}};  // grow quantile (0: threshold 0.8), fragments
  for (const auto& s : settings) {
    EncodeOptions forced = o;
    forced.motion.adaptive = false;
    forced.motion.grow_quantile = s[0];
    forced.motion.min_part_fraction = s[1];
    const EncodeResult r = Encode(a, forced);
    ASSERT_TRUE(r.target_met);
    std::printf("[ layout ] quantile %.1f, fragments %.2f: %zu bytes, %zu parts\n", s[0], s[1], r.bytes.size(),
                r.parts.size());
    best = std::min(best, r.bytes.size());
  }
  std::printf("[ layout ] default: %zu bytes, %zu parts\n", chosen.bytes.size(), chosen.parts.size());
  EXPECT_LE(double(chosen.bytes.size()), 1.01 * double(best));
}

TEST(MotionCorpus, WalkerPartsAgreeWithItsBones) {
  MPCA_REQUIRE_CORPUS();
  Animation a = io::ReadAnimation(EntryPc2("walker"), {});
  std::ifstream in(test::SharedCorpus() + "/walker/walker.labels");
  std::vector<uint32_t> labels;
  for (long v; in >> v;) labels.push_back(uint32_t(v));
  ASSERT_EQ(labels.size(), a.vertex_count);
  enc::MeshGraph g = enc::BuildWeldedGraph(a);
  enc::MotionOptions o;
  o.min_part_fraction = 0.02;  // mpca-seg's default
  enc::Segmentation s = enc::Segment(a, g, o, 3);
  const double ari = AdjustedRandIndex(labels, s.part_of_vertex);
  const double nmi = NormalizedMutualInformation(labels, s.part_of_vertex);
  std::printf("[ walker ] %u parts, ARI %.3f, NMI %.3f\n", s.part_count, ari, nmi);
  EXPECT_GE(ari, 0.6);
}

TEST(SimilarityMaps, MatrixIsAScaledRotation) {
  const double q[kSimilarityEntries] = {0.3, -1.1, 0.7, 1, 2, 3, std::log(1.5)};
  float m[12];
  SimilarityToMatrix(q, m);
  Eigen::Matrix3d l;
  l << m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10];
  EXPECT_LT((l * l.transpose() - 2.25 * Eigen::Matrix3d::Identity()).norm(), 1e-5);
  EXPECT_NEAR(l.determinant(), 1.5 * 1.5 * 1.5, 1e-5);
  // The rotation vector's axis is left fixed (up to scale).
  Eigen::Vector3d axis(0.3, -1.1, 0.7);
  EXPECT_LT((l * axis - 1.5 * axis).norm(), 1e-5);
  EXPECT_EQ(m[3], 1.0f);
  EXPECT_EQ(m[11], 3.0f);
  const double tiny[kSimilarityEntries] = {1e-8, 0, 0, 0, 0, 0, 0};  // the small-angle branch
  SimilarityToMatrix(tiny, m);
  EXPECT_NEAR(m[0], 1.0f, 1e-7);
  EXPECT_NEAR(m[9], 1e-8f, 1e-12);
}

// FitAlignment's stored map D_k takes the first frame, centred, to frame k:
// for frame 1 = A x + t it is [A | A c0 + t] (c0 the first frame's
// centroid), up to the fit's tiny ridge towards the identity. A
// non-symmetric A, so that a transposed cross term shows.
TEST(AffineMaps, FitRecoversAKnownAffineMotion) {
  Animation a = test::SmallCreature();
  a.frame_count = 2;
  a.positions.resize(size_t(a.vertex_count) * 6);
  const double m[3][3] = {{1.1, 0.3, -0.2}, {-0.1, 0.9, 0.4}, {0.25, -0.15, 1.2}};
  const double t[3] = {0.5, -1.5, 2.0};
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (uint32_t i = 0; i < a.vertex_count; ++i)
    for (int r = 0; r < 3; ++r) {
      double x = t[r];
      for (int k = 0; k < 3; ++k) x += m[r][k] * a.Frame(0)[3 * i + uint32_t(k)];
      a.Frame(1)[3 * i + uint32_t(r)] = float(x);
      c(r) += a.Frame(0)[3 * i + uint32_t(r)];
    }
  c /= a.vertex_count;
  for (int threads : {1, 2}) {
    const std::vector<enc::AffineMap> fit = enc::FitAlignment(a, threads);
    ASSERT_EQ(fit.size(), 2u);
    for (int r = 0; r < 3; ++r) {
      double translation = t[r];
      for (int k = 0; k < 3; ++k) {
        translation += m[r][k] * c(k);
        EXPECT_NEAR(fit[1][size_t(4 * r + k)], m[r][k], 1e-4) << r << k;
        EXPECT_NEAR(fit[0][size_t(4 * r + k)], r == k ? 1.0 : 0.0, 1e-4) << r << k;
      }
      EXPECT_NEAR(fit[1][size_t(4 * r + 3)], translation, 1e-4) << r;
      EXPECT_NEAR(fit[0][size_t(4 * r + 3)], c(r), 1e-4) << r;
    }
  }
}

TEST(SimilarityMaps, FitRecoversARigidMotion) {
  Animation a = test::SmallCreature();
  a.frame_count = 2;
  a.positions.resize(size_t(a.vertex_count) * 6);
  const double q[kSimilarityEntries] = {0.2, 0.5, -0.4, 0.3, -2, 1, std::log(0.8)};
  float m[12];
  SimilarityToMatrix(q, m);
  // Frame 1 = the map applied to frame 0 centred.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (uint32_t i = 0; i < a.vertex_count; ++i) c += Eigen::Vector3d(a.Frame(0)[3 * i], a.Frame(0)[3 * i + 1], a.Frame(0)[3 * i + 2]);
  c /= a.vertex_count;
  for (uint32_t i = 0; i < a.vertex_count; ++i) {
    const double x = a.Frame(0)[3 * i] - c.x(), y = a.Frame(0)[3 * i + 1] - c.y(), z = a.Frame(0)[3 * i + 2] - c.z();
    for (int r = 0; r < 3; ++r) a.Frame(1)[3 * i + uint32_t(r)] = float(m[4 * r] * x + m[4 * r + 1] * y + m[4 * r + 2] * z + m[4 * r + 3]);
  }
  auto fit = enc::FitSimilarity(a);
  for (int e = 0; e < kSimilarityEntries; ++e) EXPECT_NEAR(fit[1][size_t(e)], q[e], 1e-5) << e;
}
