// Per-part PCA encoder (the seed paper's second and third passes): the
// mesh is decomposed by motion, border vertices are shared between parts
// and blended by the decoder, and the parts' component counts are chosen
// jointly for the least rate at the target error.
#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <memory>
#include <mutex>
#include <system_error>
#include <string>
#include <thread>

#include "codec/enc/decode_animation.h"
#include "codec/enc/enc_allocation.h"
#include "codec/enc/enc_boundary.h"
#include "codec/enc/enc_mesh_graph.h"
#include "codec/enc/enc_memory.h"
#include "codec/enc/enc_parallel.h"
#include "codec/enc/enc_parts.h"
#include "codec/enc/enc_quantize.h"
#include "codec/enc/enc_self_check.h"
#include "codec/enc/enc_segment.h"
#include "codec/enc/enc_stream.h"
#include "codec/enc/enc_target.h"
#include "codec/enc/enc_topology.h"
#include "codec/enc/encoder.h"
#include "codec/enc/enc_windows.h"

namespace mpca {
namespace {

using namespace enc;

constexpr double kAim = 0.95;
constexpr int kMaxAttempts = 8;
constexpr int kConvergenceAttempts = 12;  // finer-only rounds after kMaxAttempts
constexpr int kMaxPartComponents = 96;
constexpr int kMaxRequantizations = 3;  // of maps and means, in a layout's refinement
// Layout ranking with per-part maps (EncodeMotion): the map trial of every
// layout runs when the chosen one's cut its estimate below this share.
constexpr double kMapsReorder = 0.9;

struct PartData {
  PartMembership membership;
  Eigen::MatrixXd y;  // aligned, part-mean-removed, 3n x M
  QuantizedArray mean;
  GramPca pca;
  Eigen::MatrixXd bases;  // unit, 3n x kmax
  bool own_alignment = false;
  bool similarity = false;   // own maps are similarities (7 parameters)
  QuantizedArray alignment;  // the part's own maps
  double amplification = 1;  // of its maps: aligned-space error -> frame-space error
  // With own maps: the time vectors of the part's first PCA (basis only;
  // a sketched one's when the map trial sketched it, so then at most the
  // sketch's width). A requantization moves the maps by a fraction of a
  // step, so the rebuilt frames' PCA is solved in this subspace (J x J)
  // instead of over all frames again; what it misses is counted as error
  // (ProjectedPca).
  std::shared_ptr<const TimeSubspace> own_subspace;
  bool sketched = false;  // its PCA was solved in a sketched time subspace (BuildPart)
};

// KG error over each part's own vertices, for the part table report.
std::vector<PartReport> ReportParts(const Animation& a, const Animation& d, const std::vector<PartData>& parts,
                                    const std::vector<int>& k) {
  std::vector<PartReport> out(parts.size());
  for (size_t p = 0; p < parts.size(); ++p) {
    const auto& vs = parts[p].membership.vertices;
    double err = 0, spread = 0;
    for (uint32_t f = 0; f < a.frame_count; ++f) {
      double c[3] = {0, 0, 0};
      for (uint32_t v : vs)
        for (int i = 0; i < 3; ++i) c[i] += a.Frame(f)[3 * v + uint32_t(i)];
      for (double& x : c) x /= double(vs.size());
      for (uint32_t v : vs)
        for (int i = 0; i < 3; ++i) {
          const double x = a.Frame(f)[3 * v + uint32_t(i)];
          err += (x - d.Frame(f)[3 * v + uint32_t(i)]) * (x - d.Frame(f)[3 * v + uint32_t(i)]);
          spread += (x - c[i]) * (x - c[i]);
        }
    }
    out[p].vertices = uint32_t(vs.size());
    out[p].shared = uint32_t(parts[p].membership.shared);
    out[p].components = uint32_t(k[p]);
    out[p].kg_percent = spread > 0 ? 100 * std::sqrt(err / spread) : 0;
  }
  return out;
}

// Fills `d` (whose membership is set) for PCA: the part's frames, aligned
// by the global maps or by its own, less its quantized mean; its PCA and
// bases. Steps come from budget shares, or from noise_step when > 0.
// The frames every part without its own maps is cut from: the global
// alignment (none or affine) and, when it pays, their dominant time
// subspace with the frames projected onto it.
// Shared, not copied, by every layout scored under them (a long clip's
// frames are hundreds of megabytes).
struct GlobalFrames {
  std::shared_ptr<const Prepared> prepared;
  std::shared_ptr<const TimeSubspace> subspace;  // null: parts solve their full PCA
};

// What the subspace may miss: a small share of the squared-error budget,
// counted as error in every estimate, so choices made through it stay honest.
constexpr double kSubspaceShare = 0.02;

// A copy of the subspace's basis without the projection z (3N x J), for
// holding between requantizations; EncodeLayout's requantize projects again.
std::shared_ptr<TimeSubspace> BasisOnly(const TimeSubspace& s) {
  auto basis = std::make_shared<TimeSubspace>();
  basis->v = s.v;
  basis->v_sum = s.v_sum;
  return basis;
}

GlobalFrames MakeGlobalFrames(const Animation& a, bool aligned, double budget, const EncodeOptions& o) {
  GlobalFrames g;
  auto prepared = std::make_shared<Prepared>(Prepare(a, aligned, budget, /*remove_mean=*/false, 0, false, o.threads));
  auto subspace = std::make_shared<TimeSubspace>();
  if (o.part_pca_subspace &&
      DominantTimeSubspace(prepared->y, kSubspaceShare * budget / prepared->amplification, subspace.get()))
    g.subspace = std::move(subspace);
  g.prepared = std::move(prepared);
  return g;
}

// Unaligned global frames without the frames themselves: their mean, and
// their subspace's basis without its projection. WithFramesAgain makes
// them again, the same values (Prepare and the projection are functions of
// the input).
GlobalFrames WithoutFrames(const GlobalFrames& f) {
  GlobalFrames kept;
  auto prepared = std::make_shared<Prepared>();
  prepared->alignment = f.prepared->alignment;
  prepared->mean = f.prepared->mean;
  prepared->amplification = f.prepared->amplification;
  kept.prepared = std::move(prepared);
  if (f.subspace) kept.subspace = BasisOnly(*f.subspace);
  return kept;
}

GlobalFrames WithFramesAgain(const Animation& a, double budget, const EncodeOptions& o, const GlobalFrames& kept) {
  GlobalFrames f;
  auto prepared = std::make_shared<Prepared>(Prepare(a, false, budget, /*remove_mean=*/false, 0, false, o.threads));
  if (kept.subspace) {
    auto subspace = std::make_shared<TimeSubspace>(*kept.subspace);
    subspace->z = prepared->y * subspace->v;  // as DominantTimeSubspace projects
    f.subspace = std::move(subspace);
  }
  f.prepared = std::move(prepared);
  return f;
}

// The part's frames aligned by its own maps, less its quantized mean, into
// `d` (whose membership is set). Returns the estimated bits of those maps
// and that mean: what the part costs whatever its k.
double PrepareOwnFrames(const Animation& a, bool similarity, double budget, double noise_step, PartData* d) {
  const double share = budget * double(d->membership.vertices.size()) / a.vertex_count;
  d->own_alignment = true;
  d->similarity = similarity;
  const Animation sub = SubAnimation(a, d->membership.vertices);
  Prepared prepared = Prepare(sub, true, share, /*remove_mean=*/false, noise_step, similarity);
  d->y = std::move(prepared.y);
  d->alignment = std::move(prepared.alignment);
  d->amplification = prepared.amplification;
  d->mean = RemoveMean(d->y, share, noise_step);
  return EstimateBits(d->mean) + EstimateBits(d->alignment);
}

// `frames_ready`: PrepareOwnFrames has filled d with these settings.
// `sketch_width` > 0: a part with its own maps and no subspace yet solves
// its PCA in a sketched time subspace of that width where it can
// (SketchedTimeSubspace), instead of the full PCA.
PartCandidate BuildPart(const Animation& a, const Prepared& global, const TimeSubspace* subspace, bool own_alignment,
                        bool similarity, double budget, double noise_step, bool keep_subspace, PartData* d,
                        bool frames_ready = false, Eigen::Index sketch_width = 0) {
  // One part holding the whole mesh may need every component (noise, long
  // rich clips); parts of a decomposition are capped to bound the bases.
  const bool whole_mesh = d->membership.vertices.size() == a.vertex_count;
  const uint32_t n = a.vertex_count, m = a.frame_count;
  const uint32_t np = uint32_t(d->membership.vertices.size());
  const double share = budget * np / n;
  if (own_alignment) {
    if (!frames_ready) PrepareOwnFrames(a, similarity, budget, noise_step, d);
  } else {
    d->own_alignment = false;
    d->similarity = false;
    d->y.resize(3 * Eigen::Index(np), m);
    AdviseHugePagesFor(d->y);
    for (uint32_t i = 0; i < np; ++i) d->y.middleRows(3 * i, 3) = global.y.middleRows(3 * d->membership.vertices[i], 3);
    d->alignment = QuantizedArray();
    d->amplification = global.amplification;
    d->mean = RemoveMean(d->y, share, noise_step);
  }
  const int wanted = whole_mesh ? -1 : kMaxPartComponents;
  if (!own_alignment) d->own_subspace.reset();
  // Own maps move the part out of the clip's subspace; rebuilt with them
  // requantized, it is solved in the subspace of its own last full solve.
  const bool own_projected = own_alignment && d->own_subspace;
  const bool projected = subspace && !own_alignment;
  if (projected && subspace->z.rows() != global.y.rows())
    throw std::logic_error("BuildPart: the subspace has no projection of these frames");
  if (own_projected) {
    const Eigen::MatrixXd z = d->y * d->own_subspace->v;
    d->pca = ProjectedPca(z, d->own_subspace->v, d->y.squaredNorm(), wanted, &d->bases);
  } else if (projected) {
    // The part's rows of the projected global frames, less its quantized
    // mean (a constant per row, which projects onto V^T 1).
    const Eigen::Index j = subspace->v.cols();
    Eigen::MatrixXd z(3 * Eigen::Index(np), j);
    for (uint32_t i = 0; i < np; ++i)
      for (uint32_t c = 0; c < 3; ++c) {
        const double mean = Dequantize(d->mean.values[size_t(c) * np + i], d->mean.steps[c]);
        z.row(3 * i + c) = subspace->z.row(3 * Eigen::Index(d->membership.vertices[i]) + c) -
                           mean * subspace->v_sum.transpose();
      }
    d->pca = ProjectedPca(z, subspace->v, d->y.squaredNorm(), wanted, &d->bases);
  }
  TimeSubspace sketch;
  const bool sketched = own_alignment && !own_projected && !whole_mesh && sketch_width > 0 &&
                        SketchedTimeSubspace(d->y, sketch_width, &sketch);
  d->sketched = sketched;
  if (sketched) d->pca = ProjectedPca(sketch.z, sketch.v, d->y.squaredNorm(), wanted, &d->bases);
  else if (!projected && !own_projected) d->pca = ComputeGramPca(d->y, wanted);
  const int kmax = whole_mesh ? d->pca.rank : std::min(d->pca.rank, kMaxPartComponents);
  if (!projected && !own_projected && !sketched) d->bases = SpatialBases(d->y, d->pca, kmax);  // ProjectedPca wrote them
  if (own_alignment && keep_subspace && !own_projected) {
    // Kept for the rebuilds where it saves work (at least 128 frames, at
    // most half of them in the subspace), as the clip's subspace is.
    auto basis = std::make_shared<TimeSubspace>();
    if (SubspaceOfTimeVectors(d->pca.time, std::min<Eigen::Index>(d->pca.time.cols(), d->pca.rank), basis.get()))
      d->own_subspace = std::move(basis);
  }
  PartCandidate c{np, &d->pca, &d->bases, kmax, EstimateBits(d->mean) + (own_alignment ? EstimateBits(d->alignment) : 0),
                  d->amplification};
  // Noise of the maps and mean at equal slope: one noise_step^2 / 12 per value.
  const double map_values = own_alignment ? double(d->alignment.runs) * m : 0;
  if (noise_step > 0) {
    c.fixed_distortion = (3.0 * np + map_values) * noise_step * noise_step / 12;
    c.fixed_values = 3.0 * np + map_values;
    c.fixed_step = noise_step;
  }
  return c;
}

// Parts of one decomposition with their PCAs under one global alignment
// (none or affine), and the allocation that ranks it.
struct Layout {
  Segmentation seg;
  std::string description;  // how the decomposition was made, for the file's metadata
  bool aligned = false;  // global affine maps
  GlobalFrames frames;
  std::vector<PartData> parts;
  std::vector<PartCandidate> candidates;
  Allocation alloc;
  double bits = INFINITY;  // estimated: allocation, global maps, part table
  double bits_unmapped = INFINITY;  // `bits` before the per-part map trial (TryOwnMaps)
};

// Bits of the part table, estimated: an id and a weight per membership,
// the ids of each part ascending (about two bits once delta-coded), a
// shared vertex's id and weight about sixteen.
double PartTableBits(const std::vector<PartData>& parts, uint32_t n) {
  double memberships = 0;
  for (const PartData& d : parts) memberships += double(d.membership.vertices.size());
  return 2.0 * n + 16.0 * std::max(0.0, memberships - n) + 72.0 * double(parts.size());
}

double LayoutBits(const Layout& l, const QuantizedArray& global_maps, uint32_t vertex_count) {
  return l.alloc.bits + (l.aligned ? EstimateBits(global_maps) : 0) + PartTableBits(l.parts, vertex_count);
}

Layout BuildLayout(const Animation& a, const MeshGraph& graph, Segmentation seg, bool aligned,
                   const GlobalFrames& frames, const EncodeOptions& o, double budget) {
  Layout l;
  l.seg = std::move(seg);
  l.aligned = aligned;
  l.frames = frames;
  std::vector<PartMembership> memberships = BuildMemberships(graph, l.seg.part_of_group, l.seg.part_count, o.overlap);
  l.parts.resize(l.seg.part_count);
  l.candidates.resize(l.seg.part_count);
  const bool own_similarity = o.align == Alignment::kSimilarity;
  // Parts are independent; layouts scored side by side nest this loop (a
  // few more threads than cores for a moment, the same bytes).
  ParallelFor(l.seg.part_count, o.threads, [&](size_t p) {
    l.parts[p].membership = std::move(memberships[p]);
    l.candidates[p] = BuildPart(a, *frames.prepared, frames.subspace.get(), own_similarity, own_similarity, budget, 0,
                                o.part_pca_subspace, &l.parts[p]);
    // The frames are not needed again until EncodeLayout requantizes,
    // which rebuilds them: a scored layout keeps only its PCAs and bases.
    l.parts[p].y = Eigen::MatrixXd();
  });
  l.alloc = AllocateComponents(l.candidates, a.frame_count, kAim * budget * (1 - kAlignShare - kMeanShare), o.threads);
  l.bits = LayoutBits(l, frames.prepared->alignment, a.vertex_count);
  l.bits_unmapped = l.bits;
  return l;
}

// Whether parts may trade the global maps (or none) for their own.
bool MayTryOwnMaps(const Animation& a, const EncodeOptions& o) {
  return a.frame_count > 1 && o.part_alignment && o.align != Alignment::kSimilarity && o.align != Alignment::kNone;
}

// One part's own maps of one kind (affine or similarity), made in two
// steps: the maps and mean alone (cheap) give a bound, the bits any k pays;
// the PCA (a part's full PCA, the dear step) is made only for a build that
// could beat the rate the part has, i.e. whose bound is below it. The
// bound is exact, so the map trial picks what it would with every build.
struct OwnBuild {
  bool bounded = false, singular = false, built = false;
  // The width of the sketched time subspace the PCA is solved in (0: the
  // full PCA), fixed at the first build so that a rebuild is the same.
  Eigen::Index sketch_width = 0;
  double fixed_bits = INFINITY;  // mean and maps, once bounded
  PartData part;                 // once built; frames dropped (EncodeLayout rebuilds them)
  PartCandidate candidate;       // pca and bases: set them to part's where it is read

  // PCAs made, for the progress report: in full and in a sketch.
  struct Work {
    std::atomic<int> full{0}, sketched{0};
  };

  // Bounds the build, and builds it where the bound is below `beat` (or
  // `beat` is infinite). Returns whether it is built.
  bool MakeIfBelow(const Animation& a, const EncodeOptions& o, const Prepared& global, const PartMembership& membership,
                   bool similarity, double budget, double beat, Work* work) {
    if (built || singular || (bounded && !(fixed_bits < beat))) return built;
    PartData d;
    d.membership = membership;
    try {
      // At budget shares (noise step 0) the candidate's maps and mean are a
      // fixed cost (fixed_step 0), which is what makes fixed_bits a bound on
      // its allocation's bits: every component adds at least one bit.
      fixed_bits = PrepareOwnFrames(a, similarity, budget, 0, &d);
    } catch (const Error&) {
      singular = true;  // maps of this part are singular once quantized: it keeps what it has
      return false;
    }
    bounded = true;
    if (!(fixed_bits < beat)) return false;  // no k can beat what the part has: no PCA
    candidate = BuildPart(a, global, nullptr, true, similarity, budget, 0, o.part_pca_subspace, &d,
                          /*frames_ready=*/true, sketch_width);
    ++(d.sketched ? work->sketched : work->full);
    d.y = Eigen::MatrixXd();
    part = std::move(d);
    candidate.pca = nullptr;  // they pointed into `d`; set where read
    candidate.bases = nullptr;
    built = true;
    return true;
  }
};

// The map trial's PCAs are solved in a sketched time subspace
// (SketchedTimeSubspace) a few times wider than the part's k under the
// global maps: at 400 frames a twentieth of a full PCA's time, and what the
// sketch misses is counted as error. A part whose allocation through the
// sketch takes more than half of it is built in full. One that misses its
// share of the error with less is not: its next components are below the
// quantization noise, which a full PCA's are too (11 of 11 such parts of
// chickenCrossing at 0.5 % missed in full as well).
constexpr Eigen::Index kSketchMinWidth = 16;
Eigen::Index SketchWidth(int k, uint32_t frames) {
  return std::min<Eigen::Index>(frames / 2, std::max<Eigen::Index>(kSketchMinWidth, 2 * Eigen::Index(k) + 8));
}
bool SketchHolds(const Allocation& a, Eigen::Index width) { return 2 * Eigen::Index(a.k[0]) <= width; }

// The per-part map trial: a part's own maps can make a rigid part nearly
// static; they are kept where the estimated rate, maps included, beats
// what the part has now (the global maps, or none). Updates the layout's
// parts, candidates, allocation and estimate. `global_frames` are the
// layout's (only their maps' cost is read). Only a winner's PCA is kept
// past its part's trial.
void TryOwnMaps(const Animation& a, const EncodeOptions& o, double budget,
                const std::shared_ptr<const Prepared>& global_frames, Layout* layout) {
  const uint32_t m = a.frame_count;
  const Segmentation& seg = layout->seg;
  const bool aligned = layout->aligned;
  std::vector<PartData>& parts = layout->parts;
  std::vector<PartCandidate>& candidates = layout->candidates;
  Allocation& alloc = layout->alloc;
  int switched = 0;
  // The global maps are paid once by the parts that use them: each such
  // part is charged its share, so the last users of the global maps see
  // their whole cost. Passes repeat while parts switch.
  const double global_bits = aligned ? EstimateBits(global_frames->alignment) : 0;
  // A part's own-map estimates do not depend on the pass (only its share
  // of the global maps' cost, and so the rate to beat, does): each is made
  // once and kept. A part's builds live here between passes with their PCA
  // dropped, and a winner of a later pass is built again (the same
  // deterministic build).
  struct OwnTrial {
    bool evaluated[2] = {false, false};  // affine, similarity
    bool usable[2] = {false, false};
    double bits[2] = {0, 0};
    OwnBuild build[2];
  };
  std::vector<OwnTrial> tried(seg.part_count);
  OwnBuild::Work work;
  for (int pass = 0; pass < 4; ++pass) {
    int users = 0;
    for (const PartData& d : parts) users += d.own_alignment ? 0 : 1;
    if (users == 0) break;
    std::vector<uint32_t> todo;
    for (uint32_t p = 0; p < seg.part_count; ++p)
      if (!parts[p].own_alignment) todo.push_back(p);
    // Each part's trial is independent of the others'.
    std::vector<PartData> winner(todo.size());
    std::vector<PartCandidate> winner_candidate(todo.size());
    std::vector<char> take(todo.size(), 0);
    ParallelFor(todo.size(), o.threads, [&](size_t t) {
      const uint32_t p = todo[t];
      const int k = alloc.k[p];
      const double np = double(parts[p].membership.vertices.size());
      const double noise = double(k) * (3.0 * np + m) * alloc.delta * alloc.delta / 12;
      const double given = (parts[p].pca.Residual(k) + noise) * parts[p].amplification;
      double best_bits = AllocateAtStep({candidates[p]}, m, given, alloc.delta).bits + global_bits / users;
      OwnTrial& trial = tried[p];
      int pick = -1;
      // Own maps, similarity (7 values a frame) first: its estimate then
      // bounds the affine one (12), which a rigid part does not need.
      for (int v : {1, 0}) {
        OwnBuild& b = trial.build[v];
        if (!trial.evaluated[v]) {
          const double beat = o.prune_map_trial ? best_bits : INFINITY;
          if (!b.bounded && o.sketch_map_trial) b.sketch_width = SketchWidth(k, m);
          if (b.MakeIfBelow(a, o, *global_frames, parts[p].membership, v == 1, budget, beat, &work)) {
            PartCandidate c = b.candidate;
            c.pca = &b.part.pca;
            c.bases = &b.part.bases;
            Allocation theirs = AllocateAtStep({c}, m, given, alloc.delta);
            if (b.part.sketched && !SketchHolds(theirs, b.sketch_width)) {
              // The part needs more of its subspace than a sketch gives
              // accurately: the full PCA, from now on.
              b = OwnBuild();
              b.MakeIfBelow(a, o, *global_frames, parts[p].membership, v == 1, budget, INFINITY, &work);
              c = b.candidate;
              c.pca = &b.part.pca;
              c.bases = &b.part.bases;
              theirs = AllocateAtStep({c}, m, given, alloc.delta);
            }
            trial.evaluated[v] = true;
            trial.usable[v] = theirs.feasible;
            trial.bits[v] = theirs.bits;
          } else if (b.singular) {
            trial.evaluated[v] = true;  // never usable
          }  // else its bound is above the rate to beat: not evaluated (a later pass may beat higher)
        }
        if (trial.evaluated[v] && trial.usable[v] && trial.bits[v] < best_bits) {
          best_bits = trial.bits[v];
          pick = v;
        }
      }
      if (pick >= 0) {
        OwnBuild& b = trial.build[pick];
        if (b.MakeIfBelow(a, o, *global_frames, parts[p].membership, pick == 1, budget, INFINITY, &work)) {
          winner[t] = std::move(b.part);
          winner_candidate[t] = b.candidate;
          take[t] = 1;
        }
      }
      for (OwnBuild& b : trial.build) {  // only the winner's PCA is held past its trial
        b.part = PartData();
        b.built = false;  // a later pass's winner is built again
      }
    });
    int switched_now = 0;
    for (size_t t = 0; t < todo.size(); ++t) {
      if (!take[t]) continue;
      const uint32_t p = todo[t];
      parts[p] = std::move(winner[t]);
      candidates[p] = winner_candidate[t];
      candidates[p].pca = &parts[p].pca;
      candidates[p].bases = &parts[p].bases;
      ++switched_now;
    }
    switched += switched_now;
    if (switched_now == 0) break;
  }
  if (switched) {
    alloc = AllocateComponents(candidates, m, kAim * budget * (1 - kAlignShare - kMeanShare), o.threads);
    layout->bits = LayoutBits(*layout, global_frames->alignment, a.vertex_count);
  }
  if (o.progress)
    o.progress("per-part maps of " + std::to_string(seg.part_count) + " parts: " +
               std::to_string(work.full + work.sketched) + " PCAs, " + std::to_string(work.sketched) +
               " in a sketched subspace; " + std::to_string(switched) + " parts switched");
}

// The decompositions tried: the thresholds as given, and (when adaptive)
// grow thresholds at quantiles of each subset's own similarities with a
// smaller fragment size, which split connected meshes whose similarities
// all exceed a fixed threshold (spec/decomposition.md, "Choices by rate").
std::vector<MotionOptions> SegmentationSettings(const MotionOptions& given) {
  std::vector<MotionOptions> settings = {given};
  if (!given.adaptive) return settings;
  for (double q : {0.3, 0.5}) {
    MotionOptions s = given;
    s.grow_quantile = q;
    s.min_part_fraction = std::min(given.min_part_fraction, 0.02);
    settings.push_back(s);
  }
  return settings;
}

// Where an encode of a layout ended: each part's maps and the budget and
// step its smallest file was made at. Eq. 6 smoothing keeps the parts and
// moves a few border vertices between them, so the smoothed layout's
// encode starts from here instead of repeating the per-part map trial and
// the search for the step (each round of which redoes every part's PCA).
struct LayoutStart {
  std::vector<char> own_alignment, similarity;  // per part
  std::vector<std::shared_ptr<const TimeSubspace>> own_subspace;  // per part, null for most
  double pca_budget = 0, noise_step = 0;
};

// `start`, when given and of the layout's part count, replaces the map
// trial and the first step; `ended`, when given, receives this encode's.
EncodeResult EncodeLayout(const Animation& a, const EncodeOptions& o, const MeshGraph& graph, Layout layout,
                          double budget, const LayoutStart* start = nullptr, LayoutStart* ended = nullptr);

}  // namespace

EncodeResult EncodeMotion(const Animation& a, const EncodeOptions& o) {
  Validate(a);
  const double budget = BudgetFor(a, o.target_error).budget;
  auto say = [&](const std::string& s) { if (o.progress) o.progress(s); };
  const uint32_t m = a.frame_count;

  say("analysing motion");
  const MeshGraph graph = BuildWeldedGraph(a);
  const std::vector<MotionOptions> settings = SegmentationSettings(o.motion);
  std::vector<Segmentation> segs(settings.size());
  auto describe = [&](const MotionOptions& s) {
    char text[160];
    if (s.grow_quantile > 0)
      std::snprintf(text, sizeof text, "region growing, threshold at the %g quantile of similarity, fragments under %g",
                    s.grow_quantile, s.min_part_fraction);
    else
      std::snprintf(text, sizeof text, "region growing, threshold %g, fragments under %g", s.grow_threshold,
                    s.min_part_fraction);
    return std::string(text) + (o.passes >= 3 ? ", three passes" : ", two passes");
  };
  AnalysisCache analyses;  // the settings differ in growing only
  ParallelFor(settings.size(), o.threads,
              [&](size_t i) { segs[i] = Segment(a, graph, settings[i], o.passes, &analyses); });
  // Settings that give the same decomposition are scored once.
  std::vector<size_t> distinct;
  for (size_t i = 0; i < segs.size(); ++i) {
    bool seen = segs[i].part_count <= 1;
    for (size_t j : distinct) seen |= segs[j].part_of_group == segs[i].part_of_group;
    if (!seen) distinct.push_back(i);
  }
  if (distinct.empty()) {
    say("one part: single-pass PCA");
    return EncodePca(a, o);
  }
  // The global alignment is chosen on the first decomposition, then every
  // decomposition is scored under it.
  const bool may_align = m > 1 && o.align != Alignment::kNone && o.align != Alignment::kSimilarity;
  std::vector<bool> globals;
  if (!may_align) globals = {false};
  else if (o.align == Alignment::kAffine) globals = {true};
  else globals = {false, true};
  say("scoring " + std::to_string(distinct.size()) + " decompositions");
  ReturnFreedMemory();  // the analyses' part-sized leftovers, before the global frames
  std::vector<Layout> first(globals.size());
  std::vector<GlobalFrames> frames(globals.size());
  auto score = [&](size_t i) {
    try {
      frames[i] = MakeGlobalFrames(a, globals[i], budget, o);
      first[i] = BuildLayout(a, graph, segs[distinct[0]], globals[i], frames[i], o, budget);
    } catch (const Error&) {
      if (!globals[i] || globals.size() == 1) throw;  // affine maps singular once quantized: not a candidate
    }
  };
  // Large frames: one alignment after the other, the unaligned frames let
  // go (maps, mean and subspace basis kept) while the affine ones are made,
  // and made again if they win (the same values): the two copies side by
  // side were the motion side's peak, 425 MB each on the large-character
  // stand-in's windows.
  const bool one_at_a_time = globals.size() == 2 && OneCopyAtATime(a, o);
  if (one_at_a_time) {
    score(0);
    first[0].frames = frames[0] = WithoutFrames(frames[0]);
    score(1);
  } else {
    ParallelFor(globals.size(), o.threads, score);
  }
  const size_t g = globals.size() == 2 && !(first[1].bits >= first[0].bits) ? 1 : 0;
  if (one_at_a_time && g == 0) {
    first[1] = Layout();
    frames[1] = GlobalFrames();
    first[0].frames = frames[0] = WithFramesAgain(a, budget, o, frames[0]);
  }
  const bool aligned = globals[g];
  std::vector<Layout> layouts(distinct.size());
  layouts[0] = std::move(first[g]);
  layouts[0].description = describe(settings[distinct[0]]);
  first.clear();  // the other alignment's layout and frames are done with
  if (frames.size() == 2) frames[1 - g] = GlobalFrames();
  ParallelFor(distinct.size() - 1, o.threads,
              [&](size_t i) {
                try {
                  layouts[i + 1] = BuildLayout(a, graph, segs[distinct[i + 1]], aligned, frames[g], o, budget);
                } catch (const Error&) {
                  return;  // maps singular once quantized: not a candidate (bits stay infinite)
                }
                layouts[i + 1].description = describe(settings[distinct[i + 1]]);
              });
  auto cheapest = [&layouts] {
    size_t best = 0;
    for (size_t i = 1; i < layouts.size(); ++i)
      if (layouts[i].bits < layouts[best].bits) best = i;
    return best;
  };
  size_t chosen = cheapest();
  // Per-part maps can reorder the layouts: many parts look dear while they
  // all share the global maps (or none), and cheap once rigid pieces carry
  // their own (chickenCrossing at 0.1 %: its 24-part layout ranks second
  // of three without maps and makes a file 13 % smaller than the first's).
  // The chosen layout's map trial runs here; where it cut the estimate by
  // more than kMapsReorder and the frames are small (each build is a part's
  // full PCA), every other layout gets its trial too and the layouts are
  // ranked again.
  if (MayTryOwnMaps(a, o) && std::isfinite(layouts[chosen].bits)) {
    const bool small = SmallFrames(a.vertex_count, m);
    if (!small)  // only the chosen layout is tried: the others' memory goes first
      for (size_t i = 0; i < layouts.size(); ++i)
        if (i != chosen) layouts[i] = Layout();
    say("trying per-part maps");
    TryOwnMaps(a, o, budget, frames[g].prepared, &layouts[chosen]);
    if (small && layouts.size() > 1 && layouts[chosen].bits < kMapsReorder * layouts[chosen].bits_unmapped) {
      say("trying per-part maps on " + std::to_string(layouts.size() - 1) + " more decompositions");
      for (size_t i = 0; i < layouts.size(); ++i)
        if (i != chosen && std::isfinite(layouts[i].bits))
          TryOwnMaps(a, o, budget, frames[g].prepared, &layouts[i]);
      for (size_t i = 0; i < layouts.size(); ++i)
        if (std::isfinite(layouts[i].bits))
          say("decomposition " + std::to_string(i + 1) + ": " + std::to_string(layouts[i].seg.part_count) +
              " parts, estimated " + std::to_string(int64_t(layouts[i].bits / 8)) + " bytes");
      chosen = cheapest();
    }
  }
  for (size_t i = 0; i < layouts.size(); ++i)
    if (i != chosen) layouts[i] = Layout();
  // Eq. 6 boundary smoothing, when asked for: the smoothed decomposition is
  // scored, encoded when its estimate is close, and kept only
  // where its file is smaller (estimates rank, files decide).
  Layout smoothed_layout;
  if (o.smooth_boundaries && layouts[chosen].alloc.feasible) {
    Segmentation smoothed = layouts[chosen].seg;
    SmoothBoundaries(a, graph, &smoothed);
    if (smoothed.part_of_group != layouts[chosen].seg.part_of_group) {
      say("scoring the decomposition with smoothed borders");
      try {
        smoothed_layout = BuildLayout(a, graph, std::move(smoothed), aligned, frames[g], o, budget);
        smoothed_layout.description = layouts[chosen].description + ", borders smoothed (Eq. 6)";
      } catch (const Error&) {
        smoothed_layout = Layout();  // maps singular once quantized: not a candidate
      }
    }
  }
  // Parts cannot reach the target when their components run out (noise:
  // every part needs more than it may have): single-pass PCA can.
  if (!layouts[chosen].alloc.feasible) {
    say("parts cannot reach the target: single-pass PCA");
    return EncodePca(a, o);
  }
  // The global frames (3N x M) are let go here so that each encode below
  // holds at most one copy: a layout that lost them rebuilds them (the same
  // values: they are a function of the input).
  frames.clear();
  smoothed_layout.frames.prepared.reset();
  if (smoothed_layout.frames.subspace)  // the projection too: its requantization projects again
    smoothed_layout.frames.subspace = BasisOnly(*smoothed_layout.frames.subspace);
  try {
    // Within 5 % by estimate the smoothed file is made and compared.
    // (Both without part maps: the smoothed layout takes the chosen one's.)
    const bool confirm =
        smoothed_layout.alloc.feasible && smoothed_layout.bits <= 1.05 * layouts[chosen].bits_unmapped;
    LayoutStart ended;
    EncodeResult r = EncodeLayout(a, o, graph, std::move(layouts[chosen]), budget, nullptr, &ended);
    if (confirm) {
      try {
        EncodeResult s = EncodeLayout(a, o, graph, std::move(smoothed_layout), budget, &ended);
        if (BetterResult(s, r)) r = std::move(s);
      } catch (const Error&) {
        // its maps turned singular when requantized: the unsmoothed file stands
      }
    }
    return r;
  } catch (const Error&) {
    // A part's maps turned singular when requantized finer: the
    // single-pass file has no part maps to lose.
    say("part maps singular once quantized: single-pass PCA");
    return EncodePca(a, o);
  }
}

EncodeResult EncodeSinglePartWithMaps(const Animation& a, const EncodeOptions& o) {
  Validate(a);
  const double budget = BudgetFor(a, o.target_error).budget;
  const uint32_t m = a.frame_count;
  const MeshGraph graph = BuildWeldedGraph(a);
  Segmentation one;
  one.part_count = 1;
  one.part_of_group.assign(graph.group_count(), 0);
  EncodeOptions single = o;
  single.align = m > 1 ? Alignment::kSimilarity : Alignment::kNone;
  GlobalFrames frames;  // the part's own maps replace these
  frames.prepared = std::make_shared<Prepared>(Prepare(a, false, budget, /*remove_mean=*/false, 0, false, o.threads));
  Layout layout = BuildLayout(a, graph, std::move(one), false, frames, single, budget);
  layout.description = "one part with its own similarity maps";
  return EncodeLayout(a, single, graph, std::move(layout), budget);
}

namespace {

EncodeResult EncodeLayout(const Animation& a, const EncodeOptions& o, const MeshGraph& graph, Layout layout,
                          double budget, const LayoutStart* start, LayoutStart* ended) {
  auto say = [&](const std::string& s) { if (o.progress) o.progress(s); };
  const uint32_t n = a.vertex_count, m = a.frame_count;
  const Segmentation& seg = layout.seg;
  const bool aligned = layout.aligned;
  if (start && (start->own_alignment.size() != seg.part_count || start->similarity.size() != seg.part_count ||
                start->own_subspace.size() != seg.part_count))
    start = nullptr;
  // Replaced, not modified, when maps are requantized: other layouts share it.
  // Only the map trial reads these frames: with a start, the first
  // requantization makes them.
  if (!layout.frames.prepared && !start)
    layout.frames.prepared =
        std::make_shared<Prepared>(Prepare(a, aligned, budget, /*remove_mean=*/false, 0, false, o.threads));
  std::shared_ptr<const Prepared> global_frames = layout.frames.prepared;
  std::shared_ptr<const TimeSubspace> subspace = layout.frames.subspace;
  std::vector<PartData>& parts = layout.parts;
  std::vector<PartCandidate>& candidates = layout.candidates;
  Allocation& alloc = layout.alloc;
  say("coding connectivity (" + std::to_string(a.triangle_count()) + " triangles)");
  TopologyChoice topology = EncodeTopology(a.triangles, n);
  say(std::to_string(seg.part_count) + " parts: PCA per part");
  double pca_budget = kAim * budget * (1 - kAlignShare - kMeanShare);

  // Each part's maps: those of the layout `start` ended with, or those the
  // map trial chose (EncodeMotion runs it, TryOwnMaps, to rank the layouts).
  if (start) {
    for (uint32_t p = 0; p < seg.part_count; ++p) {
      parts[p].own_alignment = start->own_alignment[p] != 0;
      parts[p].similarity = start->similarity[p] != 0;
      // A subspace of the other layout's part only where this one has none
      // (under --align similarity it solved its own in BuildLayout).
      if (!parts[p].own_subspace) parts[p].own_subspace = start->own_subspace[p];
    }
  }

  // Now that the bases' step is known, maps and means are quantized again
  // by the equal-slope rule instead of fixed shares: a rigid part (k = 0)
  // spends its error on its maps rather than on nothing.
  double noise_step = 0;
  int requantized = 0;
  // Each part keeps its own frames (PartData::y) for fitting coefficients.
  // The global frames, as large, are held only while the parts without
  // their own maps are cut from them, and rebuilt from the input when
  // needed again; parts with their own maps are rebuilt from the input
  // after that, so that at most the global frames and one set of part
  // frames exist at a time.
  auto requantize = [&](double step) {
    say("requantizing maps and means");
    noise_step = step;
    ++requantized;
    for (PartData& d : parts) d.y = Eigen::MatrixXd();  // every part is rebuilt below
    layout.frames.prepared.reset();
    layout.frames.subspace.reset();
    if (!aligned && (!global_frames || global_frames->y.size() == 0))
      global_frames = std::make_shared<Prepared>(Prepare(a, false, budget, false, 0, false, o.threads));
    if (aligned) {
      global_frames.reset();  // before the new frames exist: one copy at a time
      global_frames = std::make_shared<Prepared>(Prepare(a, aligned, budget, false, noise_step, false, o.threads));
    }
    // The same subspace, the frames projected onto it: again when the maps
    // changed them, and when the last requantization let the projection go.
    if (subspace && (aligned || subspace->z.size() == 0)) {
      std::shared_ptr<TimeSubspace> projected = BasisOnly(*subspace);
      subspace.reset();  // the old projection, before the new one exists
      projected->z = global_frames->y * projected->v;
      subspace = std::move(projected);
    }
    std::vector<size_t> cut, own;
    for (size_t p = 0; p < parts.size(); ++p) (parts[p].own_alignment ? own : cut).push_back(p);
    auto build = [&](const std::vector<size_t>& which) {
      ParallelFor(which.size(), o.threads, [&](size_t i) {
        const size_t p = which[i];
        candidates[p] = BuildPart(a, *global_frames, subspace.get(), parts[p].own_alignment, parts[p].similarity,
                                  budget, noise_step, o.part_pca_subspace, &parts[p]);
      });
    };
    build(cut);
    auto maps_only = std::make_shared<Prepared>();
    maps_only->alignment = global_frames->alignment;
    maps_only->mean = global_frames->mean;
    maps_only->amplification = global_frames->amplification;
    global_frames = std::move(maps_only);
    if (subspace) subspace = BasisOnly(*subspace);  // the projection served the parts just built
    build(own);  // from the input alone: own maps use neither global frames nor the subspace
  };
  requantize(start ? start->noise_step : alloc.delta);
  pca_budget = start ? start->pca_budget : kAim * budget - (aligned ? double(m) * noise_step * noise_step : 0);
  alloc = AllocateComponents(candidates, m, pca_budget, o.threads);

  bool any_global = false;
  for (const PartData& d : parts) any_global |= !d.own_alignment;

  StreamContents contents;
  contents.vertex_count = n;
  contents.frame_count = m;
  contents.triangle_count = uint32_t(a.triangle_count());
  contents.fps = float(a.fps);
  contents.aligned = aligned && any_global;
  contents.topology = topology.payload;
  contents.alignment = global_frames->alignment;
  contents.multipart = true;
  contents.zstd_level = std::min(o.zstd_level, 3);
  contents.mesh_prediction = o.mesh_prediction;
  contents.rans = o.rans_coding;
  contents.triangles = &a.triangles;
  contents.parts.resize(seg.part_count);
  for (uint32_t p = 0; p < seg.part_count; ++p) {
    contents.parts[p].vertices = parts[p].membership.vertices;
    contents.parts[p].weights = parts[p].membership.weights;
    contents.parts[p].own_alignment = parts[p].own_alignment;
    contents.parts[p].similarity = parts[p].similarity;
  }
  contents.metadata = EncoderMetadata(o.source_name, o.target_error);
  contents.metadata.push_back({"decomposition", layout.description});
  int own_similarity = 0, own_affine = 0;
  for (const PartData& d : parts) {
    own_similarity += d.own_alignment && d.similarity ? 1 : 0;
    own_affine += d.own_alignment && !d.similarity ? 1 : 0;
  }
  contents.metadata.push_back({"alignment", std::string(contents.aligned ? "affine" : "none") + " for the mesh; of " +
                                                std::to_string(parts.size()) + " parts, " +
                                                std::to_string(own_similarity) + " with their own similarity maps, " +
                                                std::to_string(own_affine) + " with their own affine maps"});

  EncodeResult best, last;
  StreamContents best_contents;
  double delta = alloc.delta;
  LayoutStart reached;
  double attempt_budget = pca_budget;  // the budget the latest attempt was allocated with
  for (PartData& d : parts) {
    reached.own_alignment.push_back(d.own_alignment ? 1 : 0);
    reached.similarity.push_back(d.similarity ? 1 : 0);
    reached.own_subspace.push_back(d.own_subspace);
  }
  LandingRule landing(SmallFrames(a.vertex_count, a.frame_count));
  for (int attempt = 1; attempt <= kMaxAttempts + kConvergenceAttempts; ++attempt) {
    attempt_budget = pca_budget;
    say("quantizing " + std::to_string(seg.part_count) + " parts (attempt " + std::to_string(attempt) + ")");
    uint32_t total_k = 0;
    contents.alignment = global_frames->alignment;
    for (uint32_t p = 0; p < seg.part_count; ++p) {
      contents.parts[p].mean = parts[p].mean;
      contents.parts[p].alignment = parts[p].alignment;
      const int k = alloc.k[p];
      Eigen::MatrixXd uq;
      contents.parts[p].component_count = uint32_t(k);
      contents.parts[p].bases = QuantizeBases(parts[p].bases.leftCols(k), parts[p].pca, k, delta, &uq);
      contents.parts[p].coefficients = QuantizeCoefficients(FitCoefficients(uq, parts[p].y), delta);
      total_k += uint32_t(k);
    }
    last = EncodeResult();
    last.method = Method::kMotion;
    last.bytes = WriteStream(contents);
    last.components = total_k;
    last.aligned = contents.aligned;
    for (const PartData& d : parts) last.aligned |= d.own_alignment;
    last.attempts = attempt;
    last.topology_bytes = topology.payload.size();
    last.topology_coder = topology.coder;
    const Animation decoded = SelfCheck(a, o.target_error, &last);
    if (last.target_met && (best.bytes.empty() || last.bytes.size() < best.bytes.size())) {
      best = last;
      best_contents = contents;
      best.parts = ReportParts(a, decoded, parts, alloc.k);
      reached.pca_budget = attempt_budget;
      reached.noise_step = noise_step;
    }
    // The budget model below always aims at the target.
    if (landing.Stop(last, o.target_error, /*can_aim_closer=*/true)) break;
    if (attempt >= kMaxAttempts && !best.bytes.empty()) break;  // the smallest file that met stands
    if (attempt >= kMaxAttempts) {
      // Convergence (no file has met the target in kMaxAttempts rounds):
      // every part keeps all the components it may have (up to
      // kMaxPartComponents), maps and means go finer with the step, and the
      // step halves each round.
      delta *= 0.5;
      if (attempt % 3 == 0) {
        try {
          // Redoes the PCAs in full (kmax may change): no earlier subspace
          // bounds what a finer file may need.
          for (PartData& d : parts) d.own_subspace.reset();
          requantize(delta);
        } catch (const Error&) {
          break;  // finer maps turn singular: nothing finer to try
        }
      }
      for (uint32_t p = 0; p < seg.part_count; ++p) alloc.k[p] = candidates[p].kmax;
      continue;
    }
    // Truncation and quantization noise were both planned against the
    // allocation budget, so the error scales with it: rescale and re-allocate.
    const double ratio = o.target_error / std::max(last.error.kg_percent, 1e-12);
    pca_budget *= std::clamp(kAim * ratio * ratio, 0.25, 4.0);
    alloc = AllocateComponents(candidates, m, pca_budget, o.threads);
    // Maps and means follow the bases' step when it has moved far (they
    // carry all the error of rigid parts); each rebuild redoes the PCAs.
    if (requantized < kMaxRequantizations && std::abs(alloc.delta / noise_step - 1) > 0.3) {
      requantize(alloc.delta);
      // After the last requantization the maps and means stay where they
      // are: the allocation prices them as fixed from then on.
      if (requantized == kMaxRequantizations)
        for (PartCandidate& c : candidates) c.fixed_step = 0;
      alloc = AllocateComponents(candidates, m, pca_budget, o.threads);
    }
    delta = alloc.delta;
  }
  if (best.bytes.empty()) {
    best = last;
    best_contents = contents;
    reached.pca_budget = attempt_budget;
    reached.noise_step = noise_step;
  }
  if (ended) *ended = std::move(reached);
  best.attempts = last.attempts;
  std::string errors;
  char text[32];
  for (const auto& part : best.parts) {
    std::snprintf(text, sizeof text, "%s%.4f", errors.empty() ? "" : ",", part.kg_percent);
    errors += text;
  }
  if (!errors.empty()) best_contents.metadata.push_back({"part_kg_percent", errors});
  say("compressing at zstd level " + std::to_string(o.zstd_level));
  best_contents.zstd_level = o.zstd_level;
  best.bytes = WriteStream(best_contents);
  return best;
}

}  // namespace

EncodeResult Encode(const Animation& a, const EncodeOptions& o) {
  // Long sequences in time windows, each through this function again. A
  // one-vertex mesh is not windowed (its KG falls back to a spread that
  // does not add over windows).
  if (const uint32_t window = enc::ChooseWindow(a.frame_count, o.window); window && a.vertex_count > 1) {
    Validate(a);
    auto slice = [&a](uint32_t first, uint32_t count) { return SliceFrames(a, first, count); };
    EncodeResult r = enc::EncodeWindows(a.frame_count, slice, o, window);
    // In memory the whole decoded file is measured too: what a decoder gets.
    r.error = MeasureError(a, DecodeAnimation(r.bytes, "windowed file").positions.data());
    r.target_met = r.target_met && r.error.kg_percent <= o.target_error;
    return r;
  }
  // A fixed K is a single-pass notion: parts choose their own k.
  if (o.method == Method::kPca || o.bases > 0) return EncodePca(a, o);
  // Where the decomposition does not pay, the single-pass file is kept; the
  // two encoders are independent and run side by side.
  EncodeResult results[2];
  // Large frames (OneCopyAtATime; 425 MB a copy on the large-character
  // stand-in's windows): one side after the other, each with every core.
  // Side by side, each side's peak (a copy of the frames and a decoded
  // check) met the other's at random: 1.40 to 1.57 GB on the stand-in
  // against issue 12's 1.5 GB.
  if (o.threads == 1 || OneCopyAtATime(a, o)) {
    results[0] = EncodeMotion(a, o);
    if (results[0].method == Method::kPca) return results[0];  // one part: already single-pass
    results[1] = EncodePca(a, o);
  } else {
    // Both sides keep the thread count: single pass finishes first and the
    // motion side then needs every core (while both are busy, each side's
    // loops may nest a per-frame or per-step loop inside a per-candidate
    // one, so several times `threads` run for a while). Progress messages
    // are serialized.
    EncodeOptions side = o;
    const int threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    side.threads = threads;
    std::mutex said;
    if (o.progress)
      side.progress = [&](const std::string& s) {
        std::lock_guard<std::mutex> lock(said);
        o.progress(s);
      };
    ParallelFor(2, threads, [&](size_t i) { results[i] = i == 0 ? EncodeMotion(a, side) : EncodePca(a, side); });
  }
  return enc::BetterResult(results[0], results[1]) ? results[0] : results[1];
}

}  // namespace mpca
