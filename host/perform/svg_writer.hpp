// A small SVG writer for the perform plots: elements appended in drawing order, attributes
// escaped, numbers in fixed precision (0.01 user units) so identical inputs give identical files.
// No external dependencies; the output is a standalone SVG 1.1 document.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace coverbal::perform {

// Escapes &, <, >, " and ' for text content and attribute values.
std::string xmlEscape(std::string_view s);

// A linear map from a data interval onto a pixel interval (range may be reversed, e.g. y axes).
struct LinearScale {
  double d0 = 0.0, d1 = 1.0;  // data
  double r0 = 0.0, r1 = 1.0;  // pixels
  double operator()(double v) const;
};

// About `count` "nice" tick values (1, 2, 5 × 10^k steps) covering [lo, hi].
std::vector<double> niceTicks(double lo, double hi, int count);
// A tick label: fixed with as many decimals as the step needs.
std::string tickLabel(double v, double step);

struct Style {
  Style(std::string stroke_ = "none", std::string fill_ = "none", double stroke_width_ = 1.0,
        double opacity_ = 1.0, std::string dash_ = {})
      : stroke(std::move(stroke_)),
        fill(std::move(fill_)),
        stroke_width(stroke_width_),
        opacity(opacity_),
        dash(std::move(dash_)) {}
  std::string stroke;
  std::string fill;
  double stroke_width;
  double opacity;
  std::string dash;  // stroke-dasharray, e.g. "4 3"
};

class SvgDocument {
 public:
  SvgDocument(double width_px, double height_px, std::string title);

  void beginGroup(std::string_view id, std::string_view css_class = {});
  void endGroup();
  void rect(double x, double y, double w, double h, const Style& s, std::string_view title = {});
  void line(double x1, double y1, double x2, double y2, const Style& s);
  // id is written as the element's id; the number of points as data-points.
  void polyline(std::string_view id, const std::vector<std::pair<double, double>>& points,
                const Style& s);
  enum class Anchor { kStart, kMiddle, kEnd };
  void text(double x, double y, std::string_view text, double size_px = 11.0,
            Anchor anchor = Anchor::kStart, std::string_view fill = "#222", double rotate_deg = 0.0,
            bool bold = false);

  std::string str() const;
  // Throws std::runtime_error naming the path when it cannot be written.
  void save(const std::string& path) const;

 private:
  double width_, height_;
  std::string title_;
  std::string body_;
  int open_groups_ = 0;
};

}  // namespace coverbal::perform
