// Allocation for the decoder: every table goes through the caller's
// mpca_allocator (or malloc), with overflow-checked sizes and a running
// total held against the caller's memory limit.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

#include "mpca/mpca.h"

namespace mpca::dec {

class Memory {
 public:
  Memory(const mpca_allocator* hook, uint64_t budget) : budget_(budget) {
    if (hook && hook->alloc && hook->free) hook_ = *hook;
  }

  // Returns nullptr on overflow, over budget or allocation failure; the
  // reason is kept in status().
  template <class T>
  T* Array(uint64_t count) {
    if (count == 0) count = 1;
    if (count > UINT64_MAX / sizeof(T) || count * sizeof(T) > SIZE_MAX ||
        count * sizeof(T) > budget_ - used_) {
      status_ = MPCA_ERROR_LIMIT_EXCEEDED;
      return nullptr;
    }
    size_t bytes = size_t(count * sizeof(T));
    void* p = hook_.alloc ? hook_.alloc(hook_.opaque, bytes) : std::malloc(bytes);
    if (p == nullptr) { status_ = MPCA_ERROR_OUT_OF_MEMORY; return nullptr; }
    used_ += bytes;
    return static_cast<T*>(p);
  }
  void Free(void* p) {
    if (p == nullptr) return;
    if (hook_.free) hook_.free(hook_.opaque, p); else std::free(p);
  }
  // Raw block for the decoder object itself.
  void* Raw(size_t bytes) { return Array<unsigned char>(bytes); }

  mpca_status status() const { return status_; }
  uint64_t used() const { return used_; }

 private:
  mpca_allocator hook_{nullptr, nullptr, nullptr};
  uint64_t budget_;
  uint64_t used_ = 0;
  mpca_status status_ = MPCA_OK;
};

}  // namespace mpca::dec
