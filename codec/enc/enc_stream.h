// Serializes an encoded model: version 1.0 for one part covering every
// vertex (single-pass PCA), version 2.0 for parts, and the parts layout of
// versions 4.0 to 6.0 when mesh prediction of a mean or basis array, rANS
// or map references make the file smaller.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "codec/enc/enc_int_stream.h"

namespace mpca::enc {

// Blend weights are stored as integers in steps of 1/255.
inline constexpr float kWeightStep = 1.0f / 255.0f;

struct PartStream {
  std::vector<uint32_t> vertices;  // distinct input vertex ids, in stream order (version 2 only)
  std::vector<int32_t> weights;    // per vertex, in kWeightStep units, > 0 (version 2 only)
  uint32_t component_count = 0;
  bool own_alignment = false;
  bool similarity = false;         // own maps are 7 similarity parameters
  QuantizedArray alignment;        // 12 (or 7) runs of frame_count when own_alignment
  QuantizedArray mean;             // 3 runs (x, y, z) of the part's vertex count
  QuantizedArray bases;            // 3 runs per component of the part's vertex count
  QuantizedArray coefficients;     // one run per component of frame_count
};

struct StreamContents {
  uint32_t vertex_count = 0, frame_count = 0, triangle_count = 0;
  float fps = 30.0f;
  bool aligned = false;            // global maps (ALGN)
  std::vector<uint8_t> topology;   // TOPO payload
  QuantizedArray alignment;        // 12 runs of frame_count (when aligned)
  bool multipart = false;          // write version 2 with a part table
  std::vector<PartStream> parts;   // exactly one when !multipart
  std::vector<std::pair<std::string, std::string>> metadata;
  int zstd_level = 16;  // measured smaller than 19 on the corpus, and faster
  // Version 4: try predictor 3 on every MEAN and BASE array, over these
  // triangles (the input's: TOPO keeps the triangle set). The file is 4.0
  // when some array takes it, else exactly the 1.0 or 2.0 file.
  bool mesh_prediction = false;
  const std::vector<uint32_t>* triangles = nullptr;
  // Version 5: try width 8 (rANS, spec section 3.1) on every array of the
  // version 4 layout; the file is 5.0 when some array takes it.
  bool rans = false;
  // Version 6: try predicting each part's maps from an earlier part's
  // (spec 4.9) in the version 4 layout; the file is 6.0 when that makes
  // PALN smaller, headers included.
  bool map_references = false;
  // Version 7: let width-8 arrays reuse an earlier array's tables in their
  // chunk (spec 3.1, mode 3); the file is 7.0 when some array does.
  bool table_references = false;
  // Version 8: MEAN and BASE arrays may predict split copies of a vertex
  // from their twin and the rest over the welded mesh (predictor 4, PART's
  // twins array); the file is 8.0 when some array takes it. Needs
  // mesh_prediction.
  bool twins = false;
  // At a zstd level above the fast one, arrays that won as width 8 with
  // table references on stay width 8. Replacing one by a slightly smaller
  // zstd array can cost the arrays after it the tables they reused from it
  // (chickenCrossing's default file was 112 bytes larger at level 16 than
  // at 3), while elsewhere the slow level's long matches save thousands (the
  // flag's bases): the final write makes the file both ways and keeps the
  // smaller (enc_finish.cpp), so it is never larger than at the fast level.
  bool keep_width8 = false;
};

std::vector<uint8_t> WriteStream(const StreamContents& contents);
// A META payload (spec 4.7) holding `entries` in order.
std::vector<uint8_t> MetadataPayload(const std::vector<std::pair<std::string, std::string>>& entries);

// The metadata every encoder writes: source name (when known), encoder
// version and the KG target.
std::vector<std::pair<std::string, std::string>> EncoderMetadata(const std::string& source, double target_error);

}  // namespace mpca::enc
