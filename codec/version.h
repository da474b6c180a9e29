// The library version, as written into every file's metadata.
#pragma once

namespace mpca {
inline constexpr const char* kVersionString = "0.2.0";  // keep in step with project() in CMakeLists.txt
}
