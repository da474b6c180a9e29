#include "codec/dec/dec_int_stream.h"

#include <cmath>
// ZSTD_customMem and ZSTD_createDCtx_advanced: zstd's decompression
// context comes from the caller's allocator and counts against the limit
// (exported by the shared libzstd 1.5 too).
#define ZSTD_STATIC_LINKING_ONLY
#include <zstd.h>

#include "codec/common/map_reference.h"
#include "codec/common/mesh_neighbours.h"
#include "codec/dec/dec_rans.h"
#include "format/format_shared.h"

namespace mpca::dec {
namespace {

void* ZstdAlloc(void* opaque, size_t size) { return static_cast<Memory*>(opaque)->Raw(size); }
void ZstdFree(void* opaque, void* p) { static_cast<Memory*>(opaque)->Free(p); }

struct Scratch {
  Memory& memory;
  void* p = nullptr;
  ~Scratch() { memory.Free(p); }
};

int32_t Unzigzag(uint32_t z) { return int32_t((z >> 1) ^ (~(z & 1) + 1)); }

// Where an array's parts lie, every size checked against the bytes and
// the zstd frame's declared size, nothing allocated.
struct Layout {
  const uint8_t* steps = nullptr;  // runs little-endian floats
  uint8_t predictor = 0, width = 0;
  const uint8_t* packed = nullptr;
  uint32_t packed_size = 0;
};

mpca_status ReadLayout(format::ByteReader& in, uint32_t runs, uint32_t run_length, const ArrayRules& rules,
                       Layout* l) {
  uint32_t stored_runs = in.U32();
  uint32_t stored_length = in.U32();
  if (!in.ok()) return MPCA_ERROR_TRUNCATED;
  if (stored_runs != runs || stored_length != run_length) return MPCA_ERROR_MALFORMED;
  if (uint64_t(runs) * 4 > in.remaining()) return MPCA_ERROR_TRUNCATED;
  l->steps = in.Take(size_t(runs) * 4);
  l->predictor = in.U8();
  l->width = in.U8();
  l->packed_size = in.U32();
  if (!in.ok()) return MPCA_ERROR_TRUNCATED;
  const uint8_t max_predictor = !rules.mesh    ? format::kPredictLinear
                                : rules.welded ? format::kPredictWelded
                                               : format::kPredictMesh;
  const bool width_ok = (l->width <= format::kMaxStreamWidth && l->width != 3) ||
                        (rules.rans && l->width == format::kWidthRans);
  if (l->predictor > max_predictor || !width_ok) return MPCA_ERROR_MALFORMED;
  l->packed = in.Take(l->packed_size);
  if (!l->packed && l->packed_size) return MPCA_ERROR_TRUNCATED;
  if (l->width == 0) return l->packed_size == 0 ? MPCA_OK : MPCA_ERROR_MALFORMED;
  // Width 8: the rANS payload is examined only as it is decoded (ENTROPY).
  if (l->width == format::kWidthRans) return MPCA_OK;
  // The zstd frame must declare exactly count * width bytes; a declared size
  // is also what stops a small frame from expanding into a memory bomb.
  unsigned long long declared = ZSTD_getFrameContentSize(l->packed, l->packed_size);
  if (declared == ZSTD_CONTENTSIZE_ERROR) return MPCA_ERROR_ENTROPY;  // not a zstd frame
  // spec 4.1: the content size MUST be declared, and `packed` is exactly one
  // frame (no skippable or empty frames after it).
  if (declared == ZSTD_CONTENTSIZE_UNKNOWN) return MPCA_ERROR_MALFORMED;
  if (declared != uint64_t(runs) * run_length * l->width) return MPCA_ERROR_MALFORMED;
  const size_t frame = ZSTD_findFrameCompressedSize(l->packed, l->packed_size);
  if (ZSTD_isError(frame)) return MPCA_ERROR_ENTROPY;
  if (frame != l->packed_size) return MPCA_ERROR_MALFORMED;
  return MPCA_OK;
}

// Values from the residuals' zigzag codes (code(index) for element
// index) by the array's predictor, plus a referenced run's prediction,
// times the run's step.
template <class Code>
mpca_status Reconstruct(uint32_t runs, uint32_t run_length, uint8_t predictor, const MeshLists* mesh,
                        const float* step, const RunReference* reference, const IntegerOutput* integers,
                        Memory& memory, float* out, Code code) {
  if (predictor == format::kPredictMesh || predictor == format::kPredictWelded) {
    // A run's decoded integers, which later elements' predictions average.
    Scratch run_values{memory};
    int32_t* values = memory.Array<int32_t>(run_length);
    run_values.p = values;
    if (!values) return memory.status();
    // Predictor 4 on a part with twins: copies take their representative's
    // value, the rest average their welded lists. Without twins it is 3.
    const bool welded = predictor == format::kPredictWelded && mesh->representative;
    const uint32_t* rep = welded ? mesh->representative : nullptr;
    const uint32_t* offsets = welded ? mesh->welded_offsets : mesh->offsets;
    const uint32_t* indices = welded ? mesh->welded_indices : mesh->indices;
    for (uint32_t r = 0; r < runs; ++r) {
      uint32_t previous = 0;
      for (uint32_t i = 0; i < run_length; ++i) {
        const uint64_t index = uint64_t(r) * run_length + i;
        const uint32_t value =
            uint32_t(Unzigzag(code(index))) + ElementPrediction(values, rep, offsets, indices, i, previous);
        values[i] = int32_t(value);
        previous = value;
        out[index] = float(int32_t(value)) * step[r];
      }
    }
    return MPCA_OK;
  }
  for (uint32_t r = 0; r < runs; ++r) {
    // Wrapping arithmetic: a hostile stream cannot overflow.
    uint32_t previous = 0, before = 0;
    const bool referenced = reference && (reference->mask >> r & 1u);
    for (uint32_t i = 0; i < run_length; ++i) {
      uint64_t index = uint64_t(r) * run_length + i;
      uint32_t value = uint32_t(Unzigzag(code(index)));
      if (predictor == format::kPredictDelta) value += previous;
      else if (predictor == format::kPredictLinear) value += i >= 2 ? 2 * previous - before : previous;
      before = previous;
      previous = value;  // the time predictor runs over the stored values
      if (referenced) value += uint32_t(MapReferencePrediction(reference->values[index], reference->steps[r], step[r]));
      if (integers) integers->values[index] = int32_t(value);
      out[index] = float(int32_t(value)) * step[r];
    }
  }
  return MPCA_OK;
}

}  // namespace

mpca_status CheckQuantizedArray(format::ByteReader in, uint32_t runs, uint32_t run_length, const ArrayRules& rules) {
  Layout layout;
  return ReadLayout(in, runs, run_length, rules, &layout);
}

mpca_status DecodeQuantizedArray(format::ByteReader& in, uint32_t runs, uint32_t run_length,
                                 Memory& memory, float* out, const MeshLists* mesh, bool rans,
                                 const RunReference* reference, const IntegerOutput* integers,
                                 RansHistory* history) {
  if ((reference || integers) && mesh) return MPCA_ERROR_MALFORMED;  // only PALN arrays reference (a caller's error)
  Layout l;
  if (mpca_status s = ReadLayout(in, runs, run_length, {mesh != nullptr, rans, mesh && mesh->welded}, &l);
      s != MPCA_OK)
    return s;
  const uint64_t count = uint64_t(runs) * run_length;
  Scratch steps{memory};
  float* step = memory.Array<float>(runs);
  steps.p = step;
  if (!step) return memory.status();
  format::ByteReader step_in(l.steps, size_t(runs) * 4);
  for (uint32_t r = 0; r < runs; ++r) {
    step[r] = step_in.F32();
    if (!std::isfinite(step[r]) || step[r] < 0) return MPCA_ERROR_MALFORMED;
  }
  if (integers)
    for (uint32_t r = 0; r < runs; ++r) integers->steps[r] = step[r];
  if (l.width == 0) {
    // Every stored value is 0 (a referenced run is its prediction alone).
    return Reconstruct(runs, run_length, format::kPredictNone, nullptr, step, reference, integers, memory, out,
                       [](uint64_t) { return 0u; });
  }
  const uint8_t width = l.width, predictor = l.predictor;
  // Width 8 decodes to one u32 code per element; widths 1 to 4 to zstd
  // byte planes (spec section 3).
  if (width == format::kWidthRans) {
    Scratch scratch{memory};
    uint32_t* codes = memory.Array<uint32_t>(count);
    scratch.p = codes;
    if (!codes) return memory.status();
    if (mpca_status s = RansUnpack(l.packed, l.packed_size, runs, run_length, memory, codes, history);
        s != MPCA_OK)
      return s;
    return Reconstruct(runs, run_length, predictor, mesh, step, reference, integers, memory, out,
                       [codes](uint64_t index) { return codes[index]; });
  }
  const uint64_t raw_size = count * width;
  Scratch planes{memory};
  uint8_t* raw = memory.Array<uint8_t>(raw_size);
  planes.p = raw;
  if (!raw) return memory.status();
  const ZSTD_customMem hook = {ZstdAlloc, ZstdFree, &memory};
  ZSTD_DCtx* zstd = ZSTD_createDCtx_advanced(hook);
  if (!zstd) return memory.status() != MPCA_OK ? memory.status() : MPCA_ERROR_OUT_OF_MEMORY;
  const size_t got = ZSTD_decompressDCtx(zstd, raw, size_t(raw_size), l.packed, l.packed_size);
  ZSTD_freeDCtx(zstd);
  if (ZSTD_isError(got) || got != raw_size) return MPCA_ERROR_ENTROPY;
  return Reconstruct(runs, run_length, predictor, mesh, step, reference, integers, memory, out,
                     [raw, width, count](uint64_t index) {
    uint32_t z = 0;
    for (uint32_t b = 0; b < width; ++b) z |= uint32_t(raw[b * count + index]) << (8 * b);
    return z;
  });
}

}  // namespace mpca::dec
