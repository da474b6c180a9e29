// The one translation unit that compiles tinygltf, under a renamed
// namespace (see CMakeLists.txt). stb_image's implementation comes from -lstb.
#define TINYGLTF_IMPLEMENTATION
#include "io/tinygltf_config.h"
