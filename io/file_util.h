// File helpers every tool needs: all-or-nothing output, whole-file reads,
// natural ordering of frame file names.
#pragma once
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace mpca::io {

// Writes to a temporary file beside `path` and renames it over `path` on
// Commit(); if destroyed uncommitted (an error was thrown), the temporary
// is removed, so a failed run never leaves a partial output.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ofstream& stream() { return stream_; }
  void Commit();

 private:
  std::string path_, temp_;
  std::ofstream stream_;
  bool committed_ = false;
};

void WriteFileAtomically(const std::string& path, const std::vector<uint8_t>& bytes);
std::vector<uint8_t> ReadFileBytes(const std::string& path);

// "frame2" < "frame10": digit runs compare as numbers.
bool NaturalLess(const std::string& a, const std::string& b);

// True when both names refer to one existing file.
bool SameFile(const std::string& a, const std::string& b);

}  // namespace mpca::io
