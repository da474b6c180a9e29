#include "codec/enc/enc_windows.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <cstring>

#include "codec/enc/decode_animation.h"
#include "codec/enc/enc_memory.h"
#include "codec/enc/enc_stream.h"
#include "format/byte_writer.h"
#include "format/container_reader.h"
#include "format/container_writer.h"
#include "format/format_shared.h"
#include "mpca/mpca.h"

namespace mpca::enc {
namespace {

// Sequences up to this long are coded whole; longer ones in windows of at
// most kDefaultWindow frames. Measured (bench/results.md "Time windows",
// bench/windows.py): on 3000-frame generated clips the file shrinks with
// every doubling of the window (each window pays for its own bases): size
// over the whole clip's, geometric mean of five kinds, 12.4x at 128 frames,
// 6.7x at 256, 3.8x at 512, 2.2x at 1024; the whole clip took 43 to 436 s
// against 24 to 76 s in 1024-frame windows. So the longest window whose
// memory and time stay bounded: 1024 frames, and whole up to that.
constexpr uint32_t kWholeUpTo = 1024;
constexpr uint32_t kDefaultWindow = 1024;

struct RawChunk {
  uint32_t type;
  uint8_t flags;
  std::vector<uint8_t> payload;
};

mpca_status CollectChunk(void* context, const format::ChunkView& chunk) {
  auto* chunks = static_cast<std::vector<RawChunk>*>(context);
  chunks->push_back({chunk.type, chunk.flags, std::vector<uint8_t>(chunk.payload, chunk.payload + chunk.length)});
  return MPCA_OK;
}

uint32_t ReadU32(const std::vector<uint8_t>& bytes, size_t at) {
  uint32_t v;
  std::memcpy(&v, bytes.data() + at, 4);
  return v;
}

}  // namespace

std::vector<uint32_t> WindowLengths(uint32_t frames, uint32_t window) {
  if (window == 0 || window >= frames) return {frames};
  const uint32_t count = (frames + window - 1) / window;
  std::vector<uint32_t> lengths(count, frames / count);
  for (uint32_t i = 0; i < frames % count; ++i) ++lengths[i];
  return lengths;
}

uint32_t ChooseWindow(uint32_t frames, int window_option) {
  if (window_option >= 0) return uint32_t(window_option) < frames ? uint32_t(window_option) : 0;
  return frames > kWholeUpTo ? kDefaultWindow : 0;
}

EncodeResult EncodeWindows(uint32_t frames, const FrameSlicer& slice, const EncodeOptions& o, uint32_t window) {
  const std::vector<uint32_t> lengths = WindowLengths(frames, window);
  EncodeOptions each = o;
  each.window = 0;
  each.mesh_prediction = false;  // a version 3 window is a 1.0 or 2.0 stream (spec 4.10)
  each.rans_coding = false;
  each.map_references = false;
  each.table_references = false;
  each.twins = false;
  auto metadata = EncoderMetadata(o.source_name, o.target_error);
  metadata.push_back({"windows", std::to_string(lengths.size()) + " of up to " + std::to_string(lengths[0]) +
                                     " frames"});
  WindowedWriter writer(std::move(metadata));
  ErrorSums sums;
  EncodeResult total;
  total.method = Method::kMotion;
  total.target_met = true;
  uint32_t first = 0;
  const auto start = std::chrono::steady_clock::now();
  for (size_t w = 0; w < lengths.size(); ++w) {
    if (w > 0) ReturnFreedMemory();  // the last window's leftovers
    if (o.progress) {
      // Windows done / total, and the time left at the pace so far (frames
      // done, since the last window may be shorter).
      std::string line = "window " + std::to_string(w + 1) + "/" + std::to_string(lengths.size());
      if (first > 0) {
        const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double left = spent * double(frames - first) / double(first);
        char eta[48];
        std::snprintf(eta, sizeof eta, ", about %.0f s left", left);
        line += eta;
      }
      o.progress(line);
    }
    const Animation part = slice(first, lengths[w]);
    const EncodeResult r = Encode(part, each);
    writer.Add(r.bytes);
    sums.Add(part, r.error);
    total.target_met = total.target_met && r.target_met;
    total.components += r.components;
    total.attempts += r.attempts;
    total.aligned = total.aligned || r.aligned;
    if (w == 0) {
      total.topology_bytes = r.topology_bytes;
      total.topology_coder = r.topology_coder;
      total.parts = r.parts;
    }
    first += lengths[w];
  }
  total.bytes = writer.Finish();
  total.error = sums.Report();
  total.target_met = total.target_met && total.error.kg_percent <= o.target_error;
  // The assembly is checked by opening its head and first window as a
  // stream: memory stays that of one window (each window was decoded and
  // measured when it was encoded; Encode's in-memory path decodes the whole).
  mpca_decoder* check = nullptr;
  const size_t first_window_end = writer.FirstWindowEnd();
  if (mpca_decoder_create_streaming(total.bytes.data(), first_window_end, nullptr, nullptr, &check) != MPCA_OK)
    throw Error("internal: the windowed file does not open");
  mpca_decoder_destroy(check);
  return total;
}

WindowedWriter::WindowedWriter(std::vector<std::pair<std::string, std::string>> metadata)
    : metadata_(std::move(metadata)) {}

void WindowedWriter::Add(const std::vector<uint8_t>& file) {
  std::vector<RawChunk> chunks;
  format::ContainerVersion version;
  if (format::WalkContainer(file.data(), file.size(), {}, &version, CollectChunk, &chunks) != MPCA_OK ||
      version.major > 2 || chunks.empty() || chunks[0].type != format::kChunkHeader)
    throw Error("internal: a window did not encode as a version 1 or 2 file");
  format::ContainerWriter stream(version.major, version.minor);
  Window w;
  for (const RawChunk& c : chunks) {
    if (c.type == format::kChunkHeader) {
      w.frames = ReadU32(c.payload, 4);
      w.components = ReadU32(c.payload, 20);
      if (head_.empty()) head_ = c.payload;
    }
    if (c.type == format::kChunkTopology) {
      if (topology_.empty()) topology_ = c.payload;
      continue;  // coded once, in the outer file
    }
    if (c.type == format::kChunkMetadata || c.type == format::kChunkEnd) continue;
    stream.AddChunk(c.type, (c.flags & format::kChunkFlagCritical) != 0, c.payload);
  }
  w.stream = stream.Finish();
  windows_.push_back(std::move(w));
}

std::vector<uint8_t> WindowedWriter::Finish() {
  if (windows_.empty()) throw Error("internal: no windows");
  // HEAD: the first window's fields for the whole sequence, then W.
  uint32_t frames = 0, components = 0;
  for (const Window& w : windows_) frames += w.frames, components += w.components;
  // Sized once, then filled (an insert at the end tripped GCC 12's -Warray-bounds).
  const uint32_t count = uint32_t(windows_.size());
  std::vector<uint8_t> head(format::kHeaderPayloadSize + 4);
  std::memcpy(head.data(), head_.data(), format::kHeaderPayloadSize);
  std::memcpy(head.data() + 4, &frames, 4);
  head[16] = format::kMethodWindows;
  head[17] = 0;  // no global maps: each window has its own
  std::memcpy(head.data() + 20, &components, 4);
  std::memcpy(head.data() + format::kHeaderPayloadSize, &count, 4);

  const size_t framing = format::kChunkHeaderSize + format::kChunkTrailerSize;
  uint64_t offset = format::kFileHeaderSize + (framing + head.size()) + (framing + topology_.size()) +
                    (framing + format::kWindowEntrySize * count);
  format::ByteWriter index;
  uint32_t first = 0;
  first_window_end_ = size_t(offset + framing + windows_[0].stream.size());
  for (const Window& w : windows_) {
    index.U32(first);
    index.U32(w.frames);
    index.U64(offset);
    index.U64(framing + w.stream.size());
    first += w.frames;
    offset += framing + w.stream.size();
  }
  format::ContainerWriter file(3, 0);
  file.AddChunk(format::kChunkHeader, true, head);
  file.AddChunk(format::kChunkTopology, true, topology_);
  file.AddChunk(format::kChunkWindowIndex, true, index.bytes());
  for (const Window& w : windows_) file.AddChunk(format::kChunkWindow, true, w.stream);
  if (!metadata_.empty()) file.AddChunk(format::kChunkMetadata, false, MetadataPayload(metadata_));
  return file.Finish();
}

ErrorSums::ErrorSums() {
  for (int c = 0; c < 3; ++c) diagonal_lo[c] = INFINITY, diagonal_hi[c] = -INFINITY;
}

void ErrorSums::Add(const Animation& window, const ErrorReport& r) {
  const uint64_t n = uint64_t(window.vertex_count) * window.frame_count;
  squared_error += r.rms_error * r.rms_error * double(n);
  denominator += KgDenominator(window);
  max_error = std::max(max_error, r.max_error);
  points += n;
  for (size_t i = 0; i < window.positions.size(); ++i) {
    diagonal_lo[i % 3] = std::min(diagonal_lo[i % 3], double(window.positions[i]));
    diagonal_hi[i % 3] = std::max(diagonal_hi[i % 3], double(window.positions[i]));
  }
}

ErrorReport ErrorSums::Report() const {
  ErrorReport r;
  double d2 = 0;
  for (int c = 0; c < 3; ++c) d2 += (diagonal_hi[c] - diagonal_lo[c]) * (diagonal_hi[c] - diagonal_lo[c]);
  r.bbox_diagonal = std::sqrt(d2);
  r.max_error = max_error;
  r.max_error_ratio = r.bbox_diagonal > 0 ? max_error / r.bbox_diagonal : (max_error > 0 ? INFINITY : 0);
  r.rms_error = points ? std::sqrt(squared_error / double(points)) : 0;
  r.kg_percent = denominator > 0 ? 100.0 * std::sqrt(squared_error / denominator)
                                  : (squared_error > 0 ? INFINITY : 0);
  return r;
}

}  // namespace mpca::enc
