#include "io/pc2.h"

#include <cstdint>
#include <cstring>
#include <fstream>

#include "io/file_util.h"

namespace mpca::io {
namespace {
constexpr char kSignature[12] = "POINTCACHE2";
constexpr size_t kHeaderSize = 32;

uint32_t LoadU32(const char* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);  // PC2 is little-endian, as is every supported host
  return v;
}
}  // namespace

Pc2Info ReadPc2Info(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw Error(path + ": cannot open");
  const uint64_t size = uint64_t(in.tellg());
  in.seekg(0);
  char header[kHeaderSize];
  if (size < kHeaderSize || !in.read(header, kHeaderSize))
    throw Error(path + ": not a PC2 file (shorter than its header)");
  if (std::memcmp(header, kSignature, sizeof kSignature) != 0)
    throw Error(path + ": not a PC2 file (no POINTCACHE2 signature)");
  const uint32_t version = LoadU32(header + 12);
  const int32_t points = int32_t(LoadU32(header + 16));
  const int32_t samples = int32_t(LoadU32(header + 28));
  if (version != 1) throw Error(path + ": unsupported PC2 version " + std::to_string(version));
  if (points <= 0 || samples <= 0)
    throw Error(path + ": PC2 header has " + std::to_string(points) + " points and " +
                std::to_string(samples) + " samples");
  // points * samples < 2^62 cannot wrap; times 12 can (842443544 points x
  // 1824726041 samples wraps to exactly 64 bytes), so it is bounded first.
  const uint64_t values = uint64_t(points) * uint64_t(samples);
  const uint64_t expected = values <= (UINT64_MAX - kHeaderSize) / 12 ? kHeaderSize + values * 12 : UINT64_MAX;
  if (expected != size)
    throw Error(path + ": PC2 header claims " + std::to_string(points) + " points x " +
                std::to_string(samples) + " samples (" +
                (expected == UINT64_MAX ? std::string("more than 2^64") : std::to_string(expected)) +
                " bytes) but the file has " + std::to_string(size) + " bytes");
  return {uint32_t(points), uint32_t(samples)};
}

void ReadPc2Frames(const std::string& path, const Pc2Info& info, uint32_t first, uint32_t count, float* out) {
  if (uint64_t(first) + count > info.samples) throw Error(path + ": frames past the end of the cache");
  std::ifstream in(path, std::ios::binary);
  const uint64_t frame_bytes = uint64_t(info.points) * 12;
  in.seekg(std::streamoff(kHeaderSize + uint64_t(first) * frame_bytes));
  if (!in || !in.read(reinterpret_cast<char*>(out), std::streamsize(frame_bytes * count)))
    throw Error(path + ": read error");
}

Animation ReadPc2(const std::string& path) {
  const Pc2Info info = ReadPc2Info(path);
  Animation a;
  a.vertex_count = info.points;
  a.frame_count = info.samples;
  a.positions.resize(size_t(info.points) * info.samples * 3);
  ReadPc2Frames(path, info, 0, info.samples, a.positions.data());
  a.source = path;
  return a;
}

void WritePc2(const std::string& path, const Animation& a, uint32_t start_frame) {
  const uint32_t count = a.frame_count;
  std::string header(kHeaderSize, '\0');
  std::memcpy(&header[0], kSignature, sizeof kSignature);
  const uint32_t version = 1, points = a.vertex_count;
  const float start = float(start_frame), rate = 1.0f;
  std::memcpy(&header[12], &version, 4);
  std::memcpy(&header[16], &points, 4);
  std::memcpy(&header[20], &start, 4);
  std::memcpy(&header[24], &rate, 4);
  std::memcpy(&header[28], &count, 4);
  AtomicFile out(path);
  out.stream().write(header.data(), std::streamsize(header.size()));
  out.stream().write(reinterpret_cast<const char*>(a.positions.data()),
                     std::streamsize(size_t(count) * a.vertex_count * 12));
  out.Commit();
}

}  // namespace mpca::io
