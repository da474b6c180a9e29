#include "tests/chunk_edit.h"

#include "format/crc32.h"
#include "format/format_shared.h"

namespace mpca::test {
namespace {
uint32_t Le32(const uint8_t* p) { return p[0] | p[1] << 8 | p[2] << 16 | uint32_t(p[3]) << 24; }
void Put32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}
}  // namespace

RawFile SplitChunks(const uint8_t* data, size_t size) {
  RawFile file;
  const size_t header = size < format::kFileHeaderSize ? size : format::kFileHeaderSize;
  file.header.assign(data, data + header);
  size_t at = header;
  const size_t framing = format::kChunkHeaderSize + format::kChunkTrailerSize;
  while (size - at >= framing) {
    const uint32_t length = Le32(data + at + 4);
    if (length > size - at - framing) break;
    RawChunk c;
    c.type = Le32(data + at);
    c.flags = data[at + 8];
    c.payload.assign(data + at + format::kChunkHeaderSize, data + at + format::kChunkHeaderSize + length);
    file.chunks.push_back(std::move(c));
    at += framing + length;
  }
  file.tail.assign(data + at, data + size);
  return file;
}

std::vector<uint8_t> JoinChunks(const RawFile& file) {
  std::vector<uint8_t> out = file.header;
  for (const RawChunk& c : file.chunks) {
    const size_t start = out.size();
    Put32(out, c.type);
    Put32(out, uint32_t(c.payload.size()));
    out.push_back(c.flags);
    out.insert(out.end(), c.payload.begin(), c.payload.end());
    Put32(out, format::Crc32(out.data() + start, out.size() - start));
  }
  out.insert(out.end(), file.tail.begin(), file.tail.end());
  return out;
}

int FindChunk(const RawFile& file, uint32_t type) {
  for (size_t i = 0; i < file.chunks.size(); ++i)
    if (file.chunks[i].type == type) return int(i);
  return -1;
}

}  // namespace mpca::test
