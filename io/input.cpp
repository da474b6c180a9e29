#include "io/input.h"

#include <algorithm>
#include <cmath>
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

// The faces of a PC2 cache from its OBJ, checked against the point count.
std::vector<uint32_t> Pc2Topology(const std::string& path, const InputOptions& options, uint32_t points) {
  std::string topology = options.topology;
  if (topology.empty()) topology = fs::path(path).replace_extension(".obj").string();
  if (!fs::exists(topology))
    throw Error(path + ": no topology: " + topology + " does not exist (use --topology mesh.obj)");
  ObjMesh mesh = ReadObj(topology);
  if (mesh.vertex_count() != points)
    throw Error(topology + ": has " + std::to_string(mesh.vertex_count()) + " vertices but " + path +
                " has " + std::to_string(points) + " points");
  return std::move(mesh.triangles);
}

Animation ReadPc2WithTopology(const std::string& path, const InputOptions& options) {
  Animation a = ReadPc2(path);
  a.triangles = Pc2Topology(path, options, a.vertex_count);
  return a;
}

void CheckFps(const std::string& path, const InputOptions& options) {
  if (!(options.fps > 0 && options.fps <= 10000)) throw Error(path + ": --fps must be in (0, 10000]");
}

}  // namespace

Animation ReadAnimation(const std::string& path, const InputOptions& options) {
  CheckFps(path, options);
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

FrameReader::FrameReader(const std::string& path, const InputOptions& options) : path_(path) {
  std::error_code ec;
  pc2_ = LowerExtension(path) == ".pc2" && fs::is_regular_file(path, ec);
  if (IsFramePattern(path) || fs::is_directory(path, ec)) {
    // The first frame gives the counts and faces; later frames are read
    // when their range is.
    CheckFps(path, options);
    obj_frames_ = ListObjSequence(path);
    ObjMesh first = ReadObj(obj_frames_[0]);
    head_.vertex_count = first.vertex_count();
    head_.frame_count = uint32_t(obj_frames_.size());
    head_.triangles = std::move(first.triangles);
    head_.fps = options.fps;
    head_.source = path;
    return;
  }
  const std::string ext = LowerExtension(path);
  if ((ext == ".gltf" || ext == ".glb") && fs::is_regular_file(path, ec)) {
    CheckFps(path, options);
    GltfOptions g;
    g.fps = options.fps;
    g.clip = options.clip;
    gltf_ = std::make_shared<const GltfClip>(path, g);
    head_.vertex_count = gltf_->vertex_count();
    head_.frame_count = gltf_->frame_count();
    head_.triangles = gltf_->triangles();
    head_.fps = options.fps;
    head_.source = path;
    return;
  }
  if (!pc2_) {
    head_ = ReadAnimation(path, options);
    return;
  }
  CheckFps(path, options);
  info_ = ReadPc2Info(path);
  head_.vertex_count = info_.points;
  head_.frame_count = info_.samples;
  head_.triangles = Pc2Topology(path, options, info_.points);
  head_.fps = options.fps;
  head_.source = path;
}

Animation FrameReader::Read(uint32_t first, uint32_t count) const {
  if (!pc2_ && obj_frames_.empty() && !gltf_) return SliceFrames(head_, first, count);  // validated by ReadAnimation
  Animation a;
  a.vertex_count = head_.vertex_count;
  a.frame_count = count;
  a.triangles = head_.triangles;
  a.fps = head_.fps;
  a.source = head_.source;
  const size_t frame_floats = size_t(head_.vertex_count) * 3;
  a.positions.resize(frame_floats * count);
  if (pc2_) ReadPc2Frames(path_, info_, first, count, a.positions.data());
  else if (gltf_) gltf_->Bake(first, count, a.positions.data());
  else ReadObjFrames(obj_frames_, head_.vertex_count, head_.triangles, first, count, a.positions.data());
  for (size_t i = 0; i < a.positions.size(); ++i)
    if (!std::isfinite(a.positions[i]))
      throw Error(path_ + ": non-finite coordinate at frame " + std::to_string(first + i / frame_floats) +
                  ", vertex " + std::to_string(i % frame_floats / 3));
  Validate(a);
  return a;
}

}  // namespace mpca::io
