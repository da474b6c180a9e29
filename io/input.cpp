#include "io/input.h"

#include <algorithm>
#include <filesystem>

#include "io/gltf_reader.h"
#include "io/obj.h"
#include "io/obj_sequence.h"
#include "io/pc2.h"

namespace fs = std::filesystem;

namespace mpca::io {
namespace {

std::string LowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext;
}

Animation ReadPc2WithTopology(const std::string& path, const InputOptions& options) {
  std::string topology = options.topology;
  if (topology.empty()) topology = fs::path(path).replace_extension(".obj").string();
  if (!fs::exists(topology))
    throw Error(path + ": no topology: " + topology + " does not exist (use --topology mesh.obj)");
  Animation a = ReadPc2(path);
  ObjMesh mesh = ReadObj(topology);
  if (mesh.vertex_count() != a.vertex_count)
    throw Error(topology + ": has " + std::to_string(mesh.vertex_count()) + " vertices but " + path +
                " has " + std::to_string(a.vertex_count) + " points");
  a.triangles = std::move(mesh.triangles);
  return a;
}

}  // namespace

Animation ReadAnimation(const std::string& path, const InputOptions& options) {
  if (!(options.fps > 0 && options.fps <= 10000)) throw Error(path + ": --fps must be in (0, 10000]");
  Animation a;
  const std::string ext = LowerExtension(path);
  std::error_code ec;
  if (IsFramePattern(path) || fs::is_directory(path, ec)) {
    a = ReadObjSequence(path);
  } else if (!fs::exists(path, ec)) {
    throw Error(path + ": no such file");
  } else if (ext == ".pc2") {
    a = ReadPc2WithTopology(path, options);
  } else if (ext == ".gltf" || ext == ".glb") {
    GltfOptions g;
    g.fps = options.fps;
    g.clip = options.clip;
    a = ReadGltf(path, g);
  } else if (ext == ".obj") {
    ObjMesh mesh = ReadObj(path);
    a.vertex_count = mesh.vertex_count();
    a.frame_count = 1;
    a.positions = std::move(mesh.positions);
    a.triangles = std::move(mesh.triangles);
  } else {
    throw Error(path + ": unknown input type (expected .pc2, .gltf, .glb, .obj, a directory or a %d pattern)");
  }
  a.source = path;
  a.fps = options.fps;
  Validate(a);
  return a;
}

}  // namespace mpca::io
