// A minimal parallel loop for the encoder's independent candidates. The
// output of every caller is the same for any thread count: each index
// writes only its own slot and nothing depends on the order of completion.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace mpca::enc {

// Runs f(i) for i in [0, count) on up to `threads` threads; results must
// not depend on the order (each i writes only its own slot).
template <class F>
void ParallelFor(size_t count, int threads, F f) {
  if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
  const size_t workers = std::min(count, size_t(threads));
  if (workers <= 1) {
    for (size_t i = 0; i < count; ++i) f(i);
    return;
  }
  std::atomic<size_t> next{0};
  std::vector<std::exception_ptr> errors(workers);
  auto work = [&](size_t w) {
    try {
      for (size_t i; (i = next++) < count;) f(i);
    } catch (...) {
      errors[w] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  // The calling thread is worker 0; if a thread cannot be started (the
  // system refuses one: std::system_error; its state cannot be allocated:
  // std::bad_alloc), the ones that did (and this one) take its share.
  for (size_t w = 1; w < workers; ++w) {
    try {
      pool.emplace_back(work, w);
    } catch (const std::exception&) {
      break;
    }
  }
  work(0);
  for (auto& t : pool) t.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace mpca::enc
