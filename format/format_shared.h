// Constants shared by the mpca writer and reader. These values are part of
// the bitstream (spec/mpca_format.md): do not change them, only add new ones.
#pragma once
#include <cstdint>

namespace mpca::format {

// File signature: non-ASCII first byte, CR LF and ^Z catch text-mode and
// 7-bit transfer damage (the PNG idea).
constexpr uint8_t kMagic[8] = {0x89, 'M', 'P', 'C', 'A', 0x0D, 0x0A, 0x1A};
// Version 1 holds one PCA over all vertices; version 2 adds parts; version 3
// adds time windows, each a version 1 or 2 stream over a range of frames;
// version 4 is version 2 with mesh prediction (predictor 3) of means and bases.
// Writers use the oldest version a file fits (1.0 for one part and one
// window), so older decoders still read it.
inline constexpr uint16_t kVersionMajor = 8;  // the newest this library reads and writes
inline constexpr uint16_t kVersionMinor = 0;
inline constexpr uint16_t kOldestMajor = 1;
inline constexpr size_t kFileHeaderSize = 12;  // magic + major + minor

// Chunk framing: type[4] length:u32 flags:u8 payload[length] crc32:u32
inline constexpr size_t kChunkHeaderSize = 9;
inline constexpr size_t kChunkTrailerSize = 4;
inline constexpr uint8_t kChunkFlagCritical = 0x01;  // unknown => reject

constexpr uint32_t FourCC(char a, char b, char c, char d) {
  return uint32_t(uint8_t(a)) | uint32_t(uint8_t(b)) << 8 |
         uint32_t(uint8_t(c)) << 16 | uint32_t(uint8_t(d)) << 24;
}
inline constexpr uint32_t kChunkHeader = FourCC('H', 'E', 'A', 'D');
inline constexpr uint32_t kChunkTopology = FourCC('T', 'O', 'P', 'O');
inline constexpr uint32_t kChunkAlignment = FourCC('A', 'L', 'G', 'N');
inline constexpr uint32_t kChunkMean = FourCC('M', 'E', 'A', 'N');
inline constexpr uint32_t kChunkBases = FourCC('B', 'A', 'S', 'E');
inline constexpr uint32_t kChunkCoefficients = FourCC('C', 'O', 'E', 'F');
inline constexpr uint32_t kChunkParts = FourCC('P', 'A', 'R', 'T');          // v2
inline constexpr uint32_t kChunkPartAlignment = FourCC('P', 'A', 'L', 'N');  // v2
inline constexpr uint32_t kChunkMetadata = FourCC('M', 'E', 'T', 'A');
inline constexpr uint32_t kChunkWindowIndex = FourCC('W', 'N', 'D', 'X');  // v3: the seek table
inline constexpr uint32_t kChunkWindow = FourCC('W', 'I', 'N', 'D');       // v3: one window's stream
inline constexpr uint32_t kChunkEnd = FourCC('M', 'E', 'N', 'D');

// HEAD payload (v1.0 writes exactly kHeaderPayloadSize bytes).
inline constexpr size_t kHeaderPayloadSize = 24;
inline constexpr uint8_t kMethodPca = 0;           // single-pass PCA (version 1)
inline constexpr uint8_t kMethodParts = 1;         // per-part PCA (version 2)
inline constexpr uint8_t kMethodWindows = 2;       // time windows (version 3)
inline constexpr size_t kHeaderV3PayloadSize = 28;  // version 3 appends window_count:u32
inline constexpr size_t kWindowEntrySize = 24;      // WNDX: first, count:u32, offset, size:u64
inline constexpr uint8_t kPartFlagAligned = 0x01;  // the part has its own maps in PALN
inline constexpr uint8_t kPartFlagSimilarity = 0x02;  // ... stored as similarity parameters
inline constexpr uint8_t kHeaderFlagAligned = 0x01;  // ALGN chunk present

// TOPO coders.
inline constexpr uint8_t kTopologyNone = 0;             // no triangles
inline constexpr uint8_t kTopologyDracoSequential = 1;  // keeps vertex order
inline constexpr uint8_t kTopologyDracoEdgebreaker = 2; // ids in the POSITION attribute

// Integer stream predictors.
inline constexpr uint8_t kPredictNone = 0;
inline constexpr uint8_t kPredictDelta = 1;  // difference from the previous element of the run
inline constexpr uint8_t kPredictLinear = 2; // difference from 2 x[i-1] - x[i-2] (smooth series)
// Version 4, MEAN and BASE arrays only: difference from the rounded mean of
// the element's earlier mesh neighbours (codec/common/mesh_neighbours.h).
inline constexpr uint8_t kPredictMesh = 3;
inline constexpr uint8_t kPredictWelded = 4;  // v8: predictor 3 over welded twins (PART's twins array)

// Integer stream element widths (bytes per zigzag value; 0 = all zero).
inline constexpr uint8_t kMaxStreamWidth = 4;
// Width 8 (version 5): the residuals' zigzag codes are rANS-coded
// (spec/mpca_format.md, section 3.1) instead of zstd byte planes.
inline constexpr uint8_t kWidthRans = 8;

// Alignment entries per frame: a 3x4 row-major affine map [L | t].
inline constexpr int kAlignEntries = 12;

}  // namespace mpca::format
