#include "codec/enc_stream.h"

#include "format/container_writer.h"
#include "format/format_shared.h"

namespace mpca::enc {
namespace {
std::vector<uint8_t> ArrayPayload(const QuantizedArray& a, int level) {
  format::ByteWriter w;
  WriteQuantizedArray(w, a, level);
  return w.Take();
}
}  // namespace

std::vector<uint8_t> WriteStream(const StreamContents& c) {
  using namespace format;
  ContainerWriter file(kVersionMajor, kVersionMinor);
  ByteWriter head;
  head.U32(c.vertex_count);
  head.U32(c.frame_count);
  head.U32(c.triangle_count);
  head.F32(c.fps);
  head.U8(kMethodPca);
  head.U8(c.aligned ? kHeaderFlagAligned : 0);
  head.U16(0);
  head.U32(c.component_count);
  file.AddChunk(kChunkHeader, true, head.bytes());
  file.AddChunk(kChunkTopology, true, c.topology);
  if (c.aligned) file.AddChunk(kChunkAlignment, true, ArrayPayload(c.alignment, c.zstd_level));
  file.AddChunk(kChunkMean, true, ArrayPayload(c.mean, c.zstd_level));
  file.AddChunk(kChunkBases, true, ArrayPayload(c.bases, c.zstd_level));
  file.AddChunk(kChunkCoefficients, true, ArrayPayload(c.coefficients, c.zstd_level));
  if (!c.metadata.empty()) {
    ByteWriter meta;
    for (const auto& [key, value] : c.metadata) {
      meta.U16(uint16_t(key.size()));
      meta.String(key);
      meta.U32(uint32_t(value.size()));
      meta.String(value);
    }
    file.AddChunk(kChunkMetadata, false, meta.bytes());
  }
  return file.Finish();
}

}  // namespace mpca::enc
