// Compiled as part of vtm.cpp. The sizing-field cross-section picture.
#include "slice_picture.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "../../vtm.h"
#include "../../vtm/domain/aabb_tree.h"
#include "../../vtm/io/atomic_file.h"
#include "../../vtm/domain/inside.h"
#include "svg.h"

namespace vtm {

namespace slice_picture_detail {

void plane_axes(int axis, int& u, int& v) {
  if (axis < 0 || axis > 2) throw Error(Error::Code::Usage, "slice: the axis must be x, y or z");
  u = axis == 0 ? 1 : 0;
  v = axis == 2 ? 1 : 2;
}

std::string format_g(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

const Rgb kOutside = {235, 235, 235};
const Rgb kWhite = {255, 255, 255};
const Rgb kBlack = {0, 0, 0};

}  // namespace slice_picture_detail

std::vector<std::vector<double>> plane_trace(const Surface& s, int axis, double value) {
  using namespace slice_picture_detail;
  int ua, va;
  plane_axes(axis, ua, va);
  const size_t nt = s.num_triangles();
  // One segment per crossed triangle; its two ends are on edges, keyed by
  // (lower vertex, higher vertex).
  struct End {
    uint64_t edge;
    double u, v;
  };
  std::vector<End> ends;  // 2 per segment
  auto above = [&](uint32_t a) { return s.points[3 * size_t(a) + axis] >= value; };
  for (size_t t = 0; t < nt; ++t) {
    const uint32_t* tri = &s.triangles[3 * t];
    int crossed = 0;
    End e[2];
    for (int k = 0; k < 3 && crossed < 2; ++k) {
      uint32_t a = tri[k], b = tri[(k + 1) % 3];
      if (above(a) == above(b)) continue;
      if (a > b) std::swap(a, b);
      const double* pa = &s.points[3 * size_t(a)];
      const double* pb = &s.points[3 * size_t(b)];
      const double da = pa[axis] - value, db = pb[axis] - value;
      const double f = da / (da - db);  // da != db: the signs differ
      e[crossed].edge = (uint64_t(a) << 32) | b;
      e[crossed].u = pa[ua] + f * (pb[ua] - pa[ua]);
      e[crossed].v = pa[va] + f * (pb[va] - pa[va]);
      ++crossed;
    }
    if (crossed == 2) {
      ends.push_back(e[0]);
      ends.push_back(e[1]);
    }
  }
  const size_t nseg = ends.size() / 2;
  // Ends sorted by edge, to find the segment across each edge.
  std::vector<uint32_t> by_edge(ends.size());
  for (size_t i = 0; i < ends.size(); ++i) by_edge[i] = uint32_t(i);
  std::sort(by_edge.begin(), by_edge.end(), [&](uint32_t a, uint32_t b) {
    return ends[a].edge < ends[b].edge || (ends[a].edge == ends[b].edge && a < b);
  });
  // The other end (of another segment) on the same edge as end i, or -1.
  auto partner = [&](size_t i) -> long long {
    auto lo = std::lower_bound(by_edge.begin(), by_edge.end(), ends[i].edge,
                               [&](uint32_t a, uint64_t key) { return ends[a].edge < key; });
    for (auto it = lo; it != by_edge.end() && ends[*it].edge == ends[i].edge; ++it)
      if (*it / 2 != i / 2) return (long long)(*it);
    return -1;
  };
  std::vector<uint8_t> used(nseg, 0);
  std::vector<std::vector<double>> out;
  auto push = [](std::vector<double>& line, const End& e) {
    const size_t m = line.size();
    if (m >= 2 && line[m - 2] == e.u && line[m - 1] == e.v) return;  // a vertex on the plane
    line.push_back(e.u);
    line.push_back(e.v);
  };
  for (size_t s0 = 0; s0 < nseg; ++s0) {
    if (used[s0]) continue;
    used[s0] = 1;
    // Forward from end 1 of s0; then, if the loop did not close, backward
    // from end 0.
    std::vector<double> forward, backward;
    push(forward, ends[2 * s0]);
    push(forward, ends[2 * s0 + 1]);
    bool closed = false;
    size_t at = 2 * s0 + 1;
    for (;;) {
      const long long p = partner(at);
      if (p < 0) break;
      const size_t seg = size_t(p) / 2;
      if (seg == s0) {
        closed = true;
        break;
      }
      if (used[seg]) break;
      used[seg] = 1;
      at = size_t(p) ^ 1;  // the segment's other end
      push(forward, ends[at]);
    }
    if (!closed) {
      at = 2 * s0;
      for (;;) {
        const long long p = partner(at);
        if (p < 0) break;
        const size_t seg = size_t(p) / 2;
        if (used[seg]) break;
        used[seg] = 1;
        at = size_t(p) ^ 1;
        push(backward, ends[at]);
      }
    }
    std::vector<double> line;
    for (size_t k = backward.size(); k >= 2; k -= 2) {
      line.push_back(backward[k - 2]);
      line.push_back(backward[k - 1]);
    }
    line.insert(line.end(), forward.begin(), forward.end());
    if (closed && line.size() >= 2 &&
        (line[0] != line[line.size() - 2] || line[1] != line.back())) {
      line.push_back(line[0]);
      line.push_back(line[1]);
    }
    if (line.size() >= 4) out.push_back(std::move(line));
  }
  return out;
}

SliceField make_slice(const SizingGrid& field, const Surface& surface, int axis, double value) {
  using namespace slice_picture_detail;
  SliceField sl;
  plane_axes(axis, sl.u_axis, sl.v_axis);
  sl.axis = axis;
  sl.value = value;
  const GridSpec& g = field.grid;
  sl.nu = g.n[sl.u_axis];
  sl.nv = g.n[sl.v_axis];
  sl.u0 = g.origin[sl.u_axis];
  sl.v0 = g.origin[sl.v_axis];
  sl.h = g.h;
  const size_t cells = size_t(sl.nu) * size_t(sl.nv);
  sl.mu.assign(cells, 0.0f);
  sl.inside.assign(cells, 0);
  AabbTree tree(surface);
  std::vector<double> us(size_t(sl.nu));
  for (int i = 0; i < sl.nu; ++i) us[size_t(i)] = sl.u0 + sl.h * i;
  double lo = INFINITY, hi = -INFINITY;
  for (int j = 0; j < sl.nv; ++j) {
    double p[3];
    p[axis] = value;
    p[sl.u_axis] = sl.u0;
    p[sl.v_axis] = sl.v0 + sl.h * j;
    uint8_t* row = &sl.inside[size_t(j) * size_t(sl.nu)];
    inside_line(tree, sl.u_axis, p, us.data(), us.size(), row);
    for (int i = 0; i < sl.nu; ++i) {
      p[sl.u_axis] = us[size_t(i)];
      const double m = field.eval(p);
      sl.mu[size_t(j) * size_t(sl.nu) + size_t(i)] = float(m);
      if (row[i]) {
        ++sl.inside_cells;
        lo = std::min(lo, double(float(m)));
        hi = std::max(hi, double(float(m)));
      }
    }
  }
  if (sl.inside_cells > 0) {
    sl.mu_min = lo;
    sl.mu_max = hi;
  }
  sl.trace = plane_trace(surface, axis, value);
  return sl;
}

void slice_scale(const SliceField& sl, double& lo, double& hi, bool& uniform) {
  lo = sl.mu_min;
  hi = sl.mu_max;
  if (sl.scale_lo < sl.scale_hi) {
    lo = sl.scale_lo;
    hi = sl.scale_hi;
  }
  uniform = !(hi - lo > 1e-6 * std::abs(hi));
}

Rgb slice_colour(const SliceField& sl, double mu) {
  double lo, hi;
  bool uniform;
  slice_scale(sl, lo, hi, uniform);
  if (uniform) return colour_map(0.5);
  return colour_map((mu - lo) / (hi - lo));
}

namespace slice_picture_detail {

const char* axis_name(int a) { return a == 0 ? "x" : a == 1 ? "y" : "z"; }

// Page layout shared by the SVG and the PNG: the plot's position and scale.
struct Layout {
  double left, top, cell, plot_w, plot_h, width, height, legend_x, legend_y, legend_h;
};

Layout layout(const SliceField& sl, double cell) {
  Layout L;
  L.left = 40;
  L.top = 36;
  L.cell = cell;
  L.plot_w = sl.nu * cell;
  L.plot_h = sl.nv * cell;
  L.legend_x = L.left + L.plot_w + 24;
  L.legend_y = L.top + 24;
  L.legend_h = std::max(60.0, std::min(300.0, L.plot_h - 40));
  L.width = L.legend_x + 90;
  L.height = std::max(L.top + L.plot_h + 36, L.legend_y + L.legend_h + 24);
  return L;
}

// Plane (u, v) to page coordinates (y down).
void to_page(const SliceField& sl, const Layout& L, double u, double v, double& x, double& y) {
  x = L.left + (u - (sl.u0 - 0.5 * sl.h)) / sl.h * L.cell;
  y = L.top + ((sl.v0 + (sl.nv - 0.5) * sl.h) - v) / sl.h * L.cell;
}

}  // namespace slice_picture_detail

std::string slice_svg(const SliceField& sl, const std::string& title) {
  using namespace slice_picture_detail;
  const double cell = std::max(0.5, std::floor(100 * 560.0 / std::max(sl.nu, sl.nv)) / 100);
  const Layout L = layout(sl, cell);
  SvgWriter svg(L.width, L.height, 2);
  svg.rect(0, 0, L.width, L.height, SvgStyle::filled(kWhite));
  svg.text(L.left, 22, title, 14);
  svg.rect(L.left, L.top, L.plot_w, L.plot_h, SvgStyle::filled(kOutside));
  svg.begin_group("cells", "shape-rendering=\"crispEdges\"");
  for (int j = 0; j < sl.nv; ++j)
    for (int i = 0; i < sl.nu; ++i) {
      const size_t c = size_t(j) * size_t(sl.nu) + size_t(i);
      if (!sl.inside[c]) continue;
      svg.rect(L.left + i * cell, L.top + (sl.nv - 1 - j) * cell, cell, cell,
               SvgStyle::filled(slice_colour(sl, sl.mu[c])));
    }
  svg.end_group();
  svg.begin_group("trace");
  std::vector<double> page;
  for (const std::vector<double>& line : sl.trace) {
    page.resize(line.size());
    for (size_t k = 0; k < line.size(); k += 2)
      to_page(sl, L, line[k], line[k + 1], page[k], page[k + 1]);
    svg.polyline(page.data(), page.size() / 2, SvgStyle::stroked(kBlack, 1.5));
  }
  svg.end_group();
  svg.rect(L.left, L.top, L.plot_w, L.plot_h, SvgStyle::stroked({120, 120, 120}, 1));
  // The plane's extent at the corners, and the axes' names.
  const double u_lo = sl.u0 - 0.5 * sl.h, u_hi = sl.u0 + (sl.nu - 0.5) * sl.h;
  const double v_lo = sl.v0 - 0.5 * sl.h, v_hi = sl.v0 + (sl.nv - 0.5) * sl.h;
  svg.text(L.left, L.top + L.plot_h + 14, format_g(u_lo), 10);
  svg.text(L.left + L.plot_w, L.top + L.plot_h + 14, format_g(u_hi), 10, kBlack, "end");
  svg.text(L.left + 0.5 * L.plot_w, L.top + L.plot_h + 14, axis_name(sl.u_axis), 12, kBlack,
           "middle");
  svg.text(L.left - 4, L.top + L.plot_h, format_g(v_lo), 10, kBlack, "end");
  svg.text(L.left - 4, L.top + 10, format_g(v_hi), 10, kBlack, "end");
  svg.text(L.left - 4, L.top + 0.5 * L.plot_h, axis_name(sl.v_axis), 12, kBlack, "end");
  double lo, hi;
  bool uniform;
  slice_scale(sl, lo, hi, uniform);
  if (uniform) {
    svg.begin_group("legend");
    svg.rect(L.legend_x, L.legend_y, 16, L.legend_h, SvgStyle::filled(colour_map(0.5)));
    svg.rect(L.legend_x, L.legend_y, 16, L.legend_h, SvgStyle::stroked(kBlack, 1));
    svg.text(L.legend_x + 20, L.legend_y + 4, format_g(hi), 10);
    svg.text(L.legend_x + 20, L.legend_y + 16, "(uniform)", 10);
    svg.text(L.legend_x, L.legend_y - 10, "mu", 10);
    svg.end_group();
  } else {
    svg.colour_scale(L.legend_x, L.legend_y, 16, L.legend_h, 64, format_g(hi), format_g(lo), "mu");
  }
  return svg.str();
}

namespace slice_picture_detail {

// 5x7 glyphs, one row per byte, bit 4 the leftmost pixel.
struct Glyph {
  char c;
  uint8_t rows[7];
};
const Glyph kFont[] = {
    {'0', {14, 17, 19, 21, 25, 17, 14}}, {'1', {4, 12, 4, 4, 4, 4, 14}},
    {'2', {14, 17, 1, 2, 4, 8, 31}},     {'3', {31, 2, 4, 2, 1, 17, 14}},
    {'4', {2, 6, 10, 18, 31, 2, 2}},     {'5', {31, 16, 30, 1, 1, 17, 14}},
    {'6', {6, 8, 16, 30, 17, 17, 14}},   {'7', {31, 1, 2, 4, 8, 8, 8}},
    {'8', {14, 17, 17, 14, 17, 17, 14}}, {'9', {14, 17, 17, 15, 1, 2, 12}},
    {'.', {0, 0, 0, 0, 0, 12, 12}},      {'-', {0, 0, 0, 31, 0, 0, 0}},
    {'+', {0, 4, 4, 31, 4, 4, 0}},       {'=', {0, 0, 31, 0, 31, 0, 0}},
    {',', {0, 0, 0, 0, 12, 4, 8}},       {'K', {17, 18, 20, 24, 20, 18, 17}},
    {'x', {0, 0, 17, 10, 4, 10, 17}},    {'y', {0, 0, 17, 17, 15, 1, 14}},
    {'z', {0, 0, 31, 2, 4, 8, 31}},      {'m', {0, 0, 26, 21, 21, 17, 17}},
    {'u', {0, 0, 17, 17, 17, 19, 13}},   {'e', {0, 0, 14, 17, 31, 16, 14}},
    {'o', {0, 0, 14, 17, 17, 17, 14}},   {'n', {0, 0, 22, 25, 17, 17, 17}},
    {'a', {0, 0, 14, 1, 15, 17, 15}},    {'i', {4, 0, 12, 4, 4, 4, 14}},
    {'f', {6, 9, 8, 28, 8, 8, 8}},       {'r', {0, 0, 22, 25, 16, 16, 16}},
};

class Canvas {
 public:
  explicit Canvas(RgbImage& im) : im_(im) {}
  void pixel(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= im_.width || y >= im_.height) return;
    uint8_t* p = im_.at(x, y);
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  void fill(int x, int y, int w, int h, Rgb c) {
    for (int b = y; b < y + h; ++b)
      for (int a = x; a < x + w; ++a) pixel(a, b, c);
  }
  void frame(int x, int y, int w, int h, Rgb c) {
    fill(x, y, w, 1, c);
    fill(x, y + h - 1, w, 1, c);
    fill(x, y, 1, h, c);
    fill(x + w - 1, y, 1, h, c);
  }
  // A line of the given thickness (a square brush), by stepping along the
  // longer axis.
  void line(double x0, double y0, double x1, double y1, int thick, Rgb c) {
    const double dx = x1 - x0, dy = y1 - y0;
    const int steps = std::max(1, int(std::ceil(std::max(std::abs(dx), std::abs(dy)))));
    const int off = (thick - 1) / 2;
    for (int s = 0; s <= steps; ++s) {
      const double f = double(s) / steps;
      const int x = int(std::floor(x0 + f * dx)), y = int(std::floor(y0 + f * dy));
      fill(x - off, y - off, thick, thick, c);
    }
  }
  // Text with its top-left corner at (x, y), glyphs scaled by `scale`.
  void text(int x, int y, const std::string& s, int scale, Rgb c) {
    for (char ch : s) {
      for (const Glyph& g : kFont)
        if (g.c == ch)
          for (int r = 0; r < 7; ++r)
            for (int b = 0; b < 5; ++b)
              if (g.rows[r] & (16 >> b)) fill(x + b * scale, y + r * scale, scale, scale, c);
      x += 6 * scale;
    }
  }
  static int text_width(const std::string& s, int scale) { return int(s.size()) * 6 * scale; }

 private:
  RgbImage& im_;
};

}  // namespace slice_picture_detail

RgbImage slice_image(const SliceField& sl, const std::string& title, int ppc) {
  using namespace slice_picture_detail;
  if (ppc < 1 || ppc > 64)
    throw Error(Error::Code::Usage, "slice: pixels per cell must be in 1..64");
  if (sl.nu <= 0 || sl.nv <= 0) throw Error(Error::Code::Usage, "slice: the slice is empty");
  const Layout L = layout(sl, ppc);
  RgbImage im(int(std::ceil(L.width)), int(std::ceil(L.height)), 255, 255, 255);
  Canvas cv(im);
  const int left = int(L.left), top = int(L.top);
  cv.text(left, 10, title, 2, kBlack);
  for (int j = 0; j < sl.nv; ++j)
    for (int i = 0; i < sl.nu; ++i) {
      const size_t c = size_t(j) * size_t(sl.nu) + size_t(i);
      const Rgb colour = sl.inside[c] ? slice_colour(sl, sl.mu[c]) : kOutside;
      cv.fill(left + i * ppc, top + (sl.nv - 1 - j) * ppc, ppc, ppc, colour);
    }
  const int thick = ppc >= 4 ? 2 : 1;
  for (const std::vector<double>& line : sl.trace)
    for (size_t k = 2; k < line.size(); k += 2) {
      double x0, y0, x1, y1;
      to_page(sl, L, line[k - 2], line[k - 1], x0, y0);
      to_page(sl, L, line[k], line[k + 1], x1, y1);
      cv.line(x0, y0, x1, y1, thick, kBlack);
    }
  cv.frame(left - 1, top - 1, int(L.plot_w) + 2, int(L.plot_h) + 2, {120, 120, 120});
  // The legend: a bar of the colour map, max at the top.
  const int lx = int(L.legend_x), ly = int(L.legend_y), lh = int(L.legend_h);
  double lo, hi;
  bool uniform;
  slice_scale(sl, lo, hi, uniform);
  for (int r = 0; r < lh; ++r)
    cv.fill(lx, ly + r, 16, 1, uniform ? colour_map(0.5) : colour_map(1 - (r + 0.5) / lh));
  cv.frame(lx - 1, ly - 1, 18, lh + 2, kBlack);
  cv.text(lx, ly - 12, "mu", 1, kBlack);
  cv.text(lx + 22, ly - 3, format_g(hi), 1, kBlack);
  if (uniform)
    cv.text(lx + 22, ly + 7, "uniform", 1, kBlack);
  else
    cv.text(lx + 22, ly + lh - 4, format_g(lo), 1, kBlack);
  // The plane's extent and the axes' names.
  const int below = top + int(L.plot_h) + 6;
  const double u_lo = sl.u0 - 0.5 * sl.h, u_hi = sl.u0 + (sl.nu - 0.5) * sl.h;
  const double v_lo = sl.v0 - 0.5 * sl.h, v_hi = sl.v0 + (sl.nv - 0.5) * sl.h;
  cv.text(left, below, format_g(u_lo), 1, kBlack);
  const std::string uh = format_g(u_hi);
  cv.text(left + int(L.plot_w) - Canvas::text_width(uh, 1), below, uh, 1, kBlack);
  cv.text(left + int(L.plot_w) / 2, below, axis_name(sl.u_axis), 2, kBlack);
  const std::string vl = format_g(v_lo), vh = format_g(v_hi);
  cv.text(left - 4 - Canvas::text_width(vl, 1), top + int(L.plot_h) - 7, vl, 1, kBlack);
  cv.text(left - 4 - Canvas::text_width(vh, 1), top, vh, 1, kBlack);
  cv.text(left - 16, top + int(L.plot_h) / 2 - 7, axis_name(sl.v_axis), 2, kBlack);
  return im;
}

void write_slice_picture(const std::string& path, const SliceField& sl, const std::string& title) {
  std::string ext;
  const size_t dot = path.find_last_of('.');
  if (dot != std::string::npos && path.find('/', dot) == std::string::npos)
    ext = path.substr(dot + 1);
  for (char& c : ext) c = char(std::tolower((unsigned char)c));
  if (ext == "svg") {
    const std::string doc = slice_svg(sl, title);
    AtomicFile file(path);
    if (std::fwrite(doc.data(), 1, doc.size(), file.stream()) != doc.size())
      throw Error(Error::Code::CannotCreate, "cannot write " + path);
    file.commit();
  } else if (ext == "png") {
    const int ppc = std::max(2, std::min(64, 600 / std::max(1, std::max(sl.nu, sl.nv))));
    write_png(path, slice_image(sl, title, ppc));
  } else {
    throw Error(Error::Code::Usage, "the picture's file name must end in .svg or .png: " + path);
  }
}

}  // namespace vtm
