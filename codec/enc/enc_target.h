// What every encoder derives from the KG target, and how a file is chosen
// among candidates: one definition for the single-pass, per-part and
// combined encoders.
#pragma once
#include <cstdint>

#include "codec/common/metrics.h"
#include "codec/enc/encoder.h"

namespace mpca::enc {

struct TargetBudget {
  double denominator = 0;  // ||A - E(A)||^2, the KG error's denominator
  double budget = 0;       // the squared error the file may spend
};

// Throws Error for a target outside (0, 100) percent.
inline TargetBudget BudgetFor(const Animation& a, double target_percent) {
  if (!(target_percent > 0 && target_percent < 100)) throw Error("target error must be in (0, 100) percent");
  TargetBudget t;
  t.denominator = KgDenominator(a);
  // A one-point "mesh" has no spatial spread: a tiny positive scale keeps
  // the budget from being zero.
  if (!(t.denominator > 0)) t.denominator = 1e-12 * double(a.vertex_count) * a.frame_count;
  t.budget = (target_percent / 100) * (target_percent / 100) * t.denominator;
  return t;
}

// Whether x is the file to keep over y: one that meets the target beats
// one that misses; of two that meet, the smaller; of two that miss, the one
// nearer the target. An empty y (no candidate yet) always loses.
inline bool BetterResult(const EncodeResult& x, const EncodeResult& y) {
  if (y.bytes.empty()) return true;
  if (x.target_met != y.target_met) return x.target_met;
  if (!x.target_met) return x.error.kg_percent < y.error.kg_percent;
  return x.bytes.size() < y.bytes.size();
}

// Frames of at most this many coordinates (3 N M) are small enough for
// extra encoder work that pays in bytes (a landing round below, the per-part
// map trial on every decomposition) to stay within seconds. On the
// large-character stand-in (33 802 vertices, windows of about 524 frames,
// 5.3e7 coordinates) such work took its encode past issue 12's bound of
// 60 s; chickenCrossing has 3.6e6.
inline constexpr uint64_t kSmallFramesCoordinates = uint64_t(1) << 24;
inline bool SmallFrames(uint32_t vertex_count, uint32_t frame_count) {
  return 3 * uint64_t(vertex_count) * frame_count <= kSmallFramesCoordinates;
}
// Whether an encode holds one copy of these frames at a time
// (EncodeOptions::one_copy_above, whose default is the same bound).
inline bool OneCopyAtATime(const Animation& a, const EncodeOptions& o) {
  return 3 * uint64_t(a.vertex_count) * a.frame_count > o.one_copy_above;
}

// When a refinement loop (one per single-pass plan, per layout of parts,
// per window) may stop. A file that meets the target at kLandLow of it or
// more is kept, except that the first one under kLandHigh gets one more
// round aimed closer, where the next round does aim closer: error left
// unused is bytes spent for nothing, about log2(1.01) = 0.014 bits a coded
// value per 1 %. That round is the last whatever it gives (the smallest
// file that met stands), so the rule costs at most one round, and it is
// given only where a round is cheap: frames of at most
// kSmallFramesCoordinates coordinates.
inline constexpr double kLandLow = 0.9, kLandHigh = 0.95;

class LandingRule {
 public:
  // `small`: SmallFrames of the frames the loop encodes.
  explicit LandingRule(bool small) : extra_allowed_(small) {}

  // `can_aim_closer`: the loop's next round would move toward the target
  // (not, e.g., halve the step when K is fixed and the model has no room).
  bool Stop(const EncodeResult& r, double target_percent, bool can_aim_closer) {
    if (extra_given_) return true;  // the extra round was the last
    if (!r.target_met || r.error.kg_percent < kLandLow * target_percent) return false;
    if (r.error.kg_percent >= kLandHigh * target_percent || !can_aim_closer || !extra_allowed_) return true;
    extra_given_ = true;
    return false;
  }

 private:
  bool extra_allowed_;
  bool extra_given_ = false;
};

}  // namespace mpca::enc
