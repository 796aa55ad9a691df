#pragma once

// A small SVG writer for the example figures: a document of elements, a frame that maps data
// coordinates (y up) to pixels (y down), axes with readable ticks, and a colour ramp.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace sceto_examples {

struct PixelPoint {
  double x;
  double y;
};

// Numbers in attributes: two decimals is a hundredth of a pixel.
inline std::string svg_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", value);
  return text;
}

inline std::string xml_escape(const std::string& text) {
  std::string escaped;
  for (char c : text) {
    switch (c) {
      case '&': escaped += "&amp;"; break;
      case '<': escaped += "&lt;"; break;
      case '>': escaped += "&gt;"; break;
      case '"': escaped += "&quot;"; break;
      default: escaped += c;
    }
  }
  return escaped;
}

// Perceptually ordered colours from dark blue through green to yellow (viridis' end points
// and three stops between), s in [0, 1], as #rrggbb.
inline std::string colour_ramp(double s) {
  static const std::array<std::array<double, 3>, 5> stops{{{68, 1, 84}, {59, 82, 139}, {33, 145, 140},
                                                           {94, 201, 98}, {253, 231, 37}}};
  s = std::clamp(s, 0.0, 1.0) * (stops.size() - 1);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(s), stops.size() - 2);
  const double f = s - static_cast<double>(i);
  char text[8];
  const auto channel = [&](int c) { return static_cast<int>(std::lround(stops[i][c] + f * (stops[i + 1][c] - stops[i][c]))); };
  std::snprintf(text, sizeof text, "#%02x%02x%02x", channel(0), channel(1), channel(2));
  return text;
}

class SvgDocument {
 public:
  SvgDocument(double width, double height) : width_(width), height_(height) {}

  void add(const std::string& element) { body_ += element + "\n"; }

  void polygon(const std::vector<PixelPoint>& points, const std::string& style) {
    add("<polygon points=\"" + point_list(points) + "\" " + style + "/>");
  }
  void polyline(const std::vector<PixelPoint>& points, const std::string& style) {
    add("<polyline points=\"" + point_list(points) + "\" fill=\"none\" " + style + "/>");
  }
  void line(PixelPoint a, PixelPoint b, const std::string& style) {
    add("<line x1=\"" + svg_number(a.x) + "\" y1=\"" + svg_number(a.y) + "\" x2=\"" + svg_number(b.x) + "\" y2=\"" +
        svg_number(b.y) + "\" " + style + "/>");
  }
  void circle(PixelPoint centre, double radius, const std::string& style) {
    add("<circle cx=\"" + svg_number(centre.x) + "\" cy=\"" + svg_number(centre.y) + "\" r=\"" + svg_number(radius) +
        "\" " + style + "/>");
  }
  void rect(PixelPoint corner, double width, double height, const std::string& style) {
    add("<rect x=\"" + svg_number(corner.x) + "\" y=\"" + svg_number(corner.y) + "\" width=\"" + svg_number(width) +
        "\" height=\"" + svg_number(height) + "\" " + style + "/>");
  }
  // anchor is start, middle or end.
  void text(PixelPoint at, const std::string& content, const std::string& anchor = "start", double size = 13,
            const std::string& extra = "") {
    add("<text x=\"" + svg_number(at.x) + "\" y=\"" + svg_number(at.y) + "\" font-size=\"" + svg_number(size) +
        "\" text-anchor=\"" + anchor + "\"" + (extra.empty() ? "" : " " + extra) + ">" + xml_escape(content) +
        "</text>");
  }

  std::string str() const {
    return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
           svg_number(width_) + "\" height=\"" + svg_number(height_) + "\" viewBox=\"0 0 " + svg_number(width_) + " " +
           svg_number(height_) + "\" font-family=\"Helvetica, Arial, sans-serif\">\n<rect width=\"100%\" height=\"100%\" " +
           "fill=\"white\"/>\n" + body_ + "</svg>\n";
  }

 private:
  static std::string point_list(const std::vector<PixelPoint>& points) {
    std::string list;
    for (const auto& p : points) list += (list.empty() ? "" : " ") + svg_number(p.x) + "," + svg_number(p.y);
    return list;
  }

  double width_;
  double height_;
  std::string body_;
};

// Maps the data box [x_min, x_max] x [y_min, y_max] onto a pixel rectangle, y pointing up.
class PlotFrame {
 public:
  PlotFrame(double x_min, double x_max, double y_min, double y_max, PixelPoint top_left, double width, double height)
      : x_min_(x_min), x_max_(x_max), y_min_(y_min), y_max_(y_max), top_left_(top_left), width_(width), height_(height) {}

  PixelPoint operator()(double x, double y) const {
    return {top_left_.x + (x - x_min_) / (x_max_ - x_min_) * width_,
            top_left_.y + (y_max_ - y) / (y_max_ - y_min_) * height_};
  }

  double x_min() const { return x_min_; }
  double x_max() const { return x_max_; }
  double y_min() const { return y_min_; }
  double y_max() const { return y_max_; }
  PixelPoint top_left() const { return top_left_; }
  double width() const { return width_; }
  double height() const { return height_; }

 private:
  double x_min_, x_max_, y_min_, y_max_;
  PixelPoint top_left_;
  double width_, height_;
};

// Ticks at 1, 2 or 5 times a power of ten, about count of them across [lo, hi].
inline std::vector<double> nice_ticks(double lo, double hi, int count, double* step_out = nullptr) {
  const double raw = (hi - lo) / std::max(count, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double factor : {1.0, 2.0, 5.0, 10.0}) {
    step = factor * magnitude;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1.0) ticks.push_back(k * step);
  if (step_out) *step_out = step;
  return ticks;
}

// A tick label with as many decimals as the tick step needs.
inline std::string tick_label(double value, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, std::abs(value) < 0.5 * step ? 0.0 : value);
  return text;
}

// The frame's border, ticks with labels on the bottom and left edges, and the axis labels.
inline void draw_axes(SvgDocument& svg, const PlotFrame& frame, const std::string& x_label, const std::string& y_label) {
  const PixelPoint corner = frame.top_left();
  const double bottom = corner.y + frame.height();
  double step = 1.0;
  for (double x : nice_ticks(frame.x_min(), frame.x_max(), 7, &step)) {
    const double px = frame(x, frame.y_min()).x;
    svg.line({px, bottom}, {px, bottom + 5}, "stroke=\"black\"");
    svg.text({px, bottom + 19}, tick_label(x, step), "middle", 12);
  }
  for (double y : nice_ticks(frame.y_min(), frame.y_max(), 6, &step)) {
    const double py = frame(frame.x_min(), y).y;
    svg.line({corner.x - 5, py}, {corner.x, py}, "stroke=\"black\"");
    svg.text({corner.x - 8, py + 4}, tick_label(y, step), "end", 12);
  }
  svg.rect(corner, frame.width(), frame.height(), "fill=\"none\" stroke=\"black\"");
  svg.text({corner.x + 0.5 * frame.width(), bottom + 40}, x_label, "middle", 14);
  const PixelPoint y_label_at{corner.x - 48, corner.y + 0.5 * frame.height()};
  svg.text(y_label_at, y_label, "middle", 14,
           "transform=\"rotate(-90 " + svg_number(y_label_at.x) + " " + svg_number(y_label_at.y) + ")\"");
}

}  // namespace sceto_examples
