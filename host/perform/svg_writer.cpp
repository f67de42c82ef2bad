#include "host/perform/svg_writer.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <stdexcept>

namespace coverbal::perform {

namespace {

// Appends pieces in order (GCC 12's -Wrestrict misfires on chains of std::string operator+).
void append(std::string& out, std::initializer_list<std::string_view> parts) {
  for (std::string_view p : parts) out.append(p.data(), p.size());
}

std::string num(double v) {
  if (!std::isfinite(v)) v = 0.0;
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s = buf;
  // Trim trailing zeros ("12.50" -> "12.5", "3.00" -> "3") and "-0".
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

std::string styleAttrs(const Style& s) {
  std::string a;
  append(a, {" stroke=\"", xmlEscape(s.stroke), "\" fill=\"", xmlEscape(s.fill), "\""});
  if (s.stroke != "none") append(a, {" stroke-width=\"", num(s.stroke_width), "\""});
  if (s.opacity < 1.0) append(a, {" opacity=\"", num(s.opacity), "\""});
  if (!s.dash.empty()) append(a, {" stroke-dasharray=\"", xmlEscape(s.dash), "\""});
  return a;
}

}  // namespace

std::string xmlEscape(std::string_view s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&apos;";
        break;
      default:
        // Control characters are not allowed in XML 1.0: replace them.
        o += (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') ? ' ' : c;
    }
  }
  return o;
}

double LinearScale::operator()(double v) const {
  const double span = d1 - d0;
  if (span == 0.0) return 0.5 * (r0 + r1);
  return r0 + (v - d0) / span * (r1 - r0);
}

std::vector<double> niceTicks(double lo, double hi, int count) {
  std::vector<double> out;
  if (!(hi > lo) || count < 1) return out;
  const double raw = (hi - lo) / count;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (double v = first; v <= hi + step * 1e-9; v += step)
    out.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  return out;
}

std::string tickLabel(double v, double step) {
  int decimals = 0;
  while (decimals < 6 && std::abs(step * std::pow(10.0, decimals) -
                                  std::round(step * std::pow(10.0, decimals))) > 1e-6)
    ++decimals;
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s.size() > 1 && s[0] == '-' && std::stod(s) == 0.0) s.erase(0, 1);
  return s;
}

SvgDocument::SvgDocument(double width_px, double height_px, std::string title)
    : width_(width_px), height_(height_px), title_(std::move(title)) {}

void SvgDocument::beginGroup(std::string_view id, std::string_view css_class) {
  append(body_, {"<g id=\"", xmlEscape(id), "\""});
  if (!css_class.empty()) append(body_, {" class=\"", xmlEscape(css_class), "\""});
  body_ += ">\n";
  ++open_groups_;
}

void SvgDocument::endGroup() {
  if (open_groups_ == 0) throw std::logic_error("SvgDocument::endGroup without beginGroup");
  body_ += "</g>\n";
  --open_groups_;
}

void SvgDocument::rect(double x, double y, double w, double h, const Style& s,
                       std::string_view title) {
  append(body_, {"<rect x=\"", num(x), "\" y=\"", num(y), "\" width=\"", num(std::max(w, 0.0)),
                 "\" height=\"", num(std::max(h, 0.0)), "\"", styleAttrs(s)});
  if (title.empty())
    body_ += "/>\n";
  else
    append(body_, {"><title>", xmlEscape(title), "</title></rect>\n"});
}

void SvgDocument::line(double x1, double y1, double x2, double y2, const Style& s) {
  append(body_, {"<line x1=\"", num(x1), "\" y1=\"", num(y1), "\" x2=\"", num(x2), "\" y2=\"",
                 num(y2), "\"", styleAttrs(s), "/>\n"});
}

void SvgDocument::polyline(std::string_view id, const std::vector<std::pair<double, double>>& pts,
                           const Style& s) {
  append(body_, {"<polyline id=\"", xmlEscape(id), "\" data-points=\"", std::to_string(pts.size()),
                 "\"", styleAttrs(s), " stroke-linejoin=\"round\" points=\""});
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i) body_ += ' ';
    append(body_, {num(pts[i].first), ",", num(pts[i].second)});
  }
  body_ += "\"/>\n";
}

void SvgDocument::text(double x, double y, std::string_view t, double size_px, Anchor anchor,
                       std::string_view fill, double rotate_deg, bool bold) {
  static const char* kAnchor[] = {"start", "middle", "end"};
  append(body_, {"<text x=\"", num(x), "\" y=\"", num(y), "\" font-size=\"", num(size_px),
                 "\" text-anchor=\"", kAnchor[static_cast<int>(anchor)], "\" fill=\"",
                 xmlEscape(fill), "\""});
  if (bold) body_ += " font-weight=\"bold\"";
  if (rotate_deg != 0.0)
    append(body_, {" transform=\"rotate(", num(rotate_deg), " ", num(x), " ", num(y), ")\""});
  append(body_, {">", xmlEscape(t), "</text>\n"});
}

std::string SvgDocument::str() const {
  std::string o = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  append(o, {"<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"", num(width_),
             "\" height=\"", num(height_), "\" viewBox=\"0 0 ", num(width_), " ", num(height_),
             "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n"});
  append(o, {"<title>", xmlEscape(title_), "</title>\n"});
  append(o, {"<rect x=\"0\" y=\"0\" width=\"", num(width_), "\" height=\"", num(height_),
             "\" fill=\"white\"/>\n"});
  o += body_;
  for (int i = 0; i < open_groups_; ++i) o += "</g>\n";
  o += "</svg>\n";
  return o;
}

void SvgDocument::save(const std::string& path) const {
  std::ofstream f(path, std::ios::binary);
  f << str();
  f.close();
  if (!f) throw std::runtime_error(path + ": error: cannot write the SVG file");
}

}  // namespace coverbal::perform
