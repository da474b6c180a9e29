#include "io/obj_sequence.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <regex>

#include "io/file_util.h"
#include "io/obj.h"

namespace fs = std::filesystem;

namespace mpca::io {
namespace {

std::string FormatFrame(const std::string& pattern, uint32_t index) {
  int n = std::snprintf(nullptr, 0, pattern.c_str(), index);
  std::string s(size_t(n) + 1, '\0');
  std::snprintf(&s[0], s.size(), pattern.c_str(), index);
  s.resize(size_t(n));
  return s;
}

}  // namespace

bool IsFramePattern(const std::string& path) {
  static const std::regex conversion("%0?[0-9]*[du]");
  std::smatch m;
  // Exactly one integer conversion and no other '%' use.
  return std::regex_search(path, m, conversion) &&
         std::count(path.begin(), path.end(), '%') == 1;
}

std::vector<std::string> ListObjSequence(const std::string& where) {
  std::vector<std::string> files;
  if (IsFramePattern(where)) {
    // Frames may start at 0 or 1 (or anywhere in the first thousand); they
    // run until the first missing number.
    uint32_t first = 0;
    while (first < 1000 && !fs::exists(FormatFrame(where, first))) ++first;
    for (uint32_t i = first; fs::exists(FormatFrame(where, i)); ++i) files.push_back(FormatFrame(where, i));
  } else {
    std::error_code ec;
    if (!fs::is_directory(where, ec)) throw Error(where + ": not a directory or frame pattern");
    for (const auto& entry : fs::directory_iterator(where)) {
      std::string ext = entry.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (entry.is_regular_file() && ext == ".obj") files.push_back(entry.path().string());
    }
    std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
      return NaturalLess(fs::path(a).filename().string(), fs::path(b).filename().string());
    });
  }
  if (files.empty()) throw Error(where + ": no OBJ frames found");
  return files;
}

Animation ReadObjSequence(const std::string& where) {
  std::vector<std::string> files = ListObjSequence(where);
  ObjMesh first = ReadObj(files[0]);
  Animation a;
  a.vertex_count = first.vertex_count();
  a.frame_count = uint32_t(files.size());
  a.triangles = first.triangles;
  a.source = where;
  a.positions.resize(size_t(a.vertex_count) * 3 * files.size());
  std::copy(first.positions.begin(), first.positions.end(), a.positions.begin());
  ReadObjFrames(files, a.vertex_count, a.triangles, 1, a.frame_count - 1, a.positions.data() + first.positions.size());
  return a;
}

void ReadObjFrames(const std::vector<std::string>& files, uint32_t vertex_count,
                   const std::vector<uint32_t>& triangles, uint32_t first, uint32_t count, float* out) {
  if (uint64_t(first) + count > files.size()) throw Error("OBJ sequence: frames past the last file requested");
  for (uint32_t f = first; f < first + count; ++f) {
    ObjMesh m = ReadObj(files[f]);
    if (m.vertex_count() != vertex_count)
      throw Error(files[f] + ": frame " + std::to_string(f) + " has " + std::to_string(m.vertex_count()) +
                  " vertices, the first frame has " + std::to_string(vertex_count));
    if (m.triangles != triangles)
      throw Error(files[f] + ": frame " + std::to_string(f) + " has different faces from the first frame");
    std::copy(m.positions.begin(), m.positions.end(), out + size_t(f - first) * 3 * vertex_count);
  }
}

void WriteObjSequence(const std::string& where, const Animation& a, uint32_t first_number) {
  std::string pattern = where;
  if (!IsFramePattern(where)) {
    fs::create_directories(where);
    pattern = (fs::path(where) / "%04u.obj").string();
  } else {
    fs::path parent = fs::path(where).parent_path();
    if (!parent.empty()) fs::create_directories(parent);
  }
  for (uint32_t f = 0; f < a.frame_count; ++f) WriteObjFrame(FormatFrame(pattern, first_number + f), a, f);
}

}  // namespace mpca::io
