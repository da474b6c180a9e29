// Encode -> decode on animations built from the input: a small grid mesh
// whose vertices move by amounts read from the bytes. Checks what a user
// relies on: the encoder either refuses with mpca::Error or writes a file
// that decodes to the same vertex count, frames and triangle set (Edgebreaker
// keeps each triangle and its winding, not face order); and the same
// input always gives the same bytes (tools stay pure functions of input).
#include <cmath>
#include <cstdlib>

#include "codec/enc/decode_animation.h"
#include "codec/enc/enc_topology.h"
#include "codec/common/metrics.h"
#include "codec/enc/encoder.h"
#include "corpus/generator.h"

namespace {

mpca::Animation Build(const uint8_t* data, size_t size) {
  mpca::Animation a;
  // Small on purpose (at most 25 vertices, 6 frames): each input runs the
  // whole encoder twice, and a campaign needs 10^6 of them.
  const uint32_t side = 2 + data[0] % 4, frames = 1 + data[1] % 6;
  a.vertex_count = side * side;
  a.frame_count = frames;
  a.triangles = mpca::corpus::GridTriangles(side);
  // Scale from 1e-6 to 1e6: relative precision must not depend on units.
  const float scale = float(std::pow(10.0, int(data[2] % 13) - 6));
  size_t at = 4;
  for (uint32_t f = 0; f < frames; ++f)
    for (uint32_t v = 0; v < a.vertex_count; ++v) {
      const float base[3] = {float(v % side), float(v / side), 0.0f};
      for (int c = 0; c < 3; ++c) {
        const int8_t wiggle = at < size ? int8_t(data[at++]) : 0;
        a.positions.push_back(scale * (base[c] + wiggle / 32.0f));
      }
    }
  return a;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  const mpca::Animation a = Build(data, size);
  mpca::EncodeOptions options;
  options.method = data[3] & 1 ? mpca::Method::kMotion : mpca::Method::kPca;
  options.target_error = 0.1 + (data[3] >> 1) % 20 * 0.1;
  options.align = (data[3] & 0x80) == 0 ? mpca::Alignment::kAffine : mpca::Alignment::kNone;
  options.threads = 1;  // thread-count independence is codec_test's; here, speed
  std::vector<uint8_t> first;
  bool met = false;
  try {
    const mpca::EncodeResult r = mpca::Encode(a, options);
    first = r.bytes;
    met = r.target_met;
  } catch (const mpca::Error&) {
    return 0;  // refused with a message
  }
  // K is never forced here, so a file meeting the target always exists.
  if (!met) std::abort();
  if (mpca::Encode(a, options).bytes != first) std::abort();  // not deterministic
  const mpca::Animation back = mpca::DecodeAnimation(first, "fuzz");
  if (back.vertex_count != a.vertex_count || back.frame_count != a.frame_count || 
      mpca::enc::CanonicalTriangles(back.triangles) != mpca::enc::CanonicalTriangles(a.triangles))
    std::abort();
  // The target holds on the decoded file, measured here (not the encoder's report).
  if (mpca::MeasureError(a, back.positions.data()).kg_percent > options.target_error) std::abort();
  return 0;
}
