// What every decode fuzz target does with an input: open it through the C
// API under limits a game might set, and if it opens, use every query and
// decode path. Sanitizers turn any bad access into a crash.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mpca/mpca.h"

namespace mpca::fuzz {

inline void DecodeEverything(const uint8_t* data, size_t size) {
  mpca_limits limits{};
  limits.max_vertices = 1u << 20;
  limits.max_frames = 1u << 16;
  limits.max_memory = uint64_t(256) << 20;
  mpca_decoder* d = nullptr;
  if (mpca_decoder_create(data, size, nullptr, &limits, &d) != MPCA_OK) return;
  mpca_info info;
  mpca_decoder_info(d, &info);
  std::vector<uint32_t> triangles(size_t(info.triangle_count) * 3);
  mpca_decoder_triangles(d, triangles.data(), triangles.size());
  for (uint32_t p = 0; p < info.part_count && p < 64; ++p) {
    mpca_part_info part;
    if (mpca_decoder_part(d, p, &part) != MPCA_OK) continue;
    std::vector<uint32_t> ids(part.vertex_count);
    mpca_decoder_part_vertices(d, p, ids.data(), ids.size());
  }
  std::vector<float> positions(size_t(info.vertex_count) * 3), normals(positions.size());
  const size_t bytes = positions.size() * sizeof(float);
  for (uint32_t f : {0u, info.frame_count / 2, info.frame_count - 1})
    mpca_decoder_decode_frame(d, f, positions.data(), 12, bytes);
  const double end = (info.frame_count - 1) / double(info.frames_per_second);
  mpca_decoder_decode_time(d, end * 0.37, positions.data(), 12, bytes);
  mpca_decoder_normals(d, positions.data(), 12, bytes, normals.data(), 12, bytes);
  mpca_decoder_destroy(d);
}

}  // namespace mpca::fuzz
