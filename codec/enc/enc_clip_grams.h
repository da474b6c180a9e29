// The Gram matrices of a clip's prepared frames, shared by the two sides
// of a default encode. The single-pass plan and the motion encoder's
// global frames prepare the same frames under the same alignments, and
// each forms an M x M Gram of them (3N M^2 multiply-adds, the largest cost
// the two sides have in common): the single pass of the frames less their
// quantized mean, the motion side of the frames less their exact mean.
// Both come from one product (GramsOfShiftedFrames). Whichever side asks
// first makes them, from the single pass's frames (the motion side forms
// those a block at a time from its own); a side that asks while they are
// in the making waits. The values are the same whoever makes them, so the
// files do not depend on the order.
#pragma once
#include <Eigen/Core>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <vector>

#include "codec/enc/enc_pca.h"
#include "codec/enc/encoder.h"

namespace mpca::enc {

class ClipGrams {
 public:
  using Grams = std::shared_ptr<const FrameGrams>;

  // The Grams of the frames Prepare makes with `aligned` at `budget` (a
  // function of the input, the alignment and the budget), made by `make`
  // on the first call for that key. An exception from `make` reaches
  // every caller.
  Grams Get(bool aligned, double budget, const std::function<FrameGrams()>& make);

  // Calls of Get so far, and how many of them made their Grams (the others
  // took Grams made by an earlier call): what a test checks sharing by.
  size_t requests() const;
  size_t made() const;

 private:
  struct Entry {
    bool aligned;
    double budget;
    std::shared_future<Grams> grams;
  };
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
  size_t requests_ = 0;
};

}  // namespace mpca::enc

namespace mpca {

// EncodePca and EncodeMotion with the clip's Grams shared with the other
// side of the same encode (Encode passes one ClipGrams to both); null:
// made alone, as the public functions do. The files are the same either
// way.
EncodeResult EncodePcaSharing(const Animation& animation, const EncodeOptions& options, enc::ClipGrams* grams);
EncodeResult EncodeMotionSharing(const Animation& animation, const EncodeOptions& options, enc::ClipGrams* grams);

}  // namespace mpca
