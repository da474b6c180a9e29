// A drawing surface for charts with two back ends, SVG text and a PNG
// raster (lines, rectangles and stb_easy_font text), so that one drawing
// routine produces both pictures.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "codec/render/render.h"

namespace mpca::tools {

enum class Anchor { kStart, kMiddle, kEnd };

class Canvas {
 public:
  virtual ~Canvas() = default;
  virtual void Line(double x0, double y0, double x1, double y1, const std::string& colour, double width) = 0;
  virtual void Text(double x, double y, const std::string& text, Anchor anchor, bool bold, bool vertical = false) = 0;
  void Polyline(const std::vector<std::pair<double, double>>& points, const std::string& colour, double width) {
    for (size_t i = 1; i < points.size(); ++i)
      Line(points[i - 1].first, points[i - 1].second, points[i].first, points[i].second, colour, width);
  }
  void Box(double x, double y, double w, double h, const std::string& colour) {
    Line(x, y, x + w, y, colour, 1);
    Line(x + w, y, x + w, y + h, colour, 1);
    Line(x + w, y + h, x, y + h, colour, 1);
    Line(x, y + h, x, y, colour, 1);
  }
};

class SvgCanvas : public Canvas {
 public:
  SvgCanvas(int width, int height);
  void Line(double x0, double y0, double x1, double y1, const std::string& colour, double width) override;
  void Text(double x, double y, const std::string& text, Anchor anchor, bool bold, bool vertical) override;
  std::string Finish() const { return svg_ + "</svg>\n"; }

 private:
  std::string svg_;
};

class RasterCanvas : public Canvas {
 public:
  RasterCanvas(int width, int height);
  void Line(double x0, double y0, double x1, double y1, const std::string& colour, double width) override;
  void Text(double x, double y, const std::string& text, Anchor anchor, bool bold, bool vertical) override;
  const Image& image() const { return image_; }

 private:
  void Dot(int x, int y, const Rgb& c);
  Image image_;
};

}  // namespace mpca::tools
