// A minimal parallel loop for the encoder's independent candidates. The
// output of every caller is the same for any thread count: each index
// writes only its own slot and nothing depends on the order of completion.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "codec/enc/encoder.h"

#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace mpca::enc {

// Lowers the calling thread's scheduling priority (Linux: nice 10 for
// this thread alone; the threads it starts inherit it), so that while other
// work of the process wants the cores, that work mostly runs first; it still
// has about a tenth of a contended core, so it is never starved. Only the
// timing changes, never a result. Elsewhere a no-op. (Nice 10 measured as
// fast as 15 and 19 for the default encode, and starves least.)
inline void YieldCoresToOtherWork() {
#if defined(__linux__)
  (void)setpriority(PRIO_PROCESS, id_t(syscall(SYS_gettid)), 10);
#endif
}

// `o` with its progress callback (if any) called under `lock`, for work
// that reports from several threads at once; `lock` must outlive its use.
inline EncodeOptions WithSerializedProgress(const EncodeOptions& o, std::mutex* lock) {
  EncodeOptions serialized = o;
  if (o.progress)
    serialized.progress = [lock, progress = o.progress](const std::string& s) {
      std::lock_guard<std::mutex> held(*lock);
      progress(s);
    };
  return serialized;
}

// Runs f(i) for i in [0, count) on up to `threads` threads; results must
// not depend on the order (each i writes only its own slot). If some f(i)
// throw, the exception of the least such i is rethrown (as on one thread).
template <class F>
void ParallelFor(size_t count, int threads, F f) {
  if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
  const size_t workers = std::min(count, size_t(threads));
  if (workers <= 1) {
    for (size_t i = 0; i < count; ++i) f(i);
    return;
  }
  std::atomic<size_t> next{0};
  // Each worker's first failure and its index. Indices are handed out in
  // increasing order, so every index below a failed one was run: the
  // failure of least index is the one a single thread would have stopped
  // at, and that is the one rethrown, whatever the thread count.
  std::vector<std::exception_ptr> errors(workers);
  std::vector<size_t> failed_at(workers, count);
  auto work = [&](size_t w) {
    size_t i = 0;
    try {
      while ((i = next++) < count) f(i);
    } catch (...) {
      errors[w] = std::current_exception();
      failed_at[w] = i;
      next = count;  // no new indices: those below i are already handed out, so the least failure still runs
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
  size_t first = 0;
  for (size_t w = 1; w < workers; ++w)
    if (failed_at[w] < failed_at[first]) first = w;
  if (errors[first]) std::rethrow_exception(errors[first]);
}

}  // namespace mpca::enc
