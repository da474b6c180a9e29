// Per-part PCA encoder (the seed paper's second and third passes): the
// mesh is decomposed by motion, border vertices are shared between parts
// and blended by the decoder, and the parts' component counts are chosen
// jointly for the least rate at the target error. This file chooses among
// decompositions and between parts and single pass; a layout's parts are
// built in enc_layout.cpp, given their own maps in enc_map_trial.cpp and
// refined in enc_layout_encode.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "codec/enc/decode_animation.h"
#include "codec/enc/enc_boundary.h"
#include "codec/enc/enc_clip_grams.h"
#include "codec/enc/enc_layout.h"
#include "codec/enc/enc_layout_encode.h"
#include "codec/enc/enc_map_trial.h"
#include "codec/enc/enc_memory.h"
#include "codec/enc/enc_parallel.h"
#include "codec/enc/enc_segment.h"
#include "codec/enc/enc_target.h"
#include "codec/enc/encoder.h"
#include "codec/enc/enc_windows.h"

namespace mpca {
namespace {

using namespace enc;

// Layout ranking with per-part maps (EncodeMotion): the map trial of every
// layout runs when the chosen one's cut its estimate below this share.
constexpr double kMapsReorder = 0.9;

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

}  // namespace

EncodeResult EncodeMotion(const Animation& a, const EncodeOptions& o) {
  return FinishBest(EncodeMotionCandidates(a, o, nullptr), o);
}

std::vector<Unfinished> EncodeMotionCandidates(const Animation& a, const EncodeOptions& o, ClipGrams* grams) {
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
    return EncodePcaCandidates(a, o, grams);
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
      frames[i] = MakeGlobalFrames(a, globals[i], budget, o, grams);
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
    return EncodePcaCandidates(a, o, grams);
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
    std::vector<Unfinished> files;
    files.push_back(EncodeLayout(a, o, graph, std::move(layouts[chosen]), budget, nullptr, &ended));
    if (confirm) {
      try {
        files.push_back(EncodeLayout(a, o, graph, std::move(smoothed_layout), budget, &ended));
      } catch (const Error&) {
        // its maps turned singular when requantized: the unsmoothed file stands
      }
    }
    return files;
  } catch (const Error&) {
    // A part's maps turned singular when requantized finer: the
    // single-pass file has no part maps to lose.
    say("part maps singular once quantized: single-pass PCA");
    return EncodePcaCandidates(a, o, grams);
  }
}

EncodeResult EncodeSinglePartWithMaps(const Animation& a, const EncodeOptions& o) {
  return FinishBest(SinglePartWithMapsCandidates(a, o), o);
}

std::vector<Unfinished> SinglePartWithMapsCandidates(const Animation& a, const EncodeOptions& o) {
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
  std::vector<Unfinished> files;
  files.push_back(EncodeLayout(a, single, graph, std::move(layout), budget));
  return files;
}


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
  std::vector<Unfinished> sides[2];
  // Large frames (OneCopyAtATime; 425 MB a copy on the large-character
  // stand-in's windows): one side after the other, each with every core.
  // Side by side, each side's peak (a copy of the frames and a decoded
  // check) met the other's at random: 1.40 to 1.57 GB on the stand-in
  // against issue 12's 1.5 GB.
  // Both sides form a Gram of the clip's frames under each alignment: made
  // once for both (each side's file is the same whichever side makes them).
  ClipGrams grams;
  if (o.threads == 1 || OneCopyAtATime(a, o)) {
    sides[0] = EncodeMotionCandidates(a, o, &grams);
    // One part: the motion side's candidates are already the single pass's.
    if (sides[0].empty() || sides[0][0].result.method != Method::kPca) sides[1] = EncodePcaCandidates(a, o, &grams);
  } else {
    // Both sides keep the thread count (while both are busy, each side's
    // loops may nest a per-frame or per-step loop inside a per-candidate
    // one, so several times `threads` run for a while). Progress messages
    // are serialized.
    std::mutex said;
    EncodeOptions side = WithSerializedProgress(o, &said);
    side.threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    // The single pass on a thread of its own, at a lower priority once its
    // plans are made: the motion side is the longer one and its file
    // usually the kept one, so it has the cores first and the single pass's
    // refinement takes what it leaves (the default encode of chickenCrossing
    // 2.30 -> 2.12 s, the same bytes). The plans first, at the caller's
    // priority: they make the Grams the motion side waits for. A thread of
    // our own, so that the caller's priority is never touched.
    std::exception_ptr failed[2];
    auto single_pass = [&](bool yield) {
      try {
        sides[1] = EncodePcaCandidates(a, side, &grams, yield ? YieldCoresToOtherWork : std::function<void()>());
      } catch (...) {
        failed[1] = std::current_exception();
      }
    };
    std::thread single;
    try {
      single = std::thread(single_pass, true);
    } catch (const std::exception&) {
      // no thread to be had (std::system_error, std::bad_alloc): one side after the other
    }
    try {
      sides[0] = EncodeMotionCandidates(a, side, &grams);
    } catch (...) {
      failed[0] = std::current_exception();
    }
    if (single.joinable()) single.join();
    else if (!failed[0]) single_pass(false);
    for (const std::exception_ptr& e : failed)  // the motion side's first, as on one thread
      if (e) std::rethrow_exception(e);
    // One part: the motion side's candidates are the single pass's again.
    if (!sides[0].empty() && sides[0][0].result.method == Method::kPca) sides[0].clear();
  }
  // Both sides' candidates ranked together, the single pass's first (it
  // keeps a tie, as before); only the kept one (and any within
  // kFinishMargin of it) is written at the final zstd level.
  std::vector<Unfinished> all = std::move(sides[1]);
  for (Unfinished& u : sides[0]) all.push_back(std::move(u));
  return FinishBest(std::move(all), o);
}

}  // namespace mpca
