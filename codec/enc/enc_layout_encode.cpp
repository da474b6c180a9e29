#include "codec/enc/enc_layout_encode.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "codec/enc/enc_allocation.h"
#include "codec/enc/enc_parallel.h"
#include "codec/enc/enc_self_check.h"
#include "codec/enc/enc_stream.h"
#include "codec/enc/enc_target.h"
#include "codec/enc/enc_topology.h"

namespace mpca::enc {
namespace {

constexpr int kMaxAttempts = 8;
// Finer-only rounds after kMaxAttempts (the single-pass encoder, whose rounds
// are cheaper, allows 16).
constexpr int kConvergenceAttempts = 12;
constexpr int kMaxRequantizations = 3;  // of maps and means, in a layout's refinement

}  // namespace

Unfinished EncodeLayout(const Animation& a, const EncodeOptions& o, const MeshGraph& graph, Layout layout,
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
  double pca_budget = kPartsAim * budget * (1 - kAlignShare - kMeanShare);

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
  pca_budget = start ? start->pca_budget : kPartsAim * budget - (aligned ? double(m) * noise_step * noise_step : 0);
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
  contents.zstd_level = FastLevel(o);
  contents.mesh_prediction = o.mesh_prediction;
  contents.rans = o.rans_coding;
  // Map and table references and twins only in the candidate's write
  // (WithEveryTool): they are lossless (the attempts' errors are the same
  // without them), and searching map references in every attempt cost 5 %
  // of chickenCrossing's default encode. The attempts are then ranked by
  // their size without.
  contents.map_references = false;
  contents.table_references = false;
  contents.twins = false;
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
    pca_budget *= std::clamp(kPartsAim * ratio * ratio, 0.25, 4.0);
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
  return WithEveryTool(std::move(best), std::move(best_contents), o);
}

}  // namespace mpca::enc
