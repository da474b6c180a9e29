// Time windows (version 3, spec/mpca_format.md 4.10): a long sequence is
// coded as consecutive windows, each encoded on its own (its own
// decomposition, PCA, maps and coefficients) as a version 1 or 2 file that is
// embedded without its TOPO and META; the connectivity is coded once. Peak
// memory then depends on the window, not on the sequence, when the frames
// are fed a window at a time (mpca-enc reads PC2 and OBJ sequences so).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "codec/enc/encoder.h"

namespace mpca::enc {

// Window lengths for `frames` frames of at most `window` each, as equal as
// possible (so no window is a short remainder).
std::vector<uint32_t> WindowLengths(uint32_t frames, uint32_t window);

// The window length Encode uses for options.window (-1 = by the rule in
// spec/decomposition.md "Time windows"); 0 = the whole sequence.
uint32_t ChooseWindow(uint32_t frames, int window_option);

// Frames [first, first + count) of the input, with its topology and fps.
using FrameSlicer = std::function<Animation(uint32_t first, uint32_t count)>;

// Each window of `frames` through Encode (options.window set to 0), in
// order, one window in memory at a time; the error report is the windows'
// combined (ErrorSums), and the assembled file is opened by the decoder to
// check it. Encode's windowed path also measures the whole decoded file.
EncodeResult EncodeWindows(uint32_t frames, const FrameSlicer& slice, const EncodeOptions& options,
                           uint32_t window);

// Assembles a version 3 file from window files given in frame order.
class WindowedWriter {
 public:
  explicit WindowedWriter(std::vector<std::pair<std::string, std::string>> metadata);
  // A version 1 or 2 file of the next window's frames (all windows share N, T, fps).
  void Add(const std::vector<uint8_t>& window_file);
  std::vector<uint8_t> Finish();
  // After Finish: the file offset just past the first window's chunk.
  size_t FirstWindowEnd() const { return first_window_end_; }

 private:
  size_t first_window_end_ = 0;
  struct Window {
    uint32_t frames = 0, components = 0;
    std::vector<uint8_t> stream;  // the window file without TOPO and META
  };
  std::vector<std::pair<std::string, std::string>> metadata_;
  std::vector<uint8_t> head_, topology_;  // from the first window
  std::vector<Window> windows_;
};

// Combines per-window error reports into the whole sequence's: KG's sums of
// squares add over frames (its denominator is per frame), the maximum is the
// largest, RMS from the summed squares.
struct ErrorSums {
  double squared_error = 0, denominator = 0, max_error = 0, diagonal_lo[3], diagonal_hi[3];
  // (With one vertex the per-frame spread is 0 and KG falls back to the
  // sequence's spread, which does not add over windows: such meshes are
  // never windowed.)
  uint64_t points = 0;
  ErrorSums();
  void Add(const Animation& window, const ErrorReport& report);
  ErrorReport Report() const;
};

}  // namespace mpca::enc
