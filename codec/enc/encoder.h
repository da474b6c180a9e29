// The encoder's public interface: an Animation in, an mpca file out, with
// the error measured on the encoder's own decoded output.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "codec/common/animation.h"
#include "codec/enc/enc_motion_analysis.h"
#include "codec/common/metrics.h"

namespace mpca {

enum class Method {
  kPca,     // single-pass PCA of the whole mesh (Alexa & Mueller 2000)
  kMotion,  // motion-based decomposition, per-part PCA (Lee et al. 2005)
};

// Which maps remove global motion before the PCA (spec/decomposition.md,
// "Choices by rate").
enum class Alignment {
  kAuto,        // by rate: none or affine for the file, then none / own similarity / own affine per part
  kNone,        // no maps anywhere
  kSimilarity,  // every part (the whole mesh, for single-pass PCA) has its own similarity maps
  kAffine,      // per-frame affine maps of the whole mesh (Alexa & Mueller); parts may take their own
};

struct EncodeOptions {
  // KG error target in percent. 0.5 % is the default: the middle of the
  // rate-distortion sweep, and below what is visible on a moving character.
  double target_error = 0.5;
  int bases = 0;            // pca: 0 = choose K for the least rate at the target
  Alignment align = Alignment::kAuto;
  Method method = Method::kMotion;
  int passes = 3;           // motion: 2 = components + growing, 3 = also split large parts
  int overlap = 1;          // motion: rings of shared, blended vertices on part borders (bench/results.md)
  bool part_alignment = true;  // motion: give parts their own maps where that measures smaller
  // motion: the map trial makes a part's own-map PCA only where that part's
  // maps and mean alone cost less than what it has, a bound no k can beat,
  // so the choices are those of making every PCA. Off: every PCA is made,
  // for tests that check that the bound changes nothing.
  bool prune_map_trial = true;
  // motion: the map trial solves each own-map PCA in a sketched time
  // subspace a few times wider than the part's k (what it misses counted as
  // error; a part that needs more is built in full). Off: full PCAs, for
  // tests and for measuring what the sketch costs.
  bool sketch_map_trial = true;
  // Frames of more coordinates (3NM) than this (by default enc_target.h's
  // kSmallFramesCoordinates; codec_test checks they agree) are encoded holding one
  // copy at a time: the motion and single-pass sides one after the other,
  // the motion side's two global alignments one after the other. The same
  // bytes either way; tests lower it to run that path on small inputs.
  uint64_t one_copy_above = uint64_t(1) << 24;
  // motion: also score the chosen decomposition with Eq. 6 boundary smoothing,
  // encode it when its estimate is close and keep it where its file is
  // smaller. On: never larger, and 2-10 % smaller on four of eleven corpus
  // entries, for about 30 % more encode time (bench/results.md, "Segmentation").
  bool smooth_boundaries = true;
  // motion: parts' PCAs solved inside the sequence's dominant time subspace
  // (what it misses, at most 2 % of the error budget, is counted as error):
  // a J x J eigenproblem per part instead of M x M; parts with their own
  // maps solve in full once and then, when the maps are requantized, in the
  // time subspace of that solve (from 128 frames, when it spans at most half
  // of them). Off: every part's full PCA every time, for measuring what the
  // shortcuts cost (bench/results.md).
  bool part_pca_subspace = true;
  // Mean and basis arrays predicted from their mesh neighbours (predictor
  // 3, a version 4.0 file) wherever that compresses smaller; off: the 1.0
  // and 2.0 files of before (bench/results.md, "Coding tools"). Windowed
  // files do not use it (their windows are 1.0 and 2.0 streams).
  bool mesh_prediction = true;
  // Residuals coded with rANS over per-context tables (width 8, a version
  // 5.0 file) in every array where that is smaller than zstd; off (with
  // mesh_prediction off too): the files mpca 0.3 decoders read. Windowed
  // files do not use it either.
  bool rans_coding = true;
  // Each part's maps predicted from an earlier part's (a version 6.0
  // file, spec 4.9) where that makes PALN smaller; needs the layout of
  // mesh_prediction or rans_coding. Windowed files do not use it.
  bool map_references = true;
  // Width-8 arrays coded with the tables of an earlier array of their chunk
  // where that is smaller (a version 7.0 file, spec 3.1 mode 3); needs
  // rans_coding. Windowed files do not use it.
  bool table_references = true;
  // Split copies of a vertex (UV seams, flat-shaded meshes) predicted from
  // their twin exactly, the other vertices over the welded mesh (predictor
  // 4, a version 8.0 file, spec 4.8) where that is smaller; needs
  // mesh_prediction. Windowed files do not use it.
  bool twins = true;
  enc::MotionOptions motion;
  // Frames per time window (version 3 files): -1 = by sequence length
  // (whole up to 1024 frames, else windows of up to 1024; bench/results.md), 0 =
  // the whole sequence, F = windows of at most F frames.
  int window = -1;
  int threads = 0;      // worker threads for independent candidates; 0 = all cores. Output is the same for any count.
  int zstd_level = 16;  // measured smaller than 19 on the corpus, and faster
  std::string source_name;  // written to metadata (a base name, not a path)
  std::function<void(const std::string&)> progress;  // stage messages, may be empty
};

struct PartReport {
  uint32_t vertices = 0, shared = 0, components = 0;
  double kg_percent = 0;  // over the part's own vertices
};

struct EncodeResult {
  std::vector<uint8_t> bytes;
  Method method = Method::kPca;
  uint32_t components = 0;    // sum over parts
  bool aligned = false;
  bool target_met = false;
  int attempts = 0;           // encode-decode-measure rounds
  ErrorReport error;          // measured on the decoded file
  size_t topology_bytes = 0;
  uint8_t topology_coder = 0;
  std::vector<PartReport> parts;
};

// Throws Error on invalid input (see Validate).
EncodeResult Encode(const Animation& animation, const EncodeOptions& options);

// The single-pass and per-part encoders; Encode picks by options.method and
// keeps the smaller file when the decomposition does not pay.
EncodeResult EncodePca(const Animation& animation, const EncodeOptions& options);
EncodeResult EncodeMotion(const Animation& animation, const EncodeOptions& options);
// One part holding the whole mesh with its own maps (Alignment::kSimilarity
// for single-pass PCA): a version 2.0 file.
EncodeResult EncodeSinglePartWithMaps(const Animation& animation, const EncodeOptions& options);

}  // namespace mpca
