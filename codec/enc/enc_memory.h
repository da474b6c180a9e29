// Giving freed heap memory back to the system between the encoder's large
// phases. glibc keeps freed blocks below its (adaptive, up to 32 MiB) mmap
// threshold inside each thread's arena, so the part-sized matrices of one
// phase stay resident and the next phase's peak stacks on them.
#pragma once

#include <cstdlib>  // defines __GLIBC__ where it applies, before the test below
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace mpca::enc {

inline void ReturnFreedMemory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace mpca::enc
