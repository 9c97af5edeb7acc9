// Compiled as part of vtm.cpp (after quality.cpp and svg.cpp). The
// histogram and cutaway pictures of a tet mesh (mesh_pictures.h).
#include "mesh_pictures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "svg.h"
#include "../../vtm/util/vec3.h"

namespace vtm {

// A named namespace: vtm.cpp is one translation unit.
namespace pictures_detail {

const Rgb kBlack{0, 0, 0};
const Rgb kWhite{255, 255, 255};
const Rgb kAxis{60, 60, 60};
const Rgb kGrid{225, 225, 225};
const Rgb kColourA{59, 111, 182};  // blue: the first report
const Rgb kColourB{232, 134, 42};  // orange: the second report
const Rgb kDihedralBar{96, 128, 160};
const Rgb kEdge{26, 26, 26};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string with_thousands(size_t n) {
  std::string s = std::to_string(n), out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (i && (s.size() - i) % 3 == 0) out += ',';
    out += s[i];
  }
  return out;
}

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `ticks`
// intervals up to top.
double nice_step(double top, int ticks) {
  if (!(top > 0)) return 1;
  const double raw = top / ticks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / p;
  return (m <= 1 ? 1 : m <= 2 ? 2 : m <= 5 ? 5 : 10) * p;
}

// One data series of a histogram panel.
struct Series {
  const size_t* counts = nullptr;
  double total = 0;  // for percentages
  Rgb colour;
  bool colour_by_bin = false;  // bars coloured by colour_map of the bin centre
  // Marker lines: value and label.
  std::vector<std::pair<double, std::string>> markers;
  bool dashed = false;
};

struct Panel {
  double x, y, w, h;  // the plot area
  int bins;
  double lo, hi;        // the x range
  double major, minor;  // x tick steps
  int decimals;         // of the x tick labels
  std::string title, x_title, y_title;
  bool percent = false;
};

double count_value(const Series& s, int i, bool percent) {
  const double c = double(s.counts[i]);
  return percent ? (s.total > 0 ? 100.0 * c / s.total : 0.0) : c;
}

// A count label above a bar whose top centre is (cx, top): horizontal when
// it fits in `room` pixels, else rotated to read upwards.
void count_label(SvgWriter& svg, double cx, double top, double room, size_t count) {
  const std::string t = std::to_string(count);
  const double size = 9;
  if (t.size() * size * 0.6 <= room) {
    svg.text(cx, top - 3, t, size, kAxis, "middle");
  } else {
    const std::string at = svg.number(cx + size * 0.35) + " " + svg.number(top - 3);
    svg.begin_group("", "transform=\"rotate(-90 " + at + ")\"");
    svg.text(cx + size * 0.35, top - 3, t, size, kAxis);
    svg.end_group();
  }
}

void draw_panel(SvgWriter& svg, const Panel& P, const std::vector<Series>& series,
                const char* const ids[]) {
  // The vertical range: the largest bar plus room for its label.
  double top = 0;
  for (const Series& s : series)
    for (int i = 0; i < P.bins; ++i) top = std::max(top, count_value(s, i, P.percent));
  double step = nice_step(top * 1.2, 5);
  if (!P.percent && step < 1) step = 1;
  const double ymax = std::max(step, std::ceil(top * 1.2 / step) * step);
  const auto X = [&](double v) { return P.x + (v - P.lo) / (P.hi - P.lo) * P.w; };
  const auto Y = [&](double v) { return P.y + P.h - v / ymax * P.h; };

  svg.text(P.x, P.y - 10, P.title, 13, kBlack);
  // Horizontal grid lines and the y ticks.
  for (int k = 0; k * step <= ymax * (1 + 1e-9); ++k) {
    const double v = k * step, y = Y(v);
    if (k) svg.line(P.x, y, P.x + P.w, y, SvgStyle::stroked(kGrid, 1));
    svg.line(P.x - 4, y, P.x, y, SvgStyle::stroked(kAxis, 1));
    std::string label =
        P.percent ? fmt(step < 1 ? "%.1f" : "%.0f", v) : with_thousands(size_t(v + 0.5));
    svg.text(P.x - 6, y + 3.5, label, 10, kAxis, "end");
  }
  // The bars: one rect per bin and series, side by side within the bin.
  const double bin_w = P.w / P.bins;
  const double gap = std::min(2.0, bin_w * 0.1);
  const double bar_w = (bin_w - 2 * gap) / double(series.size());
  for (size_t s = 0; s < series.size(); ++s) {
    svg.begin_group(ids[s]);
    for (int i = 0; i < P.bins; ++i) {
      const double v = count_value(series[s], i, P.percent);
      const double x = P.x + i * bin_w + gap + s * bar_w;
      const Rgb c = series[s].colour_by_bin ? colour_map((i + 0.5) / P.bins) : series[s].colour;
      SvgStyle st = SvgStyle::filled(c);
      st.has_stroke = true;
      st.stroke = {40, 40, 40};
      st.stroke_width = 0.5;
      svg.rect(x, Y(v), bar_w, Y(0) - Y(v), st);
    }
    svg.end_group();
  }
  svg.begin_group("");
  for (size_t s = 0; s < series.size(); ++s)
    for (int i = 0; i < P.bins; ++i) {
      const size_t c = series[s].counts[i];
      if (c == 0) continue;
      const double x = P.x + i * bin_w + gap + s * bar_w;
      count_label(svg, x + 0.5 * bar_w, Y(count_value(series[s], i, P.percent)),
                  series.size() > 1 ? bar_w - 1 : bar_w + gap, c);
    }
  svg.end_group();
  // The axes, x ticks and titles.
  svg.line(P.x, P.y + P.h, P.x + P.w, P.y + P.h, SvgStyle::stroked(kAxis, 1));
  svg.line(P.x, P.y, P.x, P.y + P.h, SvgStyle::stroked(kAxis, 1));
  const int minor_n = int(std::lround((P.hi - P.lo) / P.minor));
  for (int k = 0; k <= minor_n; ++k) {
    const double v = P.lo + k * P.minor;
    svg.line(X(v), P.y + P.h, X(v), P.y + P.h + 3, SvgStyle::stroked(kAxis, 1));
  }
  const int major_n = int(std::lround((P.hi - P.lo) / P.major));
  for (int k = 0; k <= major_n; ++k) {
    const double v = P.lo + k * P.major;
    svg.line(X(v), P.y + P.h, X(v), P.y + P.h + 6, SvgStyle::stroked(kAxis, 1));
    svg.text(X(v), P.y + P.h + 18, P.decimals ? fmt("%.1f", v) : fmt("%.0f", v), 10, kAxis,
             "middle");
  }
  svg.text(P.x + 0.5 * P.w, P.y + P.h + 34, P.x_title, 11, kBlack, "middle");
  const std::string at = svg.number(P.x - 48) + " " + svg.number(P.y + 0.5 * P.h);
  svg.begin_group("", "transform=\"rotate(-90 " + at + ")\"");
  svg.text(P.x - 48, P.y + 0.5 * P.h, P.y_title, 11, kBlack, "middle");
  svg.end_group();
  // Marker lines with their labels, one label row per marker.
  int row = 0;
  for (const Series& s : series) {
    const Rgb mc = series.size() > 1 ? s.colour : Rgb{200, 30, 30};
    svg.begin_group("", s.dashed ? "stroke-dasharray=\"6,3\"" : "");
    for (const auto& [value, label] : s.markers) {
      const double x = X(std::min(std::max(value, P.lo), P.hi));
      svg.line(x, P.y, x, P.y + P.h, SvgStyle::stroked(mc, 1.5));
      const bool right = x > P.x + 0.8 * P.w;  // keep the label inside the plot
      const double size = 10, ty = P.y + 12 + 12 * row++;
      // A white halo behind the label keeps it readable over bars.
      const double tw = label.size() * size * 0.58 + 4;
      const double tx = right ? x - 3 : x + 3;
      SvgStyle halo = SvgStyle::filled(kWhite);
      halo.opacity = 0.8;
      svg.rect(right ? tx - tw + 2 : tx - 2, ty - size + 1, tw, size + 2, halo);
      svg.text(tx, ty, label, size, mc == Rgb{200, 30, 30} ? mc : kBlack, right ? "end" : "start");
    }
    svg.end_group();
  }
}

std::vector<std::pair<double, std::string>> rr_markers(const QualityReport& r) {
  if (r.tets == 0) return {};
  return {{r.radius_ratio_min, "min " + fmt("%.3f", r.radius_ratio_min)},
          {r.radius_ratio_mean, "mean " + fmt("%.3f", r.radius_ratio_mean)}};
}
std::vector<std::pair<double, std::string>> dh_markers(const QualityReport& r) {
  if (r.tets == 0) return {};
  return {{r.dihedral_min, "min " + fmt("%.1f", r.dihedral_min) + "\xc2\xb0"},
          {r.dihedral_max, "max " + fmt("%.1f", r.dihedral_max) + "\xc2\xb0"}};
}

std::string summary(const QualityReport& r) {
  std::string s = with_thousands(r.vertices) + " vertices, " + with_thousands(r.tets) + " tets";
  if (r.tets) {
    s += "; radius ratio min " + fmt("%.3f", r.radius_ratio_min) + ", mean " +
         fmt("%.3f", r.radius_ratio_mean) + "; " + with_thousands(r.slivers) + " slivers (< " +
         fmt("%.2f", QualityReport::kSliverRadiusRatio) + "); dihedral " +
         fmt("%.1f", r.dihedral_min) + "\xc2\xb0 .. " + fmt("%.1f", r.dihedral_max) + "\xc2\xb0";
  }
  return s;
}

std::string display_name(const QualityReport& r, const char* fallback) {
  return r.name.empty() ? std::string(fallback) : r.name;
}

std::string histogram_document(const QualityReport& a, const QualityReport* b) {
  const bool two = b != nullptr;
  const double W = 900, left = 80, plot_w = W - left - 30, plot_h = 200;
  const double head = two ? 98 : 70;  // title and legend
  const double panel_h = plot_h + 90;
  const double H = head + 2 * panel_h + 10;
  SvgWriter svg(W, H, 2);
  svg.rect(0, 0, W, H, SvgStyle::filled(kWhite));
  const std::string name_a = display_name(a, "mesh"),
                    name_b = two ? display_name(*b, "other mesh") : "";
  svg.text(left, 24, two ? "Mesh quality: " + name_a + " vs " + name_b : "Mesh quality: " + name_a,
           16);
  if (!two) {
    svg.text(left, 44, summary(a), 11, kAxis);
  } else {
    // The legend: a swatch and the summary of each report.
    const QualityReport* r[2] = {&a, b};
    const std::string names[2] = {name_a, name_b};
    const Rgb colours[2] = {kColourA, kColourB};
    svg.begin_group("legend");
    for (int i = 0; i < 2; ++i) {
      const double y = 42 + 22 * i;
      SvgStyle st = SvgStyle::filled(colours[i]);
      st.has_stroke = true;
      st.stroke = {40, 40, 40};
      st.stroke_width = 0.5;
      svg.rect(left, y - 10, 14, 12, st);
      svg.text(left + 20, y, names[i] + ": " + summary(*r[i]), 11, kAxis);
    }
    svg.end_group();
  }

  Panel rr{left,
           head + 28,
           plot_w,
           plot_h,
           QualityReport::kRadiusRatioBins,
           0,
           1,
           0.1,
           0.05,
           1,
           "Radius ratio (1 = regular tetrahedron)",
           "radius ratio  3 \xc3\x97 inradius / circumradius",
           two ? "% of tets" : "tets",
           two};
  Panel dh{left,
           head + panel_h + 28,
           plot_w,
           plot_h,
           QualityReport::kDihedralBins,
           0,
           180,
           30,
           10,
           0,
           "Dihedral angles (6 per tetrahedron; 70.5\xc2\xb0 in the regular one)",
           "dihedral angle (degrees)",
           two ? "% of angles" : "angles",
           two};

  std::vector<Series> rs, ds;
  const QualityReport* reports[2] = {&a, b};
  for (int i = 0; i < (two ? 2 : 1); ++i) {
    const QualityReport& r = *reports[i];
    Series s;
    s.counts = r.radius_ratio_histogram.data();
    s.total = double(r.tets);
    s.colour = i ? kColourB : kColourA;
    s.colour_by_bin = !two;
    s.markers = rr_markers(r);
    s.dashed = i == 1;
    rs.push_back(s);
    Series d = s;
    d.counts = r.dihedral_histogram.data();
    d.total = 6.0 * double(r.tets);
    d.colour = two ? s.colour : kDihedralBar;
    d.colour_by_bin = false;
    d.markers = dh_markers(r);
    ds.push_back(d);
  }
  static const char* const kRrIds[2] = {"rr-a", "rr-b"};
  static const char* const kDhIds[2] = {"dh-a", "dh-b"};
  draw_panel(svg, rr, rs, kRrIds);
  draw_panel(svg, dh, ds, kDhIds);
  return svg.str();
}

}  // namespace pictures_detail

std::string histogram_svg(const QualityReport& a, const QualityReport* b) {
  return pictures_detail::histogram_document(a, b);
}

void write_histogram_svg(const std::string& path, const QualityReport& a, const QualityReport* b) {
  save_svg_text(path, histogram_svg(a, b));
}

// ---- the cutaway view ----------------------------------------------------

namespace pictures_detail {

using vec3::cross;
using vec3::dot;
inline bool normalise(double* v) {
  const double n = std::sqrt(dot(v, v));
  if (!(n > 0) || !std::isfinite(n)) return false;
  for (int k = 0; k < 3; ++k) v[k] /= n;
  return true;
}

// Facets of a positively oriented tet, counterclockwise seen from outside:
// facet k is opposite vertex k.
constexpr int kTetFacet[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

struct KeptFacet {
  uint32_t v[3];  // sorted
  uint32_t tet;
  uint8_t k;
};

struct DrawnFace {
  double depth;
  uint32_t key[3];  // sorted vertices: the tie-break
  double xy[6];
  Rgb colour;
};

std::string vec_text(const double* v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.3g, %.3g, %.3g)", v[0], v[1], v[2]);
  return buf;
}

// The unit view direction of options that are valid; Error(Usage) otherwise.
void check_cutaway_options(const CutawayOptions& o, double w[3]) {
  double n[3] = {o.normal[0], o.normal[1], o.normal[2]};
  for (int k = 0; k < 3; ++k) w[k] = o.view[k];
  if (!std::isfinite(dot(n, n)) || !normalise(n))
    throw Error(Error::Code::Usage,
                "cutaway: the plane normal " + vec_text(o.normal) + " must be finite and non-zero");
  if (!std::isfinite(dot(w, w)) || !normalise(w))
    throw Error(Error::Code::Usage,
                "cutaway: the view direction " + vec_text(o.view) + " must be finite and non-zero");
  if (!std::isnan(o.offset) && !std::isfinite(o.offset))
    throw Error(Error::Code::Usage,
                "cutaway: the plane offset must be finite (or NaN for the centre)");
  if (o.width < 200 || o.height < 150 || o.width > 20000 || o.height > 20000)
    throw Error(Error::Code::Usage, "cutaway: the canvas " + std::to_string(o.width) + " x " +
                                        std::to_string(o.height) +
                                        " is not within 200 x 150 .. 20000 x 20000");
}

// Which vertices the tets use; Error(BadInput) for an index out of range or
// a used vertex with a non-finite coordinate.
std::vector<char> used_vertices(const TetMesh& m) {
  const size_t nv = m.num_vertices(), nt = m.num_tets();
  if (m.points.size() % 3 || m.tets.size() % 4)
    throw Error(Error::Code::BadInput, "cutaway: points or tets array has a wrong size");
  const double* P = m.points.data();
  std::vector<char> used(nv, 0);
  for (size_t i = 0; i < 4 * nt; ++i) {
    const uint32_t v = m.tets[i];
    if (v >= nv)
      throw Error(Error::Code::BadInput, "cutaway: tet " + std::to_string(i / 4) +
                                             ": vertex index " + std::to_string(v) +
                                             " out of range (" + std::to_string(nv) + " vertices)");
    if (!used[v]) {
      used[v] = 1;
      for (int k = 0; k < 3; ++k)
        if (!std::isfinite(P[3 * v + k]))
          throw Error(Error::Code::BadInput, "cutaway: vertex " + std::to_string(v) + " of tet " +
                                                 std::to_string(i / 4) +
                                                 " has a non-finite coordinate");
    }
  }
  return used;
}

// The offset of the plane with the normal as given (not normalised):
// o.offset, or through the centre of the bounding box of the used vertices.
double plane_offset(const TetMesh& m, const std::vector<char>& used, const CutawayOptions& o) {
  const double* P = m.points.data();
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  bool first = true;
  for (size_t v = 0; v < used.size(); ++v) {
    if (!used[v]) continue;
    for (int k = 0; k < 3; ++k) {
      const double x = P[3 * v + k];
      lo[k] = first ? x : std::min(lo[k], x);
      hi[k] = first ? x : std::max(hi[k], x);
    }
    first = false;
  }
  const double centre[3] = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  return std::isnan(o.offset) ? dot(o.normal, centre) : o.offset;
}

// The facets of the tets kept (centroid c with normal . c < offset), sorted
// by their vertices: the boundary of the kept set is the facets that occur
// once. *kept: the number of tets kept.
std::vector<KeptFacet> kept_facets(const TetMesh& m, const double* normal, double offset,
                                   size_t* kept) {
  const double* P = m.points.data();
  std::vector<KeptFacet> facets;
  *kept = 0;
  for (size_t t = 0; t < m.num_tets(); ++t) {
    const uint32_t* tv = &m.tets[4 * t];
    double c[3] = {0, 0, 0};
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 3; ++k) c[k] += 0.25 * P[3 * tv[i] + k];
    if (!(dot(normal, c) < offset)) continue;
    ++*kept;
    for (int k = 0; k < 4; ++k) {
      KeptFacet f;
      for (int i = 0; i < 3; ++i) f.v[i] = tv[kTetFacet[k][i]];
      std::sort(f.v, f.v + 3);
      f.tet = uint32_t(t);
      f.k = uint8_t(k);
      facets.push_back(f);
    }
  }
  std::sort(facets.begin(), facets.end(), [](const KeptFacet& a, const KeptFacet& b) {
    if (a.v[0] != b.v[0]) return a.v[0] < b.v[0];
    if (a.v[1] != b.v[1]) return a.v[1] < b.v[1];
    if (a.v[2] != b.v[2]) return a.v[2] < b.v[2];
    return a.tet < b.tet;
  });
  return facets;
}

// The screen frame: right, up (SVG y is down) and the depth along the unit
// view direction w; a light from over the viewer's left shoulder.
struct ScreenFrame {
  double w[3], right[3], up[3], light[3];
};

ScreenFrame screen_frame(const double* w) {
  ScreenFrame s;
  std::copy(w, w + 3, s.w);
  double up0[3] = {0, 0, 1};
  if (std::fabs(w[2]) > 0.999) up0[0] = 0, up0[1] = 1, up0[2] = 0;
  cross(s.w, up0, s.right);
  normalise(s.right);
  cross(s.right, s.w, s.up);
  for (int k = 0; k < 3; ++k) s.light[k] = -w[k] + 0.5 * s.up[k] - 0.35 * s.right[k];
  normalise(s.light);
  return s;
}

// Facet f of the kept set projected and shaded, when it faces the viewer.
bool project_facet(const TetMesh& m, const KeptFacet& f, const ScreenFrame& s, DrawnFace& df) {
  const double* P = m.points.data();
  const uint32_t* tv = &m.tets[4 * size_t(f.tet)];
  const double* a = P + 3 * tv[kTetFacet[f.k][0]];
  const double* b = P + 3 * tv[kTetFacet[f.k][1]];
  const double* c = P + 3 * tv[kTetFacet[f.k][2]];
  const double* d = P + 3 * tv[f.k];  // the opposite vertex
  double u[3], v[3], nf[3], ad[3];
  for (int k = 0; k < 3; ++k) u[k] = b[k] - a[k], v[k] = c[k] - a[k], ad[k] = d[k] - a[k];
  cross(u, v, nf);
  // Outward: away from the opposite vertex (inverted tets included).
  if (dot(nf, ad) > 0)
    for (double& x : nf) x = -x;
  if (!(dot(nf, s.w) < 0)) return false;  // not facing the viewer
  const double* q[3] = {a, b, c};
  df.depth = 0;
  for (int e = 0; e < 3; ++e) {
    df.xy[2 * e] = dot(q[e], s.right);
    df.xy[2 * e + 1] = -dot(q[e], s.up);
    df.depth += dot(q[e], s.w) / 3;
  }
  std::copy(f.v, f.v + 3, df.key);
  normalise(nf);
  const double lambert = std::max(0.0, dot(nf, s.light));
  const double shade = 0.62 + 0.38 * lambert;
  const double rr = tet_radius_ratio(P + 3 * tv[0], P + 3 * tv[1], P + 3 * tv[2], P + 3 * tv[3]);
  const Rgb base = colour_map(rr);
  df.colour = {uint8_t(std::lround(base.r * shade)), uint8_t(std::lround(base.g * shade)),
               uint8_t(std::lround(base.b * shade))};
  return true;
}

// The boundary facets of the kept set that face the viewer, farthest first
// (painter's algorithm), ties by the vertex indices.
std::vector<DrawnFace> drawn_faces(const TetMesh& m, const std::vector<KeptFacet>& facets,
                                   const ScreenFrame& s) {
  std::vector<DrawnFace> faces;
  for (size_t i = 0; i < facets.size();) {
    size_t j = i + 1;
    while (j < facets.size() && facets[j].v[0] == facets[i].v[0] &&
           facets[j].v[1] == facets[i].v[1] && facets[j].v[2] == facets[i].v[2])
      ++j;
    DrawnFace df;
    if (j - i == 1 && project_facet(m, facets[i], s, df)) faces.push_back(df);
    i = j;
  }
  std::sort(faces.begin(), faces.end(), [](const DrawnFace& a, const DrawnFace& b) {
    if (a.depth != b.depth) return a.depth > b.depth;
    return std::lexicographical_compare(a.key, a.key + 3, b.key, b.key + 3);
  });
  return faces;
}

// Where the faces go on the canvas: the drawing area left of the legend
// strip, and the map screen = offset + scale * frame coordinates.
struct CutawayLayout {
  double width, height;
  double legend_w = 110, margin = 16, top = 48;
  double area_w, area_h;
  double scale = 1, ox, oy;
  double edge_w;  // of the face outlines
};

CutawayLayout fit_faces(const std::vector<DrawnFace>& faces, const CutawayOptions& o) {
  CutawayLayout L;
  L.width = o.width;
  L.height = o.height;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  for (size_t f = 0; f < faces.size(); ++f)
    for (int e = 0; e < 3; ++e) {
      const double x = faces[f].xy[2 * e], y = faces[f].xy[2 * e + 1];
      if (f == 0 && e == 0) x0 = x1 = x, y0 = y1 = y;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  L.area_w = L.width - L.legend_w - 2 * L.margin;
  L.area_h = L.height - L.top - L.margin;
  const double span = std::max(x1 - x0, y1 - y0);
  if (span > 0)
    L.scale = std::min(L.area_w / std::max(x1 - x0, 1e-9 * span),
                       L.area_h / std::max(y1 - y0, 1e-9 * span));
  L.ox = L.margin + 0.5 * L.area_w - L.scale * 0.5 * (x0 + x1);
  L.oy = L.top + 0.5 * L.area_h - L.scale * 0.5 * (y0 + y1);
  // Edge width from the typical face size on screen.
  double mean_edge = 0;
  for (const DrawnFace& f : faces) {
    const double ux = f.xy[2] - f.xy[0], uy = f.xy[3] - f.xy[1];
    const double vx = f.xy[4] - f.xy[0], vy = f.xy[5] - f.xy[1];
    mean_edge += std::sqrt(std::fabs(ux * vy - uy * vx)) * L.scale;
  }
  if (!faces.empty()) mean_edge /= double(faces.size());
  L.edge_w = std::min(0.6, std::max(0.15, 0.04 * mean_edge));
  return L;
}

std::string cutaway_picture(const std::vector<DrawnFace>& faces, const CutawayLayout& L,
                            const CutawayOptions& o, size_t kept, size_t tets, double offset) {
  SvgWriter svg(L.width, L.height, 2);
  svg.rect(0, 0, L.width, L.height, SvgStyle::filled(kWhite));
  char caption[256];
  std::snprintf(caption, sizeof caption,
                "Cutaway: %s of %s tets kept (normal . x < %.4g), %s faces drawn",
                with_thousands(kept).c_str(), with_thousands(tets).c_str(), offset,
                with_thousands(faces.size()).c_str());
  svg.text(L.margin, 20, caption, 13);
  svg.text(L.margin, 37,
           "plane normal " + vec_text(o.normal) + ", view " + vec_text(o.view) +
               "; faces coloured by the radius ratio of their tet",
           10, kAxis);
  svg.begin_group("faces", "stroke=\"" + hex_colour(kEdge) + "\" stroke-width=\"" +
                               svg.number(L.edge_w) + "\" stroke-linejoin=\"round\"");
  for (const DrawnFace& f : faces) {
    double xy[6];
    for (int e = 0; e < 3; ++e) {
      xy[2 * e] = L.ox + L.scale * f.xy[2 * e];
      xy[2 * e + 1] = L.oy + L.scale * f.xy[2 * e + 1];
    }
    svg.polygon(xy, 3, SvgStyle::filled(f.colour));
  }
  svg.end_group();
  if (faces.empty())
    svg.text(
        L.margin + 0.5 * L.area_w, L.top + 0.5 * L.area_h,
        kept ? "no face of the kept tets faces the viewer" : "no tet on the kept side of the plane",
        14, kAxis, "middle");
  const double lx = L.width - L.legend_w + 20, ly = L.top + 20;
  const double lh = std::min(260.0, L.height - L.top - 60);
  svg.colour_scale(lx, ly, 18, lh, 50, "1", "0", "radius ratio");
  svg.text(lx + 22, ly + 0.5 * lh + 3.5, "0.5", 10);
  return svg.str();
}

std::string cutaway_document(const TetMesh& m, const CutawayOptions& o, size_t* faces_out) {
  double w[3];
  check_cutaway_options(o, w);
  const std::vector<char> used = used_vertices(m);
  const double offset = plane_offset(m, used, o);
  size_t kept = 0;
  const std::vector<KeptFacet> facets = kept_facets(m, o.normal, offset, &kept);
  const std::vector<DrawnFace> faces = drawn_faces(m, facets, screen_frame(w));
  if (faces_out) *faces_out = faces.size();
  return cutaway_picture(faces, fit_faces(faces, o), o, kept, m.num_tets(), offset);
}

}  // namespace pictures_detail

std::string cutaway_svg(const TetMesh& m, const CutawayOptions& options, size_t* faces) {
  return pictures_detail::cutaway_document(m, options, faces);
}

void write_cutaway_svg(const std::string& path, const TetMesh& m, const CutawayOptions& options) {
  save_svg_text(path, cutaway_svg(m, options));
}

}  // namespace vtm
