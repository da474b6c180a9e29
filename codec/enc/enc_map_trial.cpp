#include "codec/enc/enc_map_trial.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "codec/enc/enc_parallel.h"

namespace mpca::enc {
namespace {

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

  // PCAs made, for the progress report: in full and in a sketch, and the
  // sketches thrown away for a full PCA (SketchHolds).
  struct Work {
    std::atomic<int> full{0}, sketched{0}, redone{0};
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

}  // namespace

bool MayTryOwnMaps(const Animation& a, const EncodeOptions& o) {
  return a.frame_count > 1 && o.part_alignment && o.align != Alignment::kSimilarity && o.align != Alignment::kNone;
}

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
              ++work.redone;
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
    alloc = AllocateComponents(candidates, m, kPartsAim * budget * (1 - kAlignShare - kMeanShare), o.threads);
    layout->bits = LayoutBits(*layout, global_frames->alignment, a.vertex_count);
  }
  if (o.progress)
    o.progress("per-part maps of " + std::to_string(seg.part_count) + " parts: " +
               std::to_string(work.full + work.sketched) + " PCAs, " + std::to_string(work.sketched) +
               " in a sketched subspace (" + std::to_string(work.redone) + " of them solved again in full); " +
               std::to_string(switched) + " parts switched");
}

}  // namespace mpca::enc
