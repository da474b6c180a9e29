#include "codec/enc/enc_clip_grams.h"

#include <algorithm>
#include <stdexcept>

namespace mpca::enc {

ClipGrams::Grams ClipGrams::Get(bool aligned, double budget, int64_t rows, int64_t frames,
                                const std::function<FrameGrams()>& make) {
  std::shared_future<Grams> pending;
  std::promise<Grams> promise;
  bool maker = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++requests_;
    auto it = std::find_if(entries_.begin(), entries_.end(),
                           [&](const Entry& e) { return e.aligned == aligned && e.budget == budget; });
    if (it != entries_.end()) {
      if (it->rows != rows || it->frames != frames)
        throw std::logic_error("ClipGrams: one key asked for with frames of two sizes");
      pending = it->grams;
    } else {
      pending = promise.get_future().share();
      entries_.push_back({aligned, budget, rows, frames, pending});
      maker = true;
    }
  }
  if (!maker) {
    try {
      return pending.get();
    } catch (...) {
      return std::make_shared<const FrameGrams>(make());  // its maker failed (memory): try alone
    }
  }
  // Made outside the lock: the other alignment's Grams may be in the making.
  try {
    promise.set_value(std::make_shared<const FrameGrams>(make()));
  } catch (...) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      entries_.erase(std::find_if(entries_.begin(), entries_.end(),
                                  [&](const Entry& e) { return e.aligned == aligned && e.budget == budget; }));
    }
    promise.set_exception(std::current_exception());  // for any caller already waiting
    throw;
  }
  return pending.get();
}

size_t ClipGrams::requests() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return requests_;
}

size_t ClipGrams::made() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_.size();
}

}  // namespace mpca::enc
