// The Gram matrices of a clip's prepared frames, shared by the two sides
// of a default encode. The single-pass plan and the motion encoder's
// global frames prepare the same frames under the same alignments, and
// each forms an M x M Gram of them (3N M^2 multiply-adds, the largest cost
// the two sides have in common): the single pass of the frames less their
// quantized mean, the motion side of the frames less their exact mean.
// Both come from one product (GramsOfShiftedFrames). Whichever side asks
// first makes them, from the single pass's frames (the motion side forms
// those a block at a time from its own); a side that asks while they are
// in the making waits. The values are the same bits whoever makes them,
// so each side's file does not depend on which side made them, on the
// order, or on the thread count.
#pragma once
#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <vector>

#include "codec/enc/enc_finish.h"
#include "codec/enc/enc_pca.h"
#include "codec/enc/encoder.h"

namespace mpca::enc {

class ClipGrams {
 public:
  using Grams = std::shared_ptr<const FrameGrams>;

  // The Grams of the frames Prepare makes of this encode's clip with
  // `aligned` at `budget`, with no noise step and no similarity maps (what
  // both sides prepare: a function of the clip, the alignment and the
  // budget), `rows` x `frames` of them; made by `make` on the first call
  // for that key. A key asked for with other dimensions is a logic_error.
  // Where `make` fails, its caller gets the exception and the key is not
  // kept; a caller that was waiting on it makes its own.
  Grams Get(bool aligned, double budget, int64_t rows, int64_t frames, const std::function<FrameGrams()>& make);

  // Calls of Get so far, and the Grams made and kept: how a test sees that
  // the second side took the first side's.
  size_t requests() const;
  size_t made() const;

 private:
  struct Entry {
    bool aligned;
    double budget;
    int64_t rows, frames;
    std::shared_future<Grams> grams;
  };
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
  size_t requests_ = 0;
};

}  // namespace mpca::enc

namespace mpca {

// EncodePca's and EncodeMotion's candidate files before their final write
// (enc_finish.h), with the clip's Grams shared with the other side of the
// same encode (Encode passes one ClipGrams to both); null: made alone, the
// same way, as the public functions do. Encode ranks both sides'
// candidates together and finishes only the kept one.
// `plans_made`, when given, is called once the single pass's plans are
// made (and with them the Grams it shares), before their refinement.
std::vector<enc::Unfinished> EncodePcaCandidates(const Animation& animation, const EncodeOptions& options,
                                                 enc::ClipGrams* grams, const std::function<void()>& plans_made = {});
std::vector<enc::Unfinished> EncodeMotionCandidates(const Animation& animation, const EncodeOptions& options,
                                                    enc::ClipGrams* grams);
std::vector<enc::Unfinished> SinglePartWithMapsCandidates(const Animation& animation, const EncodeOptions& options);

}  // namespace mpca
