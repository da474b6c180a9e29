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
  a.positions.reserve(size_t(a.vertex_count) * 3 * files.size());
  a.positions.insert(a.positions.end(), first.positions.begin(), first.positions.end());
  for (size_t f = 1; f < files.size(); ++f) {
    ObjMesh m = ReadObj(files[f]);
    if (m.vertex_count() != a.vertex_count)
      throw Error(files[f] + ": frame " + std::to_string(f) + " has " + std::to_string(m.vertex_count()) +
                  " vertices, the first frame has " + std::to_string(a.vertex_count));
    if (m.triangles != a.triangles)
      throw Error(files[f] + ": frame " + std::to_string(f) + " has different faces from the first frame");
    a.positions.insert(a.positions.end(), m.positions.begin(), m.positions.end());
  }
  return a;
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
