// Allocation for the decoder: every table goes through the caller's
// mpca_allocator (or malloc), with overflow-checked sizes and the live
// total held against the caller's memory limit.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>

#include "mpca/mpca.h"

namespace mpca::dec {

class Memory {
 public:
  Memory(const mpca_allocator* hook, uint64_t budget) : budget_(budget) {
    if (hook && hook->alloc && hook->free) hook_ = *hook;
  }

  // Returns nullptr on overflow, over budget or allocation failure; the
  // reason is kept in status(). The budget holds the bytes asked of the
  // allocator that are live at once (each block with its header), so
  // freed scratch stops counting.
  template <class T>
  T* Array(uint64_t count) {
    if (count == 0) count = 1;
    if (count > (UINT64_MAX - kHeader) / sizeof(T) || count * sizeof(T) + kHeader > SIZE_MAX ||
        count * sizeof(T) + kHeader > budget_ - used_) {
      status_ = MPCA_ERROR_LIMIT_EXCEEDED;
      return nullptr;
    }
    const size_t bytes = size_t(count * sizeof(T)) + kHeader;
    void* p = hook_.alloc ? hook_.alloc(hook_.opaque, bytes) : std::malloc(bytes);
    if (p == nullptr) { status_ = MPCA_ERROR_OUT_OF_MEMORY; return nullptr; }
    std::memcpy(p, &bytes, sizeof bytes);
    used_ += bytes;
    return reinterpret_cast<T*>(static_cast<unsigned char*>(p) + kHeader);
  }
  void Free(void* p) {
    if (p == nullptr) return;
    void* block = static_cast<unsigned char*>(p) - kHeader;
    size_t bytes;
    std::memcpy(&bytes, block, sizeof bytes);
    used_ -= bytes <= used_ ? bytes : used_;  // a block of another copy of this Memory: never below zero
    if (hook_.free) hook_.free(hook_.opaque, block); else std::free(block);
  }
  // Raw block for the decoder object itself.
  void* Raw(size_t bytes) { return Array<unsigned char>(bytes); }

  mpca_status status() const { return status_; }
  uint64_t used() const { return used_; }

  // Each block starts with its size, padded to keep the payload aligned
  // for any type (spec/mpca_format.md section 6 counts these bytes).
  static constexpr size_t kHeader = alignof(std::max_align_t);

 private:
  mpca_allocator hook_{nullptr, nullptr, nullptr};
  uint64_t budget_;
  uint64_t used_ = 0;
  mpca_status status_ = MPCA_OK;
};

}  // namespace mpca::dec
