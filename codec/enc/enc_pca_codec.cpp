// Single-pass PCA encoder (Alexa & Mueller 2000) with error-driven
// quantization. The derivation of every step size is in
// spec/quantization.md; in short, a total squared-error budget
// D = (target/100)^2 ||A - E(A)||^2 is shared by truncation and by uniform
// quantizers whose steps are set for equal distortion per bit.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <exception>
#include <mutex>

#include "codec/enc/decode_animation.h"
#include "codec/enc/enc_align.h"
#include "codec/enc/enc_clip_grams.h"
#include "codec/enc/enc_parallel.h"
#include "codec/enc/enc_pca.h"
#include "codec/enc/enc_quantize.h"
#include "codec/enc/enc_self_check.h"
#include "codec/enc/enc_stream.h"
#include "codec/enc/enc_target.h"
#include "codec/enc/enc_topology.h"
#include "codec/enc/encoder.h"
#include "format/format_shared.h"

namespace mpca {
namespace {

using namespace enc;

// Aim slightly under the target so one refinement round usually suffices.
constexpr double kAim = 0.95;
constexpr int kMaxAttempts = 8;
// Rounds after kMaxAttempts that only make the file finer (section
// "Refinement" of spec/quantization.md): enough to halve the step 16 times.
constexpr int kConvergenceAttempts = 16;
// A second alignment is encoded for real when its estimate is within this
// factor of the best one; estimates rank candidates, files decide.
constexpr double kConfirmMargin = 1.15;

struct ComponentChoice {
  int k = 0;
  double bits = 0;       // estimated bits of bases and coefficients at k
  Eigen::MatrixXd bases;  // SpatialBases at k (the left columns of those at the largest K sampled)
};

// The K with the least estimated bits at the budget, or, when `fixed` > 0,
// the estimated bits of exactly that K (so that plans with K forced are
// still ranked by their whole size).
ComponentChoice ChooseComponents(const Eigen::MatrixXd& y, const enc::GramPca& pca, double budget, uint32_t n,
                                 uint32_t m, int fixed = 0) {
  const int rank = pca.rank;
  int lo = 0;
  while (lo < rank && pca.Residual(lo) > 0.9 * budget) ++lo;
  int hi = lo;
  while (hi < rank && pca.Residual(hi) > 0.25 * budget) ++hi;
  if (fixed > 0) lo = hi = std::min(fixed, rank);
  // Sample up to 8 K in [lo, hi] and keep the cheapest by estimated bits.
  Eigen::MatrixXd u = enc::SpatialBases(y, pca, hi);
  // Coefficients of the exact PCA: sigma_j v_j, no product with Y needed.
  Eigen::MatrixXd coeff = (pca.time.leftCols(hi) * pca.energy.head(hi).cwiseSqrt().asDiagonal()).transpose();
  ComponentChoice best{lo, INFINITY, {}};
  const int samples = std::min(8, hi - lo + 1);
  for (int s = 0; s < samples; ++s) {
    int k = lo + int(std::lround(double(s) * (hi - lo) / std::max(1, samples - 1)));
    double delta = StepFor(budget, pca.Residual(k), k, n, m);
    if (k > 0 && delta == 0) continue;
    double bits = k == 0 ? 0
                         : enc::EstimateBits(QuantizeBases(u.leftCols(k), pca, k, delta, nullptr)) +
                               enc::EstimateBits(QuantizeCoefficients(coeff.topRows(k), delta));
    if (bits < best.bits) best.k = k, best.bits = bits;
  }
  if (!std::isfinite(best.bits)) best.bits = 0;
  best.bases = u.leftCols(best.k);  // what the first round uses, no more
  return best;
}

// One way of coding the sequence with a single PCA: its alignment, its
// prepared data and PCA, the K and step the refinement starts from, and
// the estimated size that ranks it against the other alignments.
struct SinglePassPlan {
  bool aligned = false;
  Prepared prepared;
  enc::GramPca pca;
  int k = 0;
  double delta = 0;
  double estimated_bits = 0;
  Eigen::MatrixXd bases;  // SpatialBases at k, for the first round
};

// The single pass's PCA of its own frames: over frames from FrameGram (the
// bits of the Gram a default encode shares with the motion side), over
// coordinates where those are fewer than the frames.
enc::GramPca SinglePassPca(const Eigen::MatrixXd& y) {
  return y.cols() > y.rows() ? enc::ComputeGramPca(y) : enc::PcaOfFrameGram(enc::FrameGram(y), y);
}

SinglePassPlan Plan(const Animation& a, const EncodeOptions& o, bool aligned, double budget,
                    enc::ClipGrams* grams) {
  const uint32_t n = a.vertex_count, m = a.frame_count;
  SinglePassPlan plan;
  plan.aligned = aligned;
  plan.prepared = Prepare(a, aligned, budget, true, 0, false, o.threads);
  const Eigen::MatrixXd& y = plan.prepared.y;
  if (grams && y.cols() <= y.rows()) {
    // Shared with the motion side's global frames (enc_clip_grams.h),
    // FrameGram's bits whichever side makes it.
    const enc::ClipGrams::Grams shared =
        grams->Get(aligned, budget, y.rows(), y.cols(), [&y] { return enc::GramsOfShiftedFrames(y, nullptr); });
    plan.pca = enc::PcaOfFrameGram(shared->shifted, y);
  } else {
    plan.pca = SinglePassPca(y);
  }
  // The PCA works in aligned space; errors there grow by the decoder's maps.
  const double pca_budget = kAim * budget * (1 - kAlignShare - kMeanShare) / plan.prepared.amplification;
  ComponentChoice choice = ChooseComponents(plan.prepared.y, plan.pca, pca_budget, n, m, o.bases);
  plan.k = choice.k;
  plan.bases = std::move(choice.bases);
  plan.delta = StepFor(pca_budget, plan.pca.Residual(plan.k), plan.k, n, m);
  if (plan.k > 0 && plan.delta == 0)
    plan.delta = StepFor(pca_budget + plan.pca.Residual(plan.k), plan.pca.Residual(plan.k), plan.k, n, m);
  plan.estimated_bits = choice.bits + enc::EstimateBits(plan.prepared.mean) +
                        (aligned ? enc::EstimateBits(plan.prepared.alignment) : 0);
  return plan;
}

struct Encoded {
  EncodeResult result;
  enc::StreamContents contents;
};

// Encodes, decodes and measures until the target holds. The first rounds
// move the step and K by the error model; when those do not land (the
// maps or the mean carry too much error, or the model is off), the maps
// and mean are requantized finer, K may grow to the full rank and the step
// keeps halving, so a file that meets the target is found for every valid
// input unless K is forced too small.
Encoded Refine(const Animation& a, const EncodeOptions& o, SinglePassPlan plan, double budget, double denominator,
               const enc::TopologyChoice& topology) {
  auto say = [&](const std::string& s) { if (o.progress) o.progress(s); };
  const uint32_t n = a.vertex_count, m = a.frame_count;
  enc::StreamContents contents;
  contents.vertex_count = n;
  contents.frame_count = m;
  contents.triangle_count = uint32_t(a.triangle_count());
  contents.fps = float(a.fps);
  contents.aligned = plan.aligned;
  contents.topology = topology.payload;
  contents.parts.resize(1);
  // The search compares candidates at a fast zstd level; the error does not
  // depend on it, and only the kept candidate is compressed at full level
  // (FinishBest).
  contents.zstd_level = FastLevel(o);
  contents.mesh_prediction = o.mesh_prediction;
  contents.rans = o.rans_coding;
  contents.map_references = o.map_references;
  contents.table_references = o.table_references;
  contents.twins = o.twins;
  contents.triangles = &a.triangles;
  contents.metadata = enc::EncoderMetadata(o.source_name, o.target_error);
  contents.metadata.push_back({"decomposition", "none (single-pass PCA)"});
  contents.metadata.push_back({"alignment", plan.aligned ? "affine" : "none"});

  Encoded best;
  EncodeResult last;
  Eigen::MatrixXd u;
  int u_k = -1;
  int k = plan.k;
  double delta = plan.delta;
  double table_budget = budget;  // what the maps' and mean's steps are derived from
  enc::LandingRule landing(enc::SmallFrames(n, m));
  for (int attempt = 1; attempt <= kMaxAttempts + kConvergenceAttempts; ++attempt) {
    say("quantizing K=" + std::to_string(k) + " (attempt " + std::to_string(attempt) + ")");
    const enc::Prepared& p = plan.prepared;
    contents.alignment = p.alignment;
    enc::PartStream& part = contents.parts[0];
    part.mean = p.mean;
    if (u_k != k) {
      // The plan's bases where they reach K (the first round's K always):
      // their columns are the same spatial bases, one product fewer. Used
      // once and let go (3N x K doubles).
      u = plan.bases.rows() == p.y.rows() && k <= plan.bases.cols() ? Eigen::MatrixXd(plan.bases.leftCols(k))
                                                                     : enc::SpatialBases(p.y, plan.pca, k);
      plan.bases.resize(0, 0);
      u_k = k;
    }
    Eigen::MatrixXd uq;
    part.component_count = uint32_t(k);
    part.bases = QuantizeBases(u, plan.pca, k, delta, &uq);
    // Closed loop: coefficients are fitted to the quantized bases, which
    // absorbs most of the bases' quantization error.
    Eigen::MatrixXd coeff = enc::FitCoefficients(uq, p.y);
    part.coefficients = QuantizeCoefficients(coeff, delta);
    last = EncodeResult();
    last.bytes = enc::WriteStream(contents);
    last.components = uint32_t(k);
    last.aligned = plan.aligned;
    last.attempts = attempt;
    last.topology_bytes = topology.payload.size();
    last.topology_coder = topology.coder;
    SelfCheck(a, o.target_error, &last);
    if (last.target_met && (best.result.bytes.empty() || last.bytes.size() < best.result.bytes.size())) {
      best.result = last;
      best.contents = contents;
    }
    const double measured = (last.error.kg_percent / 100) * (last.error.kg_percent / 100) * denominator;
    const double truncation = plan.pca.Residual(k) * p.amplification;
    const double room = kAim * budget - truncation;
    // The step model below aims closer only in its first branch.
    const bool can_aim_closer = delta > 0 && measured > truncation && room > 0.1 * kAim * budget;
    if (landing.Stop(last, o.target_error, can_aim_closer)) break;
    if (attempt >= kMaxAttempts && !best.result.bytes.empty()) break;  // the smallest file that met stands
    if (attempt >= kMaxAttempts) {
      // Convergence: finer maps and mean when they may hold the error,
      // then more components, then a finer step.
      if (attempt % 3 == 0) {
        table_budget *= 1.0 / 16;
        say("requantizing maps and mean finer");
        try {
          plan.prepared = Prepare(a, plan.aligned, table_budget, true, 0, false, o.threads);
        } catch (const Error&) {
          break;  // finer maps turn singular: what was found stands
        }
        plan.pca = SinglePassPca(plan.prepared.y);  // not shared: another budget
        plan.bases.resize(0, 0);  // of the PCA replaced
        u_k = -1;
        k = std::min(k, plan.pca.rank);
      } else if (!o.bases && k < plan.pca.rank && (truncation > 0.25 * budget || measured > budget)) {
        // The truncation estimate scales aligned-space residuals by the
        // maps' mean gain; a direction the maps amplify more than that (an
        // ill-conditioned fit) holds error the estimate does not see, so
        // while the file misses, K grows too.
        k = std::min(plan.pca.rank, k + std::max(1, k / 4));
      }
      delta *= 0.5;
      continue;
    }
    // Model the measured error as truncation + q * delta^2 and solve for the
    // step that lands at kAim of the target; grow K when truncation alone
    // would use the budget.
    if (can_aim_closer) {
      delta *= std::sqrt(room / (measured - truncation));
    } else if (!o.bases && k < plan.pca.rank) {
      k = std::min(plan.pca.rank, k + std::max(1, k / 8));
      delta = StepFor(kAim * budget * (1 - kAlignShare - kMeanShare) / p.amplification, plan.pca.Residual(k), k, n, m);
    } else if (delta > 0) {
      delta *= 0.5;
    }
  }
  if (best.result.bytes.empty()) {  // every round missed: the last is the finest
    best.result = last;
    best.contents = contents;
  }
  best.result.attempts = last.attempts;
  return best;
}

}  // namespace

EncodeResult EncodePca(const Animation& a, const EncodeOptions& o) {
  return FinishBest(EncodePcaCandidates(a, o, nullptr), o);
}

std::vector<Unfinished> EncodePcaCandidates(const Animation& a, const EncodeOptions& o, enc::ClipGrams* grams,
                                            const std::function<void()>& plans_made) {
  Validate(a);
  const TargetBudget target = BudgetFor(a, o.target_error);
  const double denominator = target.denominator, budget = target.budget;
  if (o.bases < 0) throw Error("--bases must be positive");
  if (o.align == Alignment::kSimilarity) {
    if (o.bases) throw Error("--bases fixes a single-pass K; with --align similarity the file has one part: drop one");
    return SinglePartWithMapsCandidates(a, o);
  }
  auto say = [&](const std::string& s) { if (o.progress) o.progress(s); };
  const uint32_t n = a.vertex_count, m = a.frame_count;

  say("coding connectivity (" + std::to_string(a.triangle_count()) + " triangles)");
  enc::TopologyChoice topology = enc::EncodeTopology(a.triangles, n);

  // Alignment by estimated rate: the affine fit removes global motion but
  // turns in-place deformation (cloth, water) into extra rank, so both are
  // planned and ranked; when the estimates are close, both are encoded.
  std::vector<bool> alignments;
  if (m < 2 || o.align == Alignment::kNone) alignments = {false};
  else if (o.align == Alignment::kAffine) alignments = {true};
  else alignments = {false, true};
  // The plans are independent: one per core, kept in the order above.
  say("planning " + std::string(alignments.size() > 1 ? "with and without affine alignment" :
                                alignments[0] ? "with affine alignment" : "without alignment") +
      ": PCA of " + std::to_string(3 * size_t(n)) + " x " + std::to_string(m));
  std::vector<SinglePassPlan> planned(alignments.size());
  std::vector<std::exception_ptr> failed(alignments.size());
  enc::ParallelFor(alignments.size(), o.threads, [&](size_t i) {
    try {
      planned[i] = Plan(a, o, alignments[i], budget, grams);
    } catch (const Error&) {
      failed[i] = std::current_exception();
    }
  });
  if (plans_made) plans_made();
  std::vector<SinglePassPlan> plans;
  for (size_t i = 0; i < alignments.size(); ++i) {
    if (!failed[i]) {
      plans.push_back(std::move(planned[i]));
    } else if (!alignments[i] || alignments.size() == 1) {
      std::rethrow_exception(failed[i]);  // affine maps singular once quantized: not a candidate, else a real error
    }
  }
  std::sort(plans.begin(), plans.end(),
            [](const SinglePassPlan& x, const SinglePassPlan& y) { return x.estimated_bits < y.estimated_bits; });
  // A plan outside the margin is encoded only if the best one misses the
  // target: its frames (3N x M) are let go now and planned again then (the
  // same plan: it is a function of the input).
  std::vector<bool> replan(plans.size(), false);
  for (size_t i = 1; i < plans.size(); ++i)
    if (plans[i].estimated_bits > kConfirmMargin * plans[0].estimated_bits) {
      replan[i] = true;
      SinglePassPlan dropped;
      dropped.aligned = plans[i].aligned;
      plans[i] = std::move(dropped);
    }
  // The plans within the margin are refined side by side (each is a
  // function of its plan alone; the best is taken in the order above), and
  // one after the other where frames are large enough that each refinement's
  // decoded check is a copy too many (OneCopyAtATime).
  size_t confirmed = 0;
  while (confirmed < plans.size() && !replan[confirmed]) ++confirmed;
  std::vector<Encoded> refined(confirmed);
  std::mutex said;  // the refinements report from two threads
  const EncodeOptions side = enc::WithSerializedProgress(o, &said);
  enc::ParallelFor(confirmed, OneCopyAtATime(a, o) ? 1 : o.threads, [&](size_t i) {
    refined[i] = Refine(a, side, std::move(plans[i]), budget, denominator, topology);
  });
  Encoded best;
  for (size_t i = 0; i < confirmed; ++i)
    if (BetterResult(refined[i].result, best.result)) best = std::move(refined[i]);
  for (size_t i = confirmed; i < plans.size(); ++i) {
    if (best.result.target_met) break;
    plans[i] = Plan(a, o, plans[i].aligned, budget, grams);
    Encoded e = Refine(a, o, std::move(plans[i]), budget, denominator, topology);
    if (BetterResult(e.result, best.result)) best = std::move(e);
  }
  // Forced affine maps that still miss (the maps turn singular when
  // requantized finer, or the rounds run out): without maps the refinement
  // always converges, so that file is made rather than one that misses the
  // target; its metadata says it has no alignment.
  if (!best.result.target_met && o.align == Alignment::kAffine && m >= 2) {
    say("affine maps cannot reach the target: trying without alignment");
    Encoded e = Refine(a, o, Plan(a, o, false, budget, grams), budget, denominator, topology);
    if (BetterResult(e.result, best.result)) best = std::move(e);
  }
  // One candidate: the plans were compared at the fast level already.
  std::vector<Unfinished> files(1);
  files[0].result = std::move(best.result);
  files[0].contents = std::move(best.contents);
  return files;
}

}  // namespace mpca
