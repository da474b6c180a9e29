// The installed header compiles as C++ and the library reports the
// header's version.
#include <mpca/mpca.h>

#include <cstdio>

int main() {
  const uint32_t expected = MPCA_VERSION_MAJOR * 10000u + MPCA_VERSION_MINOR * 100u + MPCA_VERSION_PATCH;
  if (mpca_version() != expected) {
    std::fprintf(stderr, "header says %u, library says %u\n", expected, mpca_version());
    return 1;
  }
  std::printf("mpca %u\n", mpca_version());
  return 0;
}
