// The library version, as written into every file's metadata. The numbers
// live in include/mpca/mpca.h (MPCA_VERSION_*), which CMakeLists.txt
// checks against project().
#pragma once
#include "mpca/mpca.h"

#define MPCA_STRINGIFY_(x) #x
#define MPCA_STRINGIFY(x) MPCA_STRINGIFY_(x)

namespace mpca {
inline constexpr const char* kVersionString = MPCA_STRINGIFY(MPCA_VERSION_MAJOR) "." MPCA_STRINGIFY(
    MPCA_VERSION_MINOR) "." MPCA_STRINGIFY(MPCA_VERSION_PATCH);
}
