// A small software rasteriser for pictures a person can look at without
// any other software: orthographic view, z-buffer, flat shading, per-vertex
// colours, optional coloured edges. No display or GPU.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace mpca::tools {

using Rgb = std::array<uint8_t, 3>;

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major, top row first
};

struct View {
  std::array<double, 3> right, up, forward;  // orthonormal camera axes (forward points away from the viewer)
};

struct EdgeColour {
  uint32_t a, b;
  Rgb colour;
};

// Renders triangles of `positions` (xyz per vertex) with each face filled by
// the mean of its vertices' colours, shaded by its normal, and `edges`
// drawn on top where visible. The model fills 90 % of the picture's
// larger projected extent, or spans `fit_span` scene units when given.
Image Render(const std::vector<float>& positions, const std::vector<uint32_t>& triangles,
             const std::vector<Rgb>& vertex_colours, const View& view, int width, int height,
             const std::vector<EdgeColour>& edges = {}, double fit_span = 0);

// `panels` renders of the same view side by side (one per frame of
// `frames`), at one common scale so that motion shows; each panel is
// centred on its own frame.
Image RenderStrip(const std::vector<std::vector<float>>& frames, const std::vector<uint32_t>& triangles,
                  const std::vector<Rgb>& vertex_colours, const View& view, int panel_size);

// Part colours in which parts that share a mesh edge never share a colour
// (greedy colouring of the part adjacency, most-connected parts first).
std::vector<Rgb> NeighbourDistinctColours(const std::vector<uint32_t>& part_of_vertex,
                                          const std::vector<uint32_t>& triangles, uint32_t part_count);

Rgb PartColour(uint32_t part);
Rgb HeatColour(double t);  // 0 blue .. 1 red

void WritePng(const std::string& path, const Image& image);

}  // namespace mpca::tools
