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

// Call after allocating and before the first write. Blocks from 8 MiB are
// advised. From 32 MiB glibc always maps a block on its own and unmaps it on
// free, so the advice ends with the block; between 8 and 32 MiB a block may
// come from a heap arena (glibc's mmap threshold adapts up to 32 MiB), and
// there the advice outlives it: later allocations reusing that memory may
// get huge pages too, which can round their resident size up to 2 MiB
// pages. Measured, that costs nothing visible and the lower bound pays:
// chickenCrossing's frames (29 MB) and its parts' are in that range, and
// its default encode took 2.66-2.89 s against 2.97-3.37 s with a 32 MiB
// bound (three runs each, same binary otherwise); peak RSS did not grow.
inline void AdviseHugePages(void* data, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  if (data == nullptr || bytes < (size_t(8) << 20)) return;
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
