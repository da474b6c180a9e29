#include "io/file_util.h"

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "codec/common/animation.h"

namespace fs = std::filesystem;

namespace mpca::io {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  // The temporary sits in the destination's folder so the rename is atomic.
  temp_ = path_ + ".partial";
  stream_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!stream_) throw Error(path_ + ": cannot create output file");
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  stream_.close();
  std::error_code ec;
  fs::remove(temp_, ec);
}

void AtomicFile::Commit() {
  stream_.flush();
  bool ok = bool(stream_);
  stream_.close();
  std::error_code ec;
  if (ok) fs::rename(temp_, path_, ec);
  if (!ok || ec) throw Error(path_ + ": cannot write output file");
  committed_ = true;
}

void WriteFileAtomically(const std::string& path, const std::vector<uint8_t>& bytes) {
  AtomicFile out(path);
  out.stream().write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  out.Commit();
}

std::vector<uint8_t> ReadFileBytes(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(path + ": is a directory");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error(path + ": cannot open");
  std::streamoff size = in.tellg();
  in.seekg(0);
  std::vector<uint8_t> bytes(size_t(size > 0 ? size : 0));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
    throw Error(path + ": read error");
  return bytes;
}

bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit((unsigned char)a[i]) && std::isdigit((unsigned char)b[j])) {
      size_t i0 = i, j0 = j;
      while (i0 < a.size() && a[i0] == '0') ++i0;
      while (j0 < b.size() && b[j0] == '0') ++j0;
      size_t i1 = i0, j1 = j0;
      while (i1 < a.size() && std::isdigit((unsigned char)a[i1])) ++i1;
      while (j1 < b.size() && std::isdigit((unsigned char)b[j1])) ++j1;
      if (i1 - i0 != j1 - j0) return i1 - i0 < j1 - j0;
      int c = a.compare(i0, i1 - i0, b, j0, j1 - j0);
      if (c != 0) return c < 0;
      i = i1;
      j = j1;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

bool SameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec);
}

}  // namespace mpca::io
