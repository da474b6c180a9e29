// Memory the encoder's large phases ask of the system.
//
// ReturnFreedMemory: glibc keeps freed blocks below its (adaptive, up to
// 32 MiB) mmap threshold inside each thread's arena, so the part-sized
// matrices of one phase stay resident and the next phase's peak stacks on
// them; trimming between phases gives them back.
//
// AdviseHugePages: the encoder's frame matrices (3N x M doubles, hundreds of
// MiB on a large character) are allocated fresh and written front to back
// once. Each 4 KiB page's first touch is a fault, and on a virtual machine a
// fault costs microseconds: on the 34k-vertex stand-in about a third of the
// encode's time was spent faulting. Asking for transparent huge pages on the
// block's 2 MiB-aligned interior makes that one fault per 2 MiB where the
// system grants them on request (Linux's default "madvise" setting); the
// values, and so the output bytes, are the same either way, and elsewhere it
// does nothing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>  // defines __GLIBC__ where it applies, before the test below
#include <vector>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace mpca::enc {

inline void ReturnFreedMemory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

// Call after allocating and before the first write. Only blocks of 32 MiB
// and more are advised: glibc maps those on their own (its adaptive mmap
// threshold stops at 32 MiB on 64-bit systems) and unmaps them on free, so
// the advice ends with the block. A smaller block may come from a heap
// arena, where the advice would outlive it and apply to whatever later
// reuses that memory.
inline void AdviseHugePages(void* data, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  if (data == nullptr || bytes < (size_t(32) << 20)) return;
  const uintptr_t begin = (uintptr_t(data) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (uintptr_t(data) + bytes) & ~(kHuge - 1);
  if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice only
#else
  (void)data;
  (void)bytes;
#endif
}

// An Eigen matrix just resized, before it is written.
template <class Matrix>
void AdviseHugePagesFor(Matrix& m) {
  AdviseHugePages(m.data(), size_t(m.size()) * sizeof(typename Matrix::Scalar));
}

// Resizes a vector that is empty, advising its new block before the
// value-initializing write.
template <class T>
void ResizeWithHugePages(std::vector<T>& v, size_t count) {
  v.reserve(count);
  AdviseHugePages(v.data(), v.capacity() * sizeof(T));
  v.resize(count);
}

}  // namespace mpca::enc
