#include "codec/enc/enc_int_stream.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <algorithm>
#include <memory>
#include <zstd.h>

#include "codec/common/mesh_neighbours.h"
#include "codec/enc/enc_rans.h"
#include "format/format_shared.h"

namespace mpca::enc {
namespace {

uint32_t Zigzag(int32_t v) { return (uint32_t(v) << 1) ^ uint32_t(v >> 31); }

// Per-thread scratch is kept between calls only up to this many values
// (16 MiB of int32): a large clip's largest arrays would otherwise stay
// allocated on the caller's thread after its encode returns.
constexpr size_t kKeptScratch = size_t(1) << 22;

void TrimScratch(std::vector<int32_t>* v) {
  if (v->capacity() > kKeptScratch) std::vector<int32_t>().swap(*v);
}

// Residuals of predictor 1 (delta) or 2 (linear) into `out` (resized), in
// run order, wrapping as the decoder does (spec section 3).
void TimeResiduals(const QuantizedArray& a, uint8_t predictor, std::vector<int32_t>* out) {
  out->resize(a.values.size());
  int32_t* r = out->data();
  for (uint32_t run = 0; run < a.runs; ++run) {
    const int32_t* values = a.values.data() + size_t(run) * a.run_length;
    int32_t* residuals = r + size_t(run) * a.run_length;
    uint32_t previous = 0, before = 0;  // wraps as the decoder does
    for (uint32_t i = 0; i < a.run_length; ++i) {
      uint32_t prediction = previous;
      if (predictor == format::kPredictLinear && i >= 2) prediction = 2 * previous - before;
      residuals[i] = int32_t(uint32_t(values[i]) - prediction);
      before = previous;
      previous = uint32_t(values[i]);
    }
  }
}

std::vector<int32_t> Residuals(const QuantizedArray& a, uint8_t predictor, const MeshElements* mesh = nullptr) {
  if (predictor == format::kPredictNone) return a.values;
  std::vector<int32_t> r(a.values.size());
  if (predictor == format::kPredictMesh || predictor == format::kPredictWelded) {
    const bool welded = predictor == format::kPredictWelded;
    const uint32_t* offsets = welded ? mesh->welded_offsets.data() : mesh->offsets.data();
    const uint32_t* indices = welded ? mesh->welded_indices.data() : mesh->indices.data();
    const uint32_t* rep = welded ? mesh->representative.data() : nullptr;
    for (uint32_t run = 0; run < a.runs; ++run) {
      const int32_t* values = a.values.data() + size_t(run) * a.run_length;
      uint32_t previous = 0;
      for (uint32_t j = 0; j < a.run_length; ++j) {
        const uint32_t prediction = ElementPrediction(values, rep, offsets, indices, j, previous);
        r[size_t(run) * a.run_length + j] = int32_t(uint32_t(values[j]) - prediction);
        previous = uint32_t(values[j]);
      }
    }
    return r;
  }
  TimeResiduals(a, predictor, &r);
  return r;
}

std::vector<uint8_t> Pack(const std::vector<int32_t>& residuals, uint8_t* width_out, int level) {
  uint32_t max_z = 0;
  for (int32_t v : residuals) max_z = std::max(max_z, Zigzag(v));
  const uint8_t width = max_z == 0 ? 0 : max_z < 0x100 ? 1 : max_z < 0x10000 ? 2 : 4;
  *width_out = width;
  if (width == 0) return {};
  const size_t n = residuals.size();
  std::vector<uint8_t> planes(n * width);
  for (size_t i = 0; i < n; ++i) {
    uint32_t z = Zigzag(residuals[i]);
    for (uint8_t b = 0; b < width; ++b) planes[b * n + i] = uint8_t(z >> (8 * b));
  }
  std::vector<uint8_t> packed(ZSTD_compressBound(planes.size()));
  // One context per thread, reused: ZSTD_compress would create and clear a
  // fresh one per array, which was a third of the encoder's time on small
  // meshes (the fuzz round trip). Same parameters, so the same bytes.
  struct ContextDeleter {
    void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
  };
  thread_local std::unique_ptr<ZSTD_CCtx, ContextDeleter> context(ZSTD_createCCtx());
  if (!context) throw std::runtime_error("zstd: cannot create a compression context");
  size_t size = ZSTD_compressCCtx(context.get(), packed.data(), packed.size(), planes.data(), planes.size(), level);
  if (ZSTD_isError(size)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(size));
  packed.resize(size);
  return packed;
}

// Sorts `v` ascending, as std::sort would, by four byte-wise counting
// passes (the sign bit flipped so that negative values come first): the
// entropy of spread arrays sorts a few hundred values at a time, where
// std::sort's mispredicted comparisons were a fortieth of a default encode.
void RadixSort(std::vector<int32_t>& v) {
  if (v.size() < 2) return;
  thread_local std::vector<uint32_t> keys, spare;
  keys.resize(v.size());
  spare.resize(v.size());
  for (size_t i = 0; i < v.size(); ++i) keys[i] = uint32_t(v[i]) ^ 0x80000000u;
  for (int shift = 0; shift < 32; shift += 8) {
    size_t start[257] = {0};
    for (uint32_t k : keys) ++start[((k >> shift) & 0xFF) + 1];
    if (start[((keys[0] >> shift) & 0xFF) + 1] == keys.size()) continue;  // one byte value: the order stands
    for (int b = 0; b < 256; ++b) start[b + 1] += start[b];
    for (uint32_t k : keys) spare[start[(k >> shift) & 0xFF]++] = k;
    keys.swap(spare);
  }
  for (size_t i = 0; i < v.size(); ++i) v[i] = int32_t(keys[i] ^ 0x80000000u);
}

double Entropy(const int32_t* values, size_t count) {
  // Zero-order entropy from the count of each value, summed in increasing
  // value order (so the figure, and every choice made from it, is the same
  // however the counts are found). Small magnitudes, nearly all of them,
  // are counted in a table; the rest, and short arrays, by sorting. The
  // sort alone took 28 % of a single-pass encode of chickenCrossing.
  constexpr int32_t kRange = 4096;
  const int32_t* const begin = values;
  const int32_t* const end = values + count;
  const double n = double(count);
  double bits = 0;
  size_t symbols = 0;
  auto add = [&](size_t count) {
    bits -= double(count) * std::log2(double(count) / n);
    ++symbols;
  };
  auto add_sorted = [&](const std::vector<int32_t>& sorted) {
    for (size_t i = 0; i < sorted.size();) {
      size_t j = i + 1;
      while (j < sorted.size() && sorted[j] == sorted[i]) ++j;
      add(j - i);
      i = j;
    }
  };
  // Scratch kept per thread: the rate search estimates arrays by the
  // thousand, and a fresh vector each time was a tenth of its cost.
  thread_local std::vector<int32_t> sorted, below, above;
  // A table pass costs the span of values; sorting costs the count. Sort
  // only when the values are spread far apart: short arrays of small values,
  // which the rate search estimates by the thousand on small meshes, are
  // counted in the table too (sorting them was a third of a fuzz round trip).
  // The extremes in a loop the compiler vectorizes (std::minmax_element's
  // branches were a third of this function's time in the rate search).
  int32_t min = INT32_MAX, max = INT32_MIN;
  for (const int32_t* v = begin; v != end; ++v) {
    min = *v < min ? *v : min;
    max = *v > max ? *v : max;
  }
  int64_t span = 0;
  if (count > 0) span = int64_t(std::min(max, kRange)) - int64_t(std::max(min, -kRange));
  if (span > 4 * int64_t(count) + 64) {
    sorted.assign(begin, end);
    RadixSort(sorted);
    add_sorted(sorted);
    return bits + 16.0 * double(symbols);  // a rough price for the symbol table
  }
  thread_local std::vector<uint32_t> table(2 * kRange + 1, 0);
  below.clear();
  above.clear();
  // The table's occupied span, from the extremes (empty when every value
  // lies outside it: lo > hi).
  const int32_t lo = std::max(min, -kRange), hi = std::min(max, kRange);
  uint32_t* counts = table.data() + kRange;
  for (const int32_t* p = begin; p != end; ++p) {
    const int32_t v = *p;
    if (v < -kRange) {
      below.push_back(v);
    } else if (v > kRange) {
      above.push_back(v);
    } else {
      ++counts[v];
    }
  }
  std::sort(below.begin(), below.end());
  std::sort(above.begin(), above.end());
  add_sorted(below);
  for (int32_t v = lo; v <= hi; ++v) {
    uint32_t& count = table[size_t(v + kRange)];
    if (count) add(count);
    count = 0;  // left clear for the next call
  }
  add_sorted(above);
  TrimScratch(&below);
  TrimScratch(&above);
  return bits + 16.0 * double(symbols);  // a rough price for the symbol table
}

}  // namespace

int32_t QuantizeValue(double value, double step) {
  if (!(step > 0)) return 0;
  double q = std::nearbyint(value / step);
  if (q > 2147483647.0) return INT32_MAX;
  if (q < -2147483647.0) return -INT32_MAX;
  return int32_t(q);
}

MeshAdjacency AdjacencyOf(const std::vector<uint32_t>& triangles, uint32_t vertex_count) {
  const uint64_t triangle_count = triangles.size() / 3;
  MeshAdjacency m;
  m.offsets.resize(size_t(vertex_count) + 1);
  m.indices.resize(AdjacencySlots(triangle_count));
  std::vector<uint32_t> cursor(vertex_count);
  BuildAdjacency(triangles.data(), triangle_count, vertex_count, m.offsets.data(), m.indices.data(), cursor.data());
  m.indices.resize(m.offsets[vertex_count]);
  return m;
}

namespace {

// Each input vertex's element in a part's list of `vertices`, kNotInList
// for those outside; empty when the list is every vertex in input order
// (`vertices` null), where the element is the vertex.
std::vector<uint32_t> LocalElements(const std::vector<uint32_t>* vertices, uint32_t vertex_count) {
  std::vector<uint32_t> local;
  if (vertices) {
    local.assign(vertex_count, kNotInList);
    for (uint32_t j = 0; j < uint32_t(vertices->size()); ++j) local[(*vertices)[j]] = j;
  }
  return local;
}

}  // namespace

MeshElements ElementsOf(const MeshAdjacency& adjacency, const std::vector<uint32_t>* vertices, uint32_t vertex_count) {
  const uint32_t count = vertices ? uint32_t(vertices->size()) : vertex_count;
  const std::vector<uint32_t> local = LocalElements(vertices, vertex_count);
  const uint32_t* ids = vertices ? vertices->data() : nullptr;
  const uint32_t* map = vertices ? local.data() : nullptr;
  MeshElements e;
  e.work = PartListWork(adjacency.offsets.data(), ids, count);
  e.offsets.resize(size_t(count) + 1);
  BuildEarlierNeighbours(adjacency.offsets.data(), adjacency.indices.data(), ids, map, count, e.offsets.data(), nullptr);
  e.indices.resize(e.offsets[count]);
  BuildEarlierNeighbours(adjacency.offsets.data(), adjacency.indices.data(), ids, map, count, e.offsets.data(),
                         e.indices.data());
  return e;
}

std::vector<uint32_t> TwinsOf(const QuantizedArray& mean, const QuantizedArray& bases) {
  const uint32_t n = mean.run_length;
  if (bases.run_length != n && bases.runs) throw std::logic_error("mean and bases of different parts");
  // Elements sorted by their values in every run (ties by index), so that
  // equal ones lie side by side: each then takes the one before it.
  auto value = [&](uint32_t j, uint32_t r) {
    return r < mean.runs ? mean.values[size_t(r) * n + j] : bases.values[size_t(r - mean.runs) * n + j];
  };
  const uint32_t runs = mean.runs + bases.runs;
  std::vector<uint32_t> order(n);
  for (uint32_t j = 0; j < n; ++j) order[j] = j;
  auto less = [&](uint32_t x, uint32_t y) {
    for (uint32_t r = 0; r < runs; ++r)
      if (value(x, r) != value(y, r)) return value(x, r) < value(y, r);
    return x < y;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<uint32_t> twins(n, 0);
  for (uint32_t i = 1; i < n; ++i) {
    const uint32_t x = order[i - 1], y = order[i];
    bool same = true;
    for (uint32_t r = 0; same && r < runs; ++r) same = value(x, r) == value(y, r);
    if (same) twins[y] = y - x;
  }
  return twins;
}

uint64_t AddTwins(const MeshAdjacency& adjacency, const std::vector<uint32_t>* vertices, uint32_t vertex_count,
                  const std::vector<uint32_t>& twins, MeshElements* e) {
  const uint32_t count = uint32_t(twins.size());
  if (std::all_of(twins.begin(), twins.end(), [](uint32_t t) { return t == 0; })) return 0;
  const std::vector<uint32_t> local = LocalElements(vertices, vertex_count);
  const uint32_t* ids = vertices ? vertices->data() : nullptr;
  const uint32_t* map = vertices ? local.data() : nullptr;
  e->representative.resize(count);
  Representatives(twins.data(), count, e->representative.data());
  std::vector<uint32_t> member_offsets(size_t(count) + 1), members(count), stamp(count);
  GroupMembers(e->representative.data(), count, member_offsets.data(), members.data());
  e->welded_offsets.resize(size_t(count) + 1);
  auto build = [&](uint32_t* list) {
    BuildWeldedNeighbours(adjacency.offsets.data(), adjacency.indices.data(), ids, map, e->representative.data(),
                          member_offsets.data(), members.data(), count, stamp.data(), e->welded_offsets.data(), list);
  };
  build(nullptr);  // sizes the lists
  e->welded_indices.resize(e->welded_offsets[count]);
  build(e->welded_indices.data());
  return PartListWork(adjacency.offsets.data(), ids, count);
}

// Arrays of at most this many values have every predictor compressed in
// the trial, not only the two of least entropy (see the trial below).
constexpr size_t kTryEveryPredictorUpTo = 65536;

uint8_t WriteQuantizedArray(format::ByteWriter& out, const QuantizedArray& a, int level, uint8_t max_predictor,
                            const MeshElements* mesh, size_t* saved, bool rans, bool* rans_used,
                            RansHistory* history) {
  if (a.steps.size() != a.runs || a.values.size() != size_t(a.runs) * a.run_length)
    throw std::logic_error("quantized array shape mismatch");
  if (mesh && mesh->offsets.size() != size_t(a.run_length) + 1)
    throw std::logic_error("mesh elements do not match the array");
  out.U32(a.runs);
  out.U32(a.run_length);
  for (float s : a.steps) out.F32(s);
  // The two predictors of least estimated entropy (on small arrays, every
  // predictor) are compressed at a fast zstd level, the least one is also
  // coded with width 8 when `rans`, and the smallest wins (zstd's matches
  // can reverse an entropy ranking); at `level` the best zstd candidate is
  // compressed again (below: which winners it may replace).
  // Each predictor's residuals are made once and reused by the estimate,
  // the trials and the final compression; at a fast level the trial's
  // bytes are the final ones.
  std::vector<std::pair<double, uint8_t>> ranked;
  std::vector<int32_t> residuals[format::kPredictWelded + 1];
  for (uint8_t predictor : {format::kPredictNone, format::kPredictDelta, format::kPredictLinear, format::kPredictMesh,
                            format::kPredictWelded})
    if (predictor <= max_predictor && (predictor < format::kPredictMesh || mesh) &&
        (predictor != format::kPredictWelded || !mesh->representative.empty())) {
      residuals[predictor] = Residuals(a, predictor, mesh);
      ranked.push_back({Entropy(residuals[predictor].data(), residuals[predictor].size()), predictor});
    }
  std::sort(ranked.begin(), ranked.end());
  // Zero-order entropy does not see zstd's long matches: on arrays that
  // repeat themselves (morph targets copied between bases) a predictor it
  // ranks third can compress to half the size of the first two. Small
  // arrays, where a trial costs little, try every predictor.
  const size_t trials = a.values.size() <= kTryEveryPredictorUpTo ? ranked.size() : std::min<size_t>(2, ranked.size());
  for (size_t r = trials; r < ranked.size(); ++r) residuals[ranked[r].second] = std::vector<int32_t>();  // never packed
  const int fast = std::min(level, 3);
  struct Candidate {
    uint8_t predictor = 0, width = 0;
    std::vector<uint8_t> packed;
    size_t size() const { return packed.size(); }
  };
  Candidate best, best_zstd;
  RansTableSet rans_set;  // the tables the width-8 candidate codes with
  bool rans_reused = false;
  size_t best_size = SIZE_MAX, zstd_size = SIZE_MAX;
  size_t older_size = SIZE_MAX;  // the best a 1.0 or 2.0 array can do: zstd, predictors 0 to 2
  for (size_t r = 0; r < trials; ++r) {
    const uint8_t predictor = ranked[r].second;
    Candidate z{predictor, 0, {}};
    z.packed = Pack(residuals[predictor], &z.width, fast);
    if (predictor < format::kPredictMesh) older_size = std::min(older_size, z.size());
    if (z.size() < zstd_size) zstd_size = z.size(), best_zstd = z;
    if (z.size() < best_size) best_size = z.size(), best = std::move(z);
    // Width 8 on the predictor of least entropy only: the rANS size follows
    // the entropy closely, so the runner-up would rarely win.
    if (rans && r == 0 && best_size > 0) {  // width 0 (all zero) is already the least
      std::vector<uint32_t> codes(residuals[predictor].size());
      for (size_t i = 0; i < codes.size(); ++i) codes[i] = Zigzag(residuals[predictor][i]);
      Candidate w{predictor, format::kWidthRans, RansPack(codes, a.runs, a.run_length, history, history ? &rans_set : nullptr, &rans_reused)};
      if (w.size() < best_size) best_size = w.size(), best = std::move(w);
    }
  }
  // Measured in the trial, where every candidate is at the same footing
  // (a zstd winner's bytes at `level` are not known for the others).
  if (saved) *saved = older_size == SIZE_MAX || older_size < best.size() ? 0 : older_size - best.size();
  // At `level`, the best zstd trial is compressed again: it replaces the
  // winner where smaller (a slower level is not always smaller), except a
  // width-8 winner where the history says they stand (RansHistory).
  if (level != fast && !(best.width == format::kWidthRans && history && history->keep_width8)) {
    // zstd's slow levels find long matches, as on the generated biped's
    // mirrored limbs.
    Candidate z;
    z.predictor = best_zstd.predictor;
    z.packed = Pack(residuals[z.predictor], &z.width, level);
    if (z.size() < best.size()) best = std::move(z);
  }
  if (rans_used) *rans_used = best.width == format::kWidthRans;
  if (history && best.width == format::kWidthRans) {
    // Only the last kTableSources can be reused: the older are dropped.
    if (history->sets.size() == rans::kTableSources) history->sets.erase(history->sets.begin());
    history->sets.push_back(std::move(rans_set));
    history->referenced |= rans_reused;
  }
  out.U8(best.predictor);
  out.U8(best.width);
  out.U32(uint32_t(best.size()));
  out.Bytes(best.packed);
  return best.predictor;
}

double EstimateBits(const QuantizedArray& a) {
  double bits = INFINITY;
  thread_local std::vector<int32_t> residuals;
  for (uint8_t predictor : {format::kPredictNone, format::kPredictDelta, format::kPredictLinear}) {
    if (predictor == format::kPredictNone) {  // the values themselves: no copy
      bits = std::min(bits, Entropy(a.values.data(), a.values.size()));
      continue;
    }
    TimeResiduals(a, predictor, &residuals);
    bits = std::min(bits, Entropy(residuals.data(), residuals.size()));
  }
  TrimScratch(&residuals);
  return bits;
}

}  // namespace mpca::enc
