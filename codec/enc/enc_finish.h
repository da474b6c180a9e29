// Candidate files before their final write. An encode compares several
// candidates (each single-pass alignment, a decomposition with and without
// smoothed borders, parts against single pass); the slow zstd level is
// worth paying once, on the file that is kept, not on every candidate.
#pragma once

#include <vector>

#include "codec/enc/enc_stream.h"
#include "codec/enc/encoder.h"

namespace mpca::enc {

// The fast zstd level candidates are written at.
inline int FastLevel(const EncodeOptions& o) { return std::min(o.zstd_level, 3); }

// Candidates whose bytes at the fast level are within this factor of the
// smallest are all written at the final level and compared again: the slow
// level took 5.3 % off one decomposition of the generated biped (200
// frames, resolution 48, 0.1 %) and 4.0 % off the other, which had been the
// same size at the fast level.
inline constexpr double kFinishMargin = 1.08;

// contents.triangles points at the input animation's triangles: an
// Unfinished must not outlive the animation it was encoded from.
struct Unfinished {
  EncodeResult result;      // result.bytes: `contents` written at contents.zstd_level
  StreamContents contents;  // every coding tool on, at the fast level
};

// A candidate from an encoder's best attempt: every lossless coding tool the
// options allow is switched on (the attempts may have ranked without them)
// and the file is written at the fast level. The attempt's error report
// stands: the tools change no decoded value.
Unfinished WithEveryTool(EncodeResult attempt, StreamContents contents, const EncodeOptions& o);

// The file of the best candidate (BetterResult on their bytes at the fast
// level, ties to the earlier), written at options.zstd_level; the
// candidates that met the target within kFinishMargin of it are written at
// that level too and the best of those files is returned. A write at the
// slow level replaces a candidate's bytes only where smaller. Throws
// std::logic_error if the file does not open again (an encoder bug, not to
// be written).
EncodeResult FinishBest(std::vector<Unfinished> candidates, const EncodeOptions& o);

}  // namespace mpca::enc
