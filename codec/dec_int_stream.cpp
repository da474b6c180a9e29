#include "codec/dec_int_stream.h"

#include <cmath>
#include <zstd.h>

#include "format/format_shared.h"

namespace mpca::dec {
namespace {

struct Scratch {
  Memory& memory;
  void* p = nullptr;
  ~Scratch() { memory.Free(p); }
};

int32_t Unzigzag(uint32_t z) { return int32_t((z >> 1) ^ (~(z & 1) + 1)); }

}  // namespace

mpca_status DecodeQuantizedArray(format::ByteReader& in, uint32_t runs, uint32_t run_length,
                                 Memory& memory, float* out) {
  uint32_t stored_runs = in.U32();
  uint32_t stored_length = in.U32();
  if (!in.ok()) return MPCA_ERROR_TRUNCATED;
  if (stored_runs != runs || stored_length != run_length) return MPCA_ERROR_MALFORMED;
  const uint64_t count = uint64_t(runs) * run_length;

  // Steps: one finite, non-negative float per run. Checked against the bytes
  // left before anything is allocated.
  if (uint64_t(runs) * 4 > in.remaining()) return MPCA_ERROR_TRUNCATED;
  Scratch steps{memory};
  float* step = memory.Array<float>(runs);
  steps.p = step;
  if (!step) return memory.status();
  for (uint32_t r = 0; r < runs; ++r) {
    step[r] = in.F32();
    if (!std::isfinite(step[r]) || step[r] < 0) return MPCA_ERROR_MALFORMED;
  }

  uint8_t predictor = in.U8();
  uint8_t width = in.U8();
  uint32_t packed_size = in.U32();
  if (!in.ok()) return MPCA_ERROR_TRUNCATED;
  if (predictor > format::kPredictLinear || width > format::kMaxStreamWidth || width == 3)
    return MPCA_ERROR_MALFORMED;
  const uint8_t* packed = in.Take(packed_size);
  if (!packed && packed_size) return MPCA_ERROR_TRUNCATED;

  if (width == 0) {
    if (packed_size != 0) return MPCA_ERROR_MALFORMED;
    for (uint64_t i = 0; i < count; ++i) out[i] = 0.0f;
    return MPCA_OK;
  }
  // The zstd frame must declare exactly count * width bytes; a declared size
  // is also what stops a small frame from expanding into a memory bomb.
  const uint64_t raw_size = count * width;
  unsigned long long declared = ZSTD_getFrameContentSize(packed, packed_size);
  if (declared == ZSTD_CONTENTSIZE_ERROR || declared == ZSTD_CONTENTSIZE_UNKNOWN)
    return MPCA_ERROR_ENTROPY;
  if (declared != raw_size) return MPCA_ERROR_MALFORMED;
  Scratch planes{memory};
  uint8_t* raw = memory.Array<uint8_t>(raw_size);
  planes.p = raw;
  if (!raw) return memory.status();
  size_t got = ZSTD_decompress(raw, size_t(raw_size), packed, packed_size);
  if (ZSTD_isError(got) || got != raw_size) return MPCA_ERROR_ENTROPY;

  for (uint32_t r = 0; r < runs; ++r) {
    // Wrapping arithmetic: a hostile stream cannot overflow.
    uint32_t previous = 0, before = 0;
    for (uint32_t i = 0; i < run_length; ++i) {
      uint64_t index = uint64_t(r) * run_length + i;
      uint32_t z = 0;
      for (uint32_t b = 0; b < width; ++b) z |= uint32_t(raw[b * count + index]) << (8 * b);
      uint32_t value = uint32_t(Unzigzag(z));
      if (predictor == format::kPredictDelta) value += previous;
      else if (predictor == format::kPredictLinear) value += i >= 2 ? 2 * previous - before : previous;
      before = previous;
      previous = value;
      out[index] = float(int32_t(value)) * step[r];
    }
  }
  return MPCA_OK;
}

}  // namespace mpca::dec
