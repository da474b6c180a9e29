// mpca file -> glTF 2.0 binary that any glTF runtime plays without mpca:
// the PCA bases become morph targets, the coefficients a `weights`
// animation, the alignment node (or joint) TRS animation. Design and error
// bounds: spec/gltf_export.md.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace mpca::tools {

struct GltfExportOptions {
  bool quantize = false;  // KHR_mesh_quantization: targets as int16 (SHORT, weights scaled)
  // At most this many correction targets for vertices blended across
  // joints; past it the remaining error is reported, not removed.
  uint32_t max_correction_targets = 256;
};

struct GltfExportReport {
  uint32_t morph_targets = 0;      // of which correction targets:
  uint32_t correction_targets = 0;
  uint32_t joints = 0;             // 0: no skin
  bool shear = false;              // some map is not a similarity (two nodes per map)
  double keyframe_error = 0;       // max vertex error at frames, / bbox diagonal
  double between_error = 0;        // max vertex error half-way between frames, / diagonal
  size_t bytes = 0;
};

// Throws mpca::Error on a file the decoder refuses.
GltfExportReport ExportGltf(const std::vector<uint8_t>& mpca_file, const std::string& path,
                            const GltfExportOptions& options);

}  // namespace mpca::tools
