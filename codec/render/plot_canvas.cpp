#include "codec/render/plot_canvas.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "stb_easy_font.h"

namespace mpca::tools {
namespace {

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

Rgb Parse(const std::string& colour) {
  if (colour.size() == 7 && colour[0] == '#') {
    unsigned long v = std::strtoul(colour.c_str() + 1, nullptr, 16);
    return {uint8_t(v >> 16), uint8_t(v >> 8), uint8_t(v)};
  }
  return {0, 0, 0};
}

}  // namespace

SvgCanvas::SvgCanvas(int width, int height) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "<svg xmlns='http://www.w3.org/2000/svg' width='%d' height='%d' font-family='sans-serif' "
                "font-size='12'>\n<rect width='100%%' height='100%%' fill='white'/>\n",
                width, height);
  svg_ = buf;
}

void SvgCanvas::Line(double x0, double y0, double x1, double y1, const std::string& colour, double width) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' stroke='%s' stroke-width='%g'/>\n", x0,
                y0, x1, y1, colour.c_str(), width);
  svg_ += buf;
}

void SvgCanvas::Text(double x, double y, const std::string& text, Anchor anchor, bool bold, bool vertical) {
  const char* a = anchor == Anchor::kStart ? "start" : anchor == Anchor::kMiddle ? "middle" : "end";
  char buf[256];
  if (vertical)
    std::snprintf(buf, sizeof buf, "<text transform='translate(%.1f,%.1f) rotate(-90)' text-anchor='%s'%s>", x, y, a,
                  bold ? " font-weight='bold'" : "");
  else
    std::snprintf(buf, sizeof buf, "<text x='%.1f' y='%.1f' text-anchor='%s'%s>", x, y, a, bold ? " font-weight='bold'" : "");
  svg_ += buf + Escape(text) + "</text>\n";
}

RasterCanvas::RasterCanvas(int width, int height) {
  image_.width = width;
  image_.height = height;
  image_.rgb.assign(size_t(width) * height * 3, 255);
}

void RasterCanvas::Dot(int x, int y, const Rgb& c) {
  if (x < 0 || y < 0 || x >= image_.width || y >= image_.height) return;
  uint8_t* p = &image_.rgb[(size_t(y) * image_.width + size_t(x)) * 3];
  p[0] = c[0]; p[1] = c[1]; p[2] = c[2];
}

void RasterCanvas::Line(double x0, double y0, double x1, double y1, const std::string& colour, double width) {
  const Rgb c = Parse(colour);
  const int steps = int(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))) + 1;
  const int r = std::max(0, int(std::lround(width / 2 - 0.5)));
  for (int s = 0; s <= steps; ++s) {
    const double t = double(s) / steps;
    const int x = int(std::lround(x0 + t * (x1 - x0))), y = int(std::lround(y0 + t * (y1 - y0)));
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) Dot(x + dx, y + dy, c);
  }
}

void RasterCanvas::Text(double x, double y, const std::string& text, Anchor anchor, bool bold, bool vertical) {
  // stb_easy_font draws 1-pixel strokes about 7 pixels tall: scaled to the
  // SVG's 12-pixel font.
  const double scale = 1.4;
  std::vector<char> s(text.begin(), text.end());
  s.push_back(0);
  const double w = stb_easy_font_width(s.data()) * scale;
  double offset = anchor == Anchor::kStart ? 0 : anchor == Anchor::kMiddle ? -w / 2 : -w;
  static char buffer[99999];
  const int quads = stb_easy_font_print(0, 0, s.data(), nullptr, buffer, sizeof buffer);
  const Rgb black{0, 0, 0};
  for (int q = 0; q < quads; ++q) {
    const float* v = reinterpret_cast<const float*>(buffer + q * 4 * 16);
    double qx0 = v[0] * scale + offset, qy0 = (v[1] - 7) * scale;
    double qx1 = v[2 * 4] * scale + offset, qy1 = (v[2 * 4 + 1] - 7) * scale;
    for (int pass = 0; pass < (bold ? 2 : 1); ++pass)
      for (double yy = qy0; yy < qy1; yy += 0.5)
        for (double xx = qx0 + pass; xx < qx1 + pass; xx += 0.5) {
          if (vertical) Dot(int(x + yy), int(y - xx), black);
          else Dot(int(x + xx), int(y + yy), black);
        }
  }
}

}  // namespace mpca::tools
