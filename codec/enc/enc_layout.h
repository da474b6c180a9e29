// The per-part encoder's pieces of one decomposition: each part's frames
// and PCA (under the global maps, or its own), and the layout that holds
// a decomposition's parts and ranks it by estimated rate. EncodeMotion
// scores layouts, the map trial (enc_map_trial.h) gives parts their own
// maps, and EncodeLayout (enc_layout_encode.h) refines the chosen one.
#pragma once
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "codec/common/animation.h"
#include "codec/enc/enc_allocation.h"
#include "codec/enc/enc_int_stream.h"
#include "codec/enc/enc_mesh_graph.h"
#include "codec/enc/enc_parts.h"
#include "codec/enc/enc_pca.h"
#include "codec/enc/enc_quantize.h"
#include "codec/enc/enc_segment.h"
#include "codec/enc/encoder.h"

namespace mpca::enc {

class ClipGrams;

// Estimates and refinement aim this far under the budget.
constexpr double kPartsAim = 0.95;
// Components a part of a decomposition may have (one part holding the
// whole mesh may have every one).
constexpr int kMaxPartComponents = 96;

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
std::shared_ptr<TimeSubspace> BasisOnly(const TimeSubspace& s);

// The global frames under one alignment, with their subspace where it pays.
// `grams`, when given, holds the frames' centred Gram for the subspace
// (shared with the single-pass side of a default encode).
GlobalFrames MakeGlobalFrames(const Animation& a, bool aligned, double budget, const EncodeOptions& o,
                              ClipGrams* grams = nullptr);
// Unaligned global frames without the frames themselves: their mean, and
// their subspace's basis without its projection. WithFramesAgain makes
// them again, the same values (Prepare and the projection are functions of
// the input).
GlobalFrames WithoutFrames(const GlobalFrames& f);
GlobalFrames WithFramesAgain(const Animation& a, double budget, const EncodeOptions& o, const GlobalFrames& kept);

// The part's frames aligned by its own maps, less its quantized mean, into
// `d` (whose membership is set). Returns the estimated bits of those maps
// and that mean: what the part costs whatever its k.
double PrepareOwnFrames(const Animation& a, bool similarity, double budget, double noise_step, PartData* d);

// Fills `d` (whose membership is set) for PCA: the part's frames, aligned
// by the global maps or by its own, less its quantized mean; its PCA and
// bases. Steps come from budget shares, or from noise_step when > 0.
// `frames_ready`: PrepareOwnFrames has filled d with these settings.
// `sketch_width` > 0: a part with its own maps and no subspace yet solves
// its PCA in a sketched time subspace of that width where it can
// (SketchedTimeSubspace), instead of the full PCA.
PartCandidate BuildPart(const Animation& a, const Prepared& global, const TimeSubspace* subspace, bool own_alignment,
                        bool similarity, double budget, double noise_step, bool keep_subspace, PartData* d,
                        bool frames_ready = false, Eigen::Index sketch_width = 0);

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
double PartTableBits(const std::vector<PartData>& parts, uint32_t n);
double LayoutBits(const Layout& l, const QuantizedArray& global_maps, uint32_t vertex_count);
// The layout of `seg` under `frames`: every part's PCA and the allocation.
Layout BuildLayout(const Animation& a, const MeshGraph& graph, Segmentation seg, bool aligned,
                   const GlobalFrames& frames, const EncodeOptions& o, double budget);

// KG error over each part's own vertices, for the part table report.
std::vector<PartReport> ReportParts(const Animation& a, const Animation& d, const std::vector<PartData>& parts,
                                    const std::vector<int>& k);

}  // namespace mpca::enc
