// Issue 14 item 2 asks to measure Draco's own symbol coding
// (draco/compression/entropy/symbol_encoding.h, a maintained rANS coder
// already linked for TOPO) against mpca's width-8 coder and keep what wins.
// This tool takes an mpca file whose width-8 arrays carry their own tables
// (a 5.0 or 6.0 file: `mpca-enc --no-table-references`), recovers each
// array's zigzag codes with the reference decoder, and codes them again
// with draco::EncodeSymbols (one component, default options, which chooses
// its tagged or raw scheme itself), checking that Draco decodes them back.
// It prints, per chunk type, the bytes of mpca's payloads and of Draco's.
//
//     build/bench/mpca_draco_symbols FILE.mpca
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <draco/compression/config/compression_shared.h>
#include <draco/compression/entropy/symbol_decoding.h>
#include <draco/compression/entropy/symbol_encoding.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>

#include "codec/dec/dec_memory.h"
#include "codec/dec/dec_rans.h"
#include "format/byte_reader.h"
#include "format/format_shared.h"
#include "io/file_util.h"

using namespace mpca;

namespace {

struct Sizes {
  size_t arrays = 0, mpca = 0, draco = 0;
};

std::string Name(uint32_t type) {
  return {char(type), char(type >> 8), char(type >> 16), char(type >> 24)};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s FILE.mpca (a 5.0 or 6.0 file)\n", argv[0]);
    return 2;
  }
  std::vector<uint8_t> file;
  try {
    file = io::ReadFileBytes(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  if (file.size() < 12 || std::memcmp(file.data(), format::kMagic, sizeof format::kMagic) != 0 ||
      !(file[8] == 5 || file[8] == 6)) {
    std::fprintf(stderr, "%s: not a 5.0 or 6.0 mpca file (write one with --no-table-references)\n", argv[1]);
    return 1;
  }
  std::map<std::string, Sizes> by_chunk;
  dec::Memory memory(nullptr, uint64_t(1) << 32);
  for (size_t at = 12; at + 9 <= file.size();) {
    uint32_t type, length;
    std::memcpy(&type, file.data() + at, 4);
    std::memcpy(&length, file.data() + at + 4, 4);
    if (at + 9 + uint64_t(length) + 4 > file.size()) {
      std::fprintf(stderr, "%s: a chunk runs past the end\n", argv[1]);
      return 1;
    }
    const bool arrays = type == format::kChunkMean || type == format::kChunkBases ||
                        type == format::kChunkCoefficients || type == format::kChunkPartAlignment ||
                        type == format::kChunkParts || type == format::kChunkAlignment;
    format::ByteReader in(file.data() + at + 9, length);
    if (arrays && type == format::kChunkParts) in.Take(size_t(in.U32()) * 9);
    while (arrays && in.remaining() > 0) {
      if (type == format::kChunkPartAlignment && file[8] >= 6) in.Take(6);
      const uint32_t runs = in.U32(), run_length = in.U32();
      in.Take(size_t(runs) * 4);
      in.U8();
      const uint8_t width = in.U8();
      const uint32_t size = in.U32();
      const uint8_t* packed = in.Take(size);
      if (!in.ok()) {
        std::fprintf(stderr, "%s: a damaged array in %s\n", argv[1], Name(type).c_str());
        return 1;
      }
      if (width != format::kWidthRans) continue;
      std::vector<uint32_t> codes(size_t(runs) * run_length);
      if (dec::RansUnpack(packed, size, runs, run_length, memory, codes.data()) != MPCA_OK) {
        std::fprintf(stderr, "%s: an array in %s does not decode\n", argv[1], Name(type).c_str());
        return 1;
      }
      draco::EncoderBuffer out;
      if (!draco::EncodeSymbols(codes.data(), int(codes.size()), 1, nullptr, &out)) {
        std::fprintf(stderr, "Draco could not code an array of %s\n", Name(type).c_str());
        return 1;
      }
      draco::DecoderBuffer back;
      back.Init(out.data(), out.size(), draco::kDracoMeshBitstreamVersion);
      std::vector<uint32_t> again(codes.size());
      if (!draco::DecodeSymbols(uint32_t(codes.size()), 1, &back, again.data()) || again != codes) {
        std::fprintf(stderr, "Draco did not decode an array of %s back\n", Name(type).c_str());
        return 1;
      }
      Sizes& s = by_chunk[Name(type)];
      ++s.arrays;
      s.mpca += size;
      s.draco += out.size();
    }
    at += 9 + size_t(length) + 4;
  }
  Sizes all;
  std::printf("| chunk | rANS arrays | mpca width 8 | Draco EncodeSymbols | Draco / mpca |\n|---|---:|---:|---:|---:|\n");
  for (const auto& [name, s] : by_chunk) {
    std::printf("| %s | %zu | %zu | %zu | %.3f |\n", name.c_str(), s.arrays, s.mpca, s.draco,
                double(s.draco) / double(s.mpca));
    all.arrays += s.arrays, all.mpca += s.mpca, all.draco += s.draco;
  }
  std::printf("| all | %zu | %zu | %zu | %.3f |\n", all.arrays, all.mpca, all.draco, double(all.draco) / double(all.mpca));
  return 0;
}
