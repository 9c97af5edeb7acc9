// A small SVG document writer for the project's pictures (sizing-field
// slices, quality histograms, ...): rectangles, polygons, polylines, lines,
// text and groups, a viridis-like colour map and a colour-scale legend.
//
// Output is deterministic and compact: every number is printed with a fixed
// number of decimals (trailing zeros and "-0" removed), colours as #rrggbb,
// attributes in a fixed order. Coordinates are SVG user units (pixels), y
// pointing down.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace vtm {

// An 8-bit RGB colour.
struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
  bool operator!=(const Rgb& o) const { return !(*this == o); }
};

// "#rrggbb".
std::string hex_colour(Rgb c);

// A perceptually ordered colour map like matplotlib's viridis (dark purple
// at 0, blue, teal, green, yellow at 1), piecewise linear in RGB between a
// few control points of that map. t is clamped to [0, 1]; NaN gives the
// colour of 0.
Rgb colour_map(double t);

// How a shape is painted. A shape without fill (has_fill false) is
// fill="none"; without stroke, it has no stroke attribute at all.
struct SvgStyle {
  bool has_fill = false;
  Rgb fill;
  bool has_stroke = false;
  Rgb stroke;
  double stroke_width = 1;
  double opacity = 1;  // fill-opacity when < 1

  static SvgStyle filled(Rgb c) {
    SvgStyle s;
    s.has_fill = true;
    s.fill = c;
    return s;
  }
  static SvgStyle stroked(Rgb c, double width) {
    SvgStyle s;
    s.has_stroke = true;
    s.stroke = c;
    s.stroke_width = width;
    return s;
  }
};

// Builds one SVG document in memory.
//
//   SvgWriter svg(640, 480);
//   svg.rect(0, 0, 640, 480, SvgStyle::filled({255, 255, 255}));
//   svg.text(10, 20, "title", 14);
//   svg.save("out.svg");  // atomic
class SvgWriter {
 public:
  // A width x height canvas; numbers printed with `decimals` decimals
  // (0..6; 2 is plenty for pictures a few hundred units wide).
  SvgWriter(double width, double height, int decimals = 2);

  void rect(double x, double y, double w, double h, const SvgStyle& style);
  // n points, xy[2i], xy[2i+1].
  void polygon(const double* xy, size_t n, const SvgStyle& style);
  void polyline(const double* xy, size_t n, const SvgStyle& style);
  void line(double x0, double y0, double x1, double y1, const SvgStyle& style);
  // Text at (x, y) (the baseline); anchor is "start", "middle" or "end".
  // The text is escaped (& < > " ').
  void text(double x, double y, const std::string& text, double size, Rgb colour = {},
            const char* anchor = "start");
  // <g id="ID" ATTRIBUTES> ... </g>; groups nest. An empty id gives no id
  // attribute; `attributes` is copied verbatim (e.g.
  // "shape-rendering=\"crispEdges\"").
  void begin_group(const std::string& id, const std::string& attributes = "");
  void end_group();

  // A vertical colour-scale legend: the box [x, x+w] x [y, y+h] filled with
  // `steps` bands of colour_map (1 at the top, 0 at the bottom), framed,
  // with the labels `top` and `bottom` to its right and `caption` above it.
  // Drawn in a group with id "legend".
  void colour_scale(double x, double y, double w, double h, int steps, const std::string& top,
                    const std::string& bottom, const std::string& caption);

  // The number as it is printed in the document (fixed decimals, trailing
  // zeros removed, no "-0").
  std::string number(double v) const;

  // The complete document (closes open groups in the returned text only).
  std::string str() const;
  // Writes str() to path atomically; throws Error(CannotCreate).
  void save(const std::string& path) const;

 private:
  void style_attributes(const SvgStyle& s);
  void points_attribute(const double* xy, size_t n);

  double width_, height_;
  int decimals_;
  int open_groups_ = 0;
  std::string body_;
};

// Writes the text of an SVG document to path atomically; throws
// Error(CannotCreate).
void save_svg_text(const std::string& path, const std::string& doc);

// Escapes & < > " ' for XML text and attribute values.
std::string xml_escape(const std::string& s);

}  // namespace vtm
