#include "codec/enc/enc_clip_grams.h"

#include <algorithm>

namespace mpca::enc {

ClipGrams::Grams ClipGrams::Get(bool aligned, double budget, const std::function<FrameGrams()>& make) {
  std::shared_future<Grams> pending;
  std::promise<Grams> made;
  bool maker = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++requests_;
    auto it = std::find_if(entries_.begin(), entries_.end(),
                           [&](const Entry& e) { return e.aligned == aligned && e.budget == budget; });
    if (it != entries_.end()) {
      pending = it->grams;
    } else {
      pending = made.get_future().share();
      entries_.push_back({aligned, budget, pending});
      maker = true;
    }
  }
  // Made outside the lock: the other alignment's Grams may be in the making.
  if (maker) {
    try {
      made.set_value(std::make_shared<const FrameGrams>(make()));
    } catch (...) {
      made.set_exception(std::current_exception());
    }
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
