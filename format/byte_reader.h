// A reader over a byte range that can never read past its end. A failed
// read sets a sticky error and yields zeros, so parsers check ok() once per
// logical step instead of after every field (FLAC's bitreader limit idea).
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace mpca::format {

class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  bool ok() const { return ok_; }
  size_t remaining() const { return size_ - pos_; }
  size_t position() const { return pos_; }

  uint8_t U8() { uint8_t v = 0; Read(&v, 1); return v; }
  uint16_t U16() { uint8_t b[2] = {}; Read(b, 2); return uint16_t(b[0] | b[1] << 8); }
  uint32_t U32() {
    uint8_t b[4] = {};
    Read(b, 4);
    return uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
  }
  uint64_t U64() { const uint64_t lo = U32(); return lo | uint64_t(U32()) << 32; }
  float F32() { uint32_t u = U32(); float f; std::memcpy(&f, &u, 4); return f; }

  // Returns a pointer to the next `n` bytes and skips them, or nullptr (and
  // the sticky error) if fewer remain.
  const uint8_t* Take(size_t n) {
    if (!ok_ || n > remaining()) { ok_ = false; return nullptr; }
    const uint8_t* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  void Fail() { ok_ = false; }

 private:
  void Read(uint8_t* out, size_t n) {
    const uint8_t* p = Take(n);
    if (p) std::memcpy(out, p, n);
  }
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace mpca::format
