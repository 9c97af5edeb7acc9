// Compiled as part of vtm.cpp. The SVG document writer.
#include "svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "../../vtm.h"
#include "../../vtm/io/atomic_file.h"

namespace vtm {

std::string hex_colour(Rgb c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

Rgb colour_map(double t) {
  // Nine evenly spaced stops of a viridis-like map.
  static const uint8_t kStops[9][3] = {
      {68, 1, 84},    {71, 45, 123}, {59, 82, 139},  {44, 114, 142}, {33, 145, 140},
      {40, 174, 128}, {94, 201, 98}, {173, 220, 48}, {253, 231, 37},
  };
  if (!(t > 0)) t = 0;  // also NaN
  if (t > 1) t = 1;
  const double u = t * 8;
  const int a = std::min(int(u), 7);
  const double f = u - a;
  Rgb c;
  uint8_t* out[3] = {&c.r, &c.g, &c.b};
  for (int k = 0; k < 3; ++k) {
    const double v = kStops[a][k] + f * (double(kStops[a + 1][k]) - kStops[a][k]);
    *out[k] = uint8_t(std::lround(v));
  }
  return c;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char ch : s) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

SvgWriter::SvgWriter(double width, double height, int decimals)
    : width_(width), height_(height), decimals_(std::min(std::max(decimals, 0), 6)) {}

std::string SvgWriter::number(double v) const {
  if (!std::isfinite(v)) v = 0;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals_, v);
  std::string s = buf;
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

void SvgWriter::style_attributes(const SvgStyle& s) {
  body_ += s.has_fill ? " fill=\"" + hex_colour(s.fill) + "\"" : std::string(" fill=\"none\"");
  if (s.has_fill && s.opacity < 1) body_ += " fill-opacity=\"" + number(s.opacity) + "\"";
  if (s.has_stroke) {
    body_ += " stroke=\"" + hex_colour(s.stroke) + "\" stroke-width=\"" + number(s.stroke_width) +
             "\" stroke-linejoin=\"round\"";
  }
}

void SvgWriter::points_attribute(const double* xy, size_t n) {
  body_ += " points=\"";
  for (size_t i = 0; i < n; ++i) {
    if (i) body_ += ' ';
    body_ += number(xy[2 * i]);
    body_ += ',';
    body_ += number(xy[2 * i + 1]);
  }
  body_ += '"';
}

void SvgWriter::rect(double x, double y, double w, double h, const SvgStyle& style) {
  body_ += "<rect x=\"" + number(x) + "\" y=\"" + number(y) + "\" width=\"" + number(w) +
           "\" height=\"" + number(h) + "\"";
  style_attributes(style);
  body_ += "/>\n";
}

void SvgWriter::polygon(const double* xy, size_t n, const SvgStyle& style) {
  body_ += "<polygon";
  points_attribute(xy, n);
  style_attributes(style);
  body_ += "/>\n";
}

void SvgWriter::polyline(const double* xy, size_t n, const SvgStyle& style) {
  body_ += "<polyline";
  points_attribute(xy, n);
  style_attributes(style);
  body_ += "/>\n";
}

void SvgWriter::line(double x0, double y0, double x1, double y1, const SvgStyle& style) {
  body_ += "<line x1=\"" + number(x0) + "\" y1=\"" + number(y0) + "\" x2=\"" + number(x1) +
           "\" y2=\"" + number(y1) + "\"";
  style_attributes(style);
  body_ += "/>\n";
}

void SvgWriter::text(double x, double y, const std::string& t, double size, Rgb colour,
                     const char* anchor) {
  body_ += "<text x=\"" + number(x) + "\" y=\"" + number(y) + "\" font-size=\"" + number(size) +
           "\" font-family=\"sans-serif\" fill=\"" + hex_colour(colour) + "\"";
  if (std::string(anchor) != "start") body_ += " text-anchor=\"" + xml_escape(anchor) + "\"";
  body_ += ">" + xml_escape(t) + "</text>\n";
}

void SvgWriter::begin_group(const std::string& id, const std::string& attributes) {
  body_ += "<g";
  if (!id.empty()) body_ += " id=\"" + xml_escape(id) + "\"";
  if (!attributes.empty()) body_ += " " + attributes;
  body_ += ">\n";
  ++open_groups_;
}

void SvgWriter::end_group() {
  if (open_groups_ == 0) throw Error(Error::Code::Internal, "svg: end_group without begin_group");
  body_ += "</g>\n";
  --open_groups_;
}

void SvgWriter::colour_scale(double x, double y, double w, double h, int steps,
                             const std::string& top, const std::string& bottom,
                             const std::string& caption) {
  steps = std::max(steps, 2);
  begin_group("legend");
  const double band = h / steps;
  for (int s = 0; s < steps; ++s) {
    // Band s from the top: the colour of its centre value.
    const double t = 1 - (s + 0.5) / steps;
    // Overlap the next band by a hair so no seam shows between them.
    rect(x, y + s * band, w, s + 1 < steps ? band * 1.05 : band, SvgStyle::filled(colour_map(t)));
  }
  rect(x, y, w, h, SvgStyle::stroked({0, 0, 0}, 1));
  const double size = std::max(8.0, std::min(12.0, w * 0.8));
  text(x + w + 4, y + size * 0.35, top, size);
  text(x + w + 4, y + h + size * 0.35, bottom, size);
  if (!caption.empty()) text(x, y - size * 0.8, caption, size);
  end_group();
}

std::string SvgWriter::str() const {
  std::string doc = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  doc += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + number(width_) +
         "\" height=\"" + number(height_) + "\" viewBox=\"0 0 " + number(width_) + " " +
         number(height_) + "\">\n";
  doc += body_;
  for (int g = 0; g < open_groups_; ++g) doc += "</g>\n";
  doc += "</svg>\n";
  return doc;
}

void SvgWriter::save(const std::string& path) const { save_svg_text(path, str()); }

void save_svg_text(const std::string& path, const std::string& doc) {
  AtomicFile file(path);
  if (std::fwrite(doc.data(), 1, doc.size(), file.stream()) != doc.size())
    throw Error(Error::Code::CannotCreate, "cannot write " + path);
  file.commit();
}

}  // namespace vtm
