#include "io/obj.h"

#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "io/file_util.h"

namespace mpca::io {
namespace {

const char* SkipSpace(const char* p, const char* end) {
  while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
  return p;
}

[[noreturn]] void Fail(const std::string& path, size_t line, const std::string& what) {
  throw Error(path + ":" + std::to_string(line) + ": " + what);
}

}  // namespace

ObjMesh ReadObj(const std::string& path) {
  std::vector<uint8_t> bytes = ReadFileBytes(path);
  const char* p = reinterpret_cast<const char*>(bytes.data());
  const char* end = p + bytes.size();
  ObjMesh mesh;
  std::vector<int64_t> face;
  size_t line = 0;
  while (p < end) {
    ++line;
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
    if (!eol) eol = end;
    const char* q = SkipSpace(p, eol);
    if (eol - q >= 2 && q[0] == 'v' && (q[1] == ' ' || q[1] == '\t')) {
      q += 2;
      for (int c = 0; c < 3; ++c) {
        q = SkipSpace(q, eol);
        float v = 0;
        auto r = std::from_chars(q, eol, v);
        if (r.ec != std::errc()) Fail(path, line, "bad vertex coordinate");
        mesh.positions.push_back(v);
        q = r.ptr;
      }
    } else if (eol - q >= 2 && q[0] == 'f' && (q[1] == ' ' || q[1] == '\t')) {
      q += 2;
      face.clear();
      for (;;) {
        q = SkipSpace(q, eol);
        if (q >= eol) break;
        int64_t index = 0;
        auto r = std::from_chars(q, eol, index);
        if (r.ec != std::errc()) Fail(path, line, "bad face index");
        q = r.ptr;
        while (q < eol && *q != ' ' && *q != '\t' && *q != '\r') ++q;  // skip /vt/vn
        // Negative indices count back from the vertices read so far.
        int64_t resolved = index > 0 ? index - 1 : int64_t(mesh.vertex_count()) + index;
        if (index == 0 || resolved < 0) Fail(path, line, "face index " + std::to_string(index) + " is invalid");
        // Checked before any narrowing: 4294967297 must not wrap to vertex 0.
        if (resolved >= int64_t(UINT32_MAX))
          Fail(path, line, "face index " + std::to_string(index) + " is out of range");
        face.push_back(resolved);
      }
      if (face.size() < 3) Fail(path, line, "face with fewer than 3 vertices");
      for (size_t k = 1; k + 1 < face.size(); ++k)
        for (int64_t v : {face[0], face[k], face[k + 1]}) mesh.triangles.push_back(uint32_t(v));
      ++mesh.face_count;
    }
    p = eol + 1;
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    if (mesh.triangles[t] >= mesh.vertex_count())
      throw Error(path + ": a face uses vertex " + std::to_string(mesh.triangles[t] + 1) +
                  " but the file has " + std::to_string(mesh.vertex_count()) + " vertices");
  return mesh;
}

void WriteObjFrame(const std::string& path, const Animation& a, uint32_t frame) {
  std::string text;
  text.reserve(size_t(a.vertex_count) * 40 + a.triangles.size() * 8);
  char buf[96];
  const float* p = a.Frame(frame);
  for (uint32_t i = 0; i < a.vertex_count; ++i) {
    int n = std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    text.append(buf, size_t(n));
  }
  for (size_t t = 0; t < a.triangles.size(); t += 3) {
    int n = std::snprintf(buf, sizeof buf, "f %u %u %u\n", a.triangles[t] + 1, a.triangles[t + 1] + 1,
                          a.triangles[t + 2] + 1);
    text.append(buf, size_t(n));
  }
  AtomicFile out(path);
  out.stream().write(text.data(), std::streamsize(text.size()));
  out.Commit();
}

}  // namespace mpca::io
