#include "codec/enc/enc_topology.h"

#include <algorithm>
#include <array>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <stdexcept>

#include "codec/dec/dec_topology.h"
#include "format/byte_writer.h"
#include "format/format_shared.h"

namespace mpca::enc {
namespace {

std::unique_ptr<draco::Mesh> BuildMesh(const std::vector<uint32_t>& triangles, uint32_t n) {
  auto mesh = std::make_unique<draco::Mesh>();
  mesh->set_num_points(n);
  // The only attribute is each point's input vertex id, stored as a
  // one-component uint32 POSITION: Edgebreaker builds its corner table from
  // POSITION (with no POSITION it sees every face as degenerate), and the ids
  // are the remap back to input order.
  draco::GeometryAttribute ids;
  ids.Init(draco::GeometryAttribute::POSITION, nullptr, 1, draco::DT_UINT32, false, sizeof(uint32_t), 0);
  int att = mesh->AddAttribute(ids, true, n);
  for (uint32_t i = 0; i < n; ++i) mesh->attribute(att)->SetAttributeValue(draco::AttributeValueIndex(i), &i);
  for (size_t t = 0; t < triangles.size(); t += 3)
    mesh->AddFace({draco::PointIndex(triangles[t]), draco::PointIndex(triangles[t + 1]),
                   draco::PointIndex(triangles[t + 2])});
  return mesh;
}

std::vector<uint8_t> Payload(uint8_t coder, const draco::EncoderBuffer& buffer) {
  format::ByteWriter w;
  w.U8(coder);
  w.U32(uint32_t(buffer.size()));
  w.Bytes(buffer.data(), buffer.size());
  return w.Take();
}

bool RoundTrips(const std::vector<uint8_t>& payload, const std::vector<uint32_t>& triangles, uint32_t n) {
  dec::Memory memory(nullptr, UINT64_MAX);
  uint32_t* indices = nullptr;
  mpca_status s = dec::DecodeTopology(payload.data(), uint32_t(payload.size()), n,
                                      uint32_t(triangles.size() / 3), memory, &indices, nullptr);
  std::vector<uint32_t> decoded;
  if (s == MPCA_OK) decoded.assign(indices, indices + triangles.size());
  memory.Free(indices);
  return s == MPCA_OK && CanonicalTriangles(decoded) == CanonicalTriangles(triangles);
}

}  // namespace

std::vector<uint32_t> CanonicalTriangles(const std::vector<uint32_t>& tri) {
  std::vector<std::array<uint32_t, 3>> t(tri.size() / 3);
  for (size_t i = 0; i < t.size(); ++i) {
    std::array<uint32_t, 3> f{tri[3 * i], tri[3 * i + 1], tri[3 * i + 2]};
    int m = f[0] <= f[1] && f[0] <= f[2] ? 0 : f[1] <= f[2] ? 1 : 2;
    t[i] = {f[size_t(m)], f[size_t((m + 1) % 3)], f[size_t((m + 2) % 3)]};
  }
  std::sort(t.begin(), t.end());
  std::vector<uint32_t> out;
  out.reserve(tri.size());
  for (const auto& f : t) out.insert(out.end(), f.begin(), f.end());
  return out;
}

TopologyChoice EncodeTopology(const std::vector<uint32_t>& triangles, uint32_t n) {
  TopologyChoice choice;
  if (triangles.empty()) {
    choice.coder = format::kTopologyNone;
    choice.payload = {format::kTopologyNone};
    return choice;
  }
  auto mesh = BuildMesh(triangles, n);
  draco::Encoder encoder;
  draco::EncoderBuffer sequential;
  encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
  if (!encoder.EncodeMeshToBuffer(*mesh, &sequential).ok())
    throw std::runtime_error("Draco could not encode the connectivity");
  choice.payload = Payload(format::kTopologyDracoSequential, sequential);
  choice.coder = format::kTopologyDracoSequential;
  choice.sequential_bytes = choice.payload.size();
  if (!RoundTrips(choice.payload, triangles, n))
    throw std::runtime_error("Draco's sequential coder did not reproduce the triangles");

  draco::EncoderBuffer edgebreaker;
  encoder.SetEncodingMethod(draco::MESH_EDGEBREAKER_ENCODING);
  encoder.SetSpeedOptions(0, 0);
  if (encoder.EncodeMeshToBuffer(*mesh, &edgebreaker).ok()) {
    std::vector<uint8_t> payload = Payload(format::kTopologyDracoEdgebreaker, edgebreaker);
    if (RoundTrips(payload, triangles, n)) {
      choice.edgebreaker_bytes = payload.size();
      if (payload.size() < choice.payload.size()) {
        choice.payload = std::move(payload);
        choice.coder = format::kTopologyDracoEdgebreaker;
      }
    }
  }
  return choice;
}

}  // namespace mpca::enc
