// Includes tinygltf with the project's configuration; every file that
// includes it must be listed in CMakeLists.txt's namespace rename.
#pragma once
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>
