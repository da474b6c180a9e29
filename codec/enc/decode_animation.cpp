#include "codec/enc/decode_animation.h"

#include <memory>

#include "codec/enc/enc_memory.h"
#include "mpca/mpca.h"

namespace mpca {

Animation DecodeAnimation(const std::vector<uint8_t>& bytes, const std::string& name, uint32_t first,
                          uint32_t count) {
  mpca_decoder* raw = nullptr;
  mpca_status s = mpca_decoder_create(bytes.data(), bytes.size(), nullptr, nullptr, &raw);
  if (s != MPCA_OK) throw Error(name + ": " + mpca_status_string(s));
  std::unique_ptr<mpca_decoder, void (*)(mpca_decoder*)> decoder(raw, mpca_decoder_destroy);
  mpca_info info;
  mpca_decoder_info(decoder.get(), &info);
  Animation a;
  a.vertex_count = info.vertex_count;
  if (count == 0 && first < info.frame_count) count = info.frame_count - first;
  if (first >= info.frame_count || count > info.frame_count - first)
    throw Error(name + ": frames " + std::to_string(first) + ":" + std::to_string(uint64_t(first) + count) +
                " are outside the file's " + std::to_string(info.frame_count) + " frames");
  a.frame_count = count;
  a.fps = info.frames_per_second;
  a.source = name;
  a.triangles.resize(size_t(info.triangle_count) * 3);
  mpca_decoder_triangles(decoder.get(), a.triangles.data(), a.triangles.size());
  enc::ResizeWithHugePages(a.positions, size_t(a.vertex_count) * a.frame_count * 3);
  const size_t frame_bytes = size_t(a.vertex_count) * 12;
  for (uint32_t f = 0; f < a.frame_count; ++f) {
    s = mpca_decoder_decode_frame(decoder.get(), first + f, a.Frame(f), 12, frame_bytes);
    if (s != MPCA_OK) throw Error(name + ": frame " + std::to_string(first + f) + ": " + mpca_status_string(s));
  }
  return a;
}

}  // namespace mpca
