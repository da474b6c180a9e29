#include "codec/dec/dec_topology.h"

#include <draco/compression/decode.h>

#include "format/byte_reader.h"
#include "format/format_shared.h"

namespace mpca::dec {

mpca_status DecodeTopology(const uint8_t* payload, uint32_t size, uint32_t vertex_count,
                           uint32_t triangle_count, Memory& memory, uint32_t** out,
                           uint8_t* coder_out) {
  *out = nullptr;
  format::ByteReader in(payload, size);
  uint8_t coder = in.U8();
  if (!in.ok()) return MPCA_ERROR_TRUNCATED;
  if (coder_out) *coder_out = coder;
  if (coder == format::kTopologyNone) {
    if (triangle_count != 0 || in.remaining() != 0) return MPCA_ERROR_MALFORMED;
    *out = memory.Array<uint32_t>(1);
    return *out ? MPCA_OK : memory.status();
  }
  if (coder != format::kTopologyDracoSequential && coder != format::kTopologyDracoEdgebreaker)
    return MPCA_ERROR_MALFORMED;
  uint32_t draco_size = in.U32();
  const uint8_t* draco_bytes = in.Take(draco_size);
  if (!in.ok()) return MPCA_ERROR_TRUNCATED;
  if (in.remaining() != 0) return MPCA_ERROR_MALFORMED;

  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(draco_bytes), draco_size);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) return MPCA_ERROR_TOPOLOGY;
  const draco::Mesh& mesh = *decoded.value();
  if (mesh.num_faces() != triangle_count) return MPCA_ERROR_TOPOLOGY;

  const draco::PointAttribute* ids = nullptr;
  if (coder == format::kTopologyDracoEdgebreaker) {
    ids = mesh.GetNamedAttribute(draco::GeometryAttribute::POSITION);
    if (!ids || ids->data_type() != draco::DT_UINT32 || ids->num_components() != 1 ||
        ids->byte_stride() != sizeof(uint32_t))
      return MPCA_ERROR_TOPOLOGY;
  }
  uint32_t* indices = memory.Array<uint32_t>(uint64_t(triangle_count) * 3);
  if (!indices) return memory.status();
  *out = indices;
  for (uint32_t f = 0; f < triangle_count; ++f) {
    const draco::Mesh::Face& face = mesh.face(draco::FaceIndex(f));
    for (int c = 0; c < 3; ++c) {
      uint32_t v = face[c].value();
      if (ids) {
        if (v >= mesh.num_points()) return MPCA_ERROR_TOPOLOGY;
        draco::AttributeValueIndex value = ids->mapped_index(face[c]);
        if (value.value() >= ids->size()) return MPCA_ERROR_TOPOLOGY;
        ids->GetValue(value, &v);
      }
      if (v >= vertex_count) return MPCA_ERROR_TOPOLOGY;
      indices[3 * f + c] = v;
    }
  }
  return MPCA_OK;
}

}  // namespace mpca::dec
