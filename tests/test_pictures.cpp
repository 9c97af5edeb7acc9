// The SVG pictures of a tet mesh (examples/pictures/mesh_pictures.h) and their CLI
// options (--histogram, --cutaway, --compare, --cut-normal, --cut-offset,
// --view on `vtm quality` and `vtm mesh`).
//
//  - The files parse as XML (python's xml.etree.ElementTree), the histogram
//    has one bar per bin (20 + 18, and 20 + 18 more with an overlay) whose
//    heights are proportional to the counts, and the min / mean labels.
//  - The cutaway of a cube split into 6 tets has the polygon counts worked
//    out by hand for three views; the cutaway of a Delaunay mesh has, for
//    several planes and views, the number of kept-set boundary faces facing
//    the viewer, counted here independently; nearer faces are painted later.
//  - Same input, same bytes; a bad path is Error(CannotCreate); bad options
//    are Error(Usage); 10^5 tets give a file of a few MB at most.
//  - Through the binary: the options write the files, bad values are usage
//    errors (64), an unwritable picture is 73.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "delaunay/delaunay.h"
#include "tests/cli_run.h"
#include "vtm.h"
#include "vtm/io/io_read_mesh.h"
#include "examples/pictures/mesh_pictures.h"
#include "vtm/report/quality.h"

namespace {

using vtm_test::read_file;
using vtm_test::run_vtm;

// What python's XML parser finds in an SVG file: "ok" then one line per
// element with an id: "ID RECTS POLYGONS", then "heights ID h h h ..." for
// the rects of the groups whose id starts with rr- or dh-, then "fills
// faces #.. #.." (the polygon fills in document order), then "texts" lines.
const char* kSvgSummary = R"PY(
import sys, xml.etree.ElementTree as ET
ns = '{http://www.w3.org/2000/svg}'
root = ET.parse(sys.argv[1]).getroot()
assert root.tag == ns + 'svg', root.tag
print('ok', len(list(root.iter())))
for g in root.iter(ns + 'g'):
    i = g.get('id')
    if not i:
        continue
    rects = [c for c in g if c.tag == ns + 'rect']
    polys = [c for c in g if c.tag == ns + 'polygon']
    print(i, len(rects), len(polys))
    if i.startswith('rr-') or i.startswith('dh-'):
        print('heights', i, ' '.join(r.get('height') for r in rects))
    if i == 'faces':
        print('fills', i, ' '.join(p.get('fill') for p in polys))
        w, h = float(root.get('width')), float(root.get('height'))
        inside = all(0 <= float(x) <= w and 0 <= float(y) <= h
                     for p in polys for xy in p.get('points').split() for x, y in [xy.split(',')])
        print('inside', i, int(inside))
for t in root.iter(ns + 'text'):
    print('text', t.text)
)PY";

struct SvgSummary {
  bool ok = false;
  std::map<std::string, std::pair<int, int>> groups;  // id -> rects, polygons
  std::map<std::string, std::vector<double>> heights;
  std::vector<std::string> fills;
  bool faces_inside = false;
  std::vector<std::string> texts;
  std::string raw;
};

SvgSummary summarise(const std::string& path) {
  static const std::string script = [] {
    const std::string path = vtm_test::temp_dir("pictures_py") + "/summary.py";
    vtm_test::write_file(path, kSvgSummary);
    return path;
  }();
  SvgSummary s;
  const std::string cmd = "/usr/bin/python3 " + script + " " + path + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe);
  char buf[4096];
  size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, pipe)) > 0) s.raw.append(buf, got);
  const int status = pclose(pipe);
  std::istringstream in(s.raw);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "ok") {
      s.ok = status == 0;
    } else if (word == "heights") {
      std::string id;
      ls >> id;
      double h;
      while (ls >> h) s.heights[id].push_back(h);
    } else if (word == "fills") {
      std::string id, f;
      ls >> id;
      while (ls >> f) s.fills.push_back(f);
    } else if (word == "inside") {
      std::string id;
      int v = 0;
      ls >> id >> v;
      s.faces_inside = v == 1;
    } else if (word == "text") {
      s.texts.push_back(line.substr(5));
    } else {
      int r = 0, p = 0;
      ls >> r >> p;
      s.groups[word] = {r, p};
    }
  }
  return s;
}

int polygons(const SvgSummary& s, const std::string& id = "faces") {
  auto it = s.groups.find(id);
  return it == s.groups.end() ? -1 : it->second.second;
}
int rects(const SvgSummary& s, const std::string& id) {
  auto it = s.groups.find(id);
  return it == s.groups.end() ? -1 : it->second.first;
}
bool has_text(const SvgSummary& s, const std::string& what) {
  for (const std::string& t : s.texts)
    if (t.find(what) != std::string::npos) return true;
  return false;
}

// The unit cube split into 6 positively oriented tets around the diagonal
// from corner 0 = (0,0,0) to corner 6 = (1,1,1).
vtm::TetMesh cube6() {
  static const int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                    {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  static const uint32_t kTets[6][4] = {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6},
                                       {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};
  vtm::TetMesh m;
  for (const auto& c : kCorner)
    for (int k = 0; k < 3; ++k) m.points.push_back(c[k]);
  for (const auto& t : kTets) {
    uint32_t v[4] = {t[0], t[1], t[2], t[3]};
    if (vtm::tet_volume(&m.points[3 * v[0]], &m.points[3 * v[1]], &m.points[3 * v[2]],
                        &m.points[3 * v[3]]) < 0)
      std::swap(v[2], v[3]);
    m.tets.insert(m.tets.end(), v, v + 4);
  }
  return m;
}

// The Delaunay tetrahedralization of a jittered n x n x n grid.
vtm::TetMesh grid_delaunay(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  vtm::TetMesh m;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        m.points.push_back(i + jitter(rng));
        m.points.push_back(j + jitter(rng));
        m.points.push_back(0.5 * k + 0.5 * jitter(rng));
      }
  vtm_delaunay::Delaunay d;
  d.build(m.points.data(), m.num_vertices());
  m.tets = d.finite_tets();
  return m;
}

// Independently of the library: the boundary faces of the kept tets
// (centroid . normal < offset) whose outward normal has a negative dot
// product with the view direction.
size_t expected_faces(const vtm::TetMesh& m, const double normal[3], double offset,
                      const double view[3]) {
  std::map<std::array<uint32_t, 3>, std::vector<std::pair<size_t, int>>> faces;
  const double* P = m.points.data();
  for (size_t t = 0; t < m.num_tets(); ++t) {
    double c = 0;
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 3; ++k) c += normal[k] * P[3 * m.tets[4 * t + i] + k] / 4;
    if (!(c < offset)) continue;
    for (int skip = 0; skip < 4; ++skip) {
      std::array<uint32_t, 3> f;
      int n = 0;
      for (int i = 0; i < 4; ++i)
        if (i != skip) f[n++] = m.tets[4 * t + i];
      std::sort(f.begin(), f.end());
      faces[f].push_back({t, skip});
    }
  }
  size_t visible = 0;
  for (const auto& [f, owners] : faces) {
    if (owners.size() != 1) continue;
    const uint32_t opposite = m.tets[4 * owners[0].first + owners[0].second];
    const double* a = P + 3 * f[0];
    const double* b = P + 3 * f[1];
    const double* c = P + 3 * f[2];
    const double* o = P + 3 * opposite;
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double nf[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                    u[0] * v[1] - u[1] * v[0]};
    const double side = nf[0] * (o[0] - a[0]) + nf[1] * (o[1] - a[1]) + nf[2] * (o[2] - a[2]);
    const double facing = nf[0] * view[0] + nf[1] * view[1] + nf[2] * view[2];
    // Outward is away from the opposite vertex.
    if ((side > 0 ? -facing : facing) < 0) ++visible;
  }
  return visible;
}

}  // namespace

TEST_CASE("histogram: one bar per bin, heights proportional to the counts, labels") {
  const std::string dir = vtm_test::temp_dir("pictures_hist");
  const vtm::TetMesh m = grid_delaunay(6, 3);
  vtm::QualityReport r = vtm::quality_report(m);
  r.name = "grid & <6>";  // escaped in the title
  REQUIRE(r.tets > 0);
  vtm::write_histogram_svg(dir + "/h.svg", r);
  const SvgSummary s = summarise(dir + "/h.svg");
  INFO(s.raw);
  REQUIRE(s.ok);
  CHECK(rects(s, "rr-a") == vtm::QualityReport::kRadiusRatioBins);
  CHECK(rects(s, "dh-a") == vtm::QualityReport::kDihedralBins);
  CHECK(rects(s, "rr-b") == -1);
  CHECK(rects(s, "dh-b") == -1);
  // Heights: proportional to the counts, zero for empty bins.
  const auto check_heights = [](const std::vector<double>& h, const size_t* counts, size_t bins) {
    REQUIRE(h.size() == bins);
    // The scale from the largest bar (least affected by the rounding).
    const size_t big = size_t(std::max_element(counts, counts + bins) - counts);
    REQUIRE(counts[big] > 0);
    const double scale = h[big] / double(counts[big]);
    for (size_t i = 0; i < bins; ++i) {
      CAPTURE(i);
      // 2 decimals in the file.
      CHECK(std::fabs(h[i] - scale * double(counts[i])) <= 0.011);
    }
  };
  check_heights(s.heights.at("rr-a"), r.radius_ratio_histogram.data(),
                r.radius_ratio_histogram.size());
  check_heights(s.heights.at("dh-a"), r.dihedral_histogram.data(), r.dihedral_histogram.size());
  char label[64];
  std::snprintf(label, sizeof label, "min %.3f", r.radius_ratio_min);
  CHECK(has_text(s, label));
  std::snprintf(label, sizeof label, "mean %.3f", r.radius_ratio_mean);
  CHECK(has_text(s, label));
  std::snprintf(label, sizeof label, "min %.1f", r.dihedral_min);
  CHECK(has_text(s, label));
  CHECK(has_text(s, "Mesh quality: grid & <6>"));
  // Every non-empty bin's count is printed.
  for (size_t c : r.radius_ratio_histogram)
    if (c) CHECK(has_text(s, std::to_string(c)));

  // Same input, same bytes; the file is histogram_svg's text.
  vtm::write_histogram_svg(dir + "/h2.svg", r);
  CHECK(read_file(dir + "/h.svg") == read_file(dir + "/h2.svg"));
  CHECK(read_file(dir + "/h.svg") == vtm::histogram_svg(r));
}

TEST_CASE("histogram: an overlay has 20 + 18 more bars, percentages, a legend") {
  const std::string dir = vtm_test::temp_dir("pictures_overlay");
  vtm::QualityReport a = vtm::quality_report(grid_delaunay(5, 1));
  vtm::QualityReport b = vtm::quality_report(grid_delaunay(8, 2));
  a.name = "first.mesh";
  b.name = "second.mesh";
  vtm::write_histogram_svg(dir + "/o.svg", a, &b);
  const SvgSummary s = summarise(dir + "/o.svg");
  INFO(s.raw);
  REQUIRE(s.ok);
  CHECK(rects(s, "rr-a") == 20);
  CHECK(rects(s, "dh-a") == 18);
  CHECK(rects(s, "rr-b") == 20);
  CHECK(rects(s, "dh-b") == 18);
  CHECK(rects(s, "legend") == 2);
  CHECK(has_text(s, "first.mesh: "));
  CHECK(has_text(s, "second.mesh: "));
  // Heights in percent of each report's total share one scale.
  const std::vector<double>& ha = s.heights.at("rr-a");
  const std::vector<double>& hb = s.heights.at("rr-b");
  const auto& ca = a.radius_ratio_histogram;
  const size_t big = size_t(std::max_element(ca.begin(), ca.end()) - ca.begin());
  REQUIRE(ca[big] > 0);
  const double scale = ha[big] / (100.0 * ca[big] / a.tets);
  for (int i = 0; i < 20; ++i) {
    CAPTURE(i);
    CHECK(std::fabs(ha[i] - scale * 100.0 * a.radius_ratio_histogram[i] / a.tets) <= 0.011);
    CHECK(std::fabs(hb[i] - scale * 100.0 * b.radius_ratio_histogram[i] / b.tets) <= 0.011);
  }
  CHECK(read_file(dir + "/o.svg") == vtm::histogram_svg(a, &b));
}

TEST_CASE("histogram: an empty report still gives the bars and axes") {
  const vtm::QualityReport empty;
  const std::string dir = vtm_test::temp_dir("pictures_empty");
  vtm::write_histogram_svg(dir + "/e.svg", empty);
  const SvgSummary s = summarise(dir + "/e.svg");
  INFO(s.raw);
  REQUIRE(s.ok);
  CHECK(rects(s, "rr-a") == 20);
  CHECK(rects(s, "dh-a") == 18);
  for (double h : s.heights.at("rr-a")) CHECK(h == 0);
}

TEST_CASE("cutaway: the cube of 6 tets, polygon counts worked out by hand") {
  // The plane x = 0.6 keeps the 4 tets with centroid x 0.5, 0.25, 0.25, 0.5
  // (those with vertex 3, 4 or 7), whose boundary has 10 triangles: 2 on
  // each of x = 0, y = 1, z = 1, 1 on y = 0, 1 on z = 0, and the 2 cut
  // faces on the planes x = y and x = z, whose outward normals are
  // (1,-1,0) and (1,0,-1).
  const vtm::TetMesh m = cube6();
  const std::string dir = vtm_test::temp_dir("pictures_cube");
  vtm::CutawayOptions o;
  o.offset = 0.6;
  struct Case {
    double view[3];
    int faces;
  } cases[] = {
      {{-1, -0.6, -0.8}, 6},  // the default: +x (2 cut faces), +y (2), +z (2)
      {{1, 0.6, 0.8}, 4},     // the opposite: x = 0 (2), y = 0 (1), z = 0 (1)
      {{-1, 0, 0}, 2},        // only the cut faces; y = 1, z = 1 are edge-on
  };
  for (const Case& c : cases) {
    std::copy(c.view, c.view + 3, o.view);
    CAPTURE(c.view[0]);
    CAPTURE(c.view[1]);
    const std::string path = dir + "/c.svg";
    vtm::write_cutaway_svg(path, m, o);
    const SvgSummary s = summarise(path);
    INFO(s.raw);
    REQUIRE(s.ok);
    CHECK(polygons(s) == c.faces);
    CHECK(s.faces_inside);
    CHECK(rects(s, "legend") > 2);  // the colour scale
    CHECK(size_t(c.faces) == expected_faces(m, o.normal, o.offset, o.view));
  }
  // The default offset (NaN) puts the plane through the centre, x = 0.5:
  // the tets with centroid x = 0.5 are on it, not kept.
  vtm::CutawayOptions centre;
  size_t drawn = 0;
  vtm::cutaway_svg(m, centre, &drawn);
  const double half = 0.5;
  CHECK(drawn == expected_faces(m, centre.normal, half, centre.view));
  CHECK(drawn > 0);
}

TEST_CASE("cutaway: a Delaunay mesh, the visible kept-set boundary faces for planes and views") {
  const vtm::TetMesh m = grid_delaunay(7, 11);
  REQUIRE(m.num_tets() > 500);
  const std::string dir = vtm_test::temp_dir("pictures_delaunay");
  struct Case {
    double normal[3], offset, view[3];
  } cases[] = {
      {{1, 0, 0}, 3.0, {-1, -0.6, -0.8}},   {{0, 0, 1}, 1.4, {0.3, 0.2, -1}},
      {{1, 1, 1}, 5.5, {-0.7, -0.2, -0.5}}, {{0, -1, 0}, -2.0, {0, 1, 0}},
      {{2, -1, 0.5}, 0.0, {-1, 0.5, -0.1}},
  };
  for (const Case& c : cases) {
    vtm::CutawayOptions o;
    std::copy(c.normal, c.normal + 3, o.normal);
    o.offset = c.offset;
    std::copy(c.view, c.view + 3, o.view);
    CAPTURE(c.normal[0]);
    CAPTURE(c.offset);
    const size_t want = expected_faces(m, c.normal, c.offset, c.view);
    CHECK(want > 20);
    vtm::write_cutaway_svg(dir + "/d.svg", m, o);
    const SvgSummary s = summarise(dir + "/d.svg");
    INFO(s.raw.substr(0, 400));
    REQUIRE(s.ok);
    CHECK(polygons(s) == int(want));
    CHECK(s.faces_inside);
    // Same input, same bytes.
    CHECK(read_file(dir + "/d.svg") == vtm::cutaway_svg(m, o));
  }
  // Nothing kept: a picture that says so, without faces.
  vtm::CutawayOptions none;
  none.offset = -100;
  vtm::write_cutaway_svg(dir + "/none.svg", m, none);
  const SvgSummary s = summarise(dir + "/none.svg");
  REQUIRE(s.ok);
  CHECK(polygons(s) == 0);
  CHECK(has_text(s, "no tet on the kept side"));
}

TEST_CASE("cutaway: the painter's algorithm paints the nearer tet last") {
  // A regular-ish tet near the viewer (radius ratio 1, yellow) and a flat
  // one far away (dark), seen along -x: the viewer is at +x.
  vtm::TetMesh m;
  const double s = std::sqrt(8.0 / 9.0), t = std::sqrt(2.0 / 9.0), u = std::sqrt(2.0 / 3.0);
  const double regular[4][3] = {{0, 0, 1}, {s, 0, -1.0 / 3}, {-t, u, -1.0 / 3}, {-t, -u, -1.0 / 3}};
  const double flat[4][3] = {{0, 0, 0.15}, {1, 0, 0}, {0, 1, 0}, {-1, -1, 0}};
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) m.points.push_back(regular[i][k] + (k == 0 ? 5 : 0));
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) m.points.push_back(flat[i][k]);
  for (uint32_t base : {0u, 4u}) {
    uint32_t v[4] = {base, base + 1, base + 2, base + 3};
    if (vtm::tet_volume(&m.points[3 * v[0]], &m.points[3 * v[1]], &m.points[3 * v[2]],
                        &m.points[3 * v[3]]) < 0)
      std::swap(v[2], v[3]);
    m.tets.insert(m.tets.end(), v, v + 4);
  }
  const double rr_regular =
      vtm::tet_radius_ratio(&m.points[0], &m.points[3], &m.points[6], &m.points[9]);
  const double rr_flat =
      vtm::tet_radius_ratio(&m.points[12], &m.points[15], &m.points[18], &m.points[21]);
  REQUIRE(rr_regular > 0.99);
  REQUIRE(rr_flat < 0.5);
  vtm::CutawayOptions o;
  o.offset = 100;  // keep both
  o.view[0] = -1, o.view[1] = -0.1, o.view[2] = -0.2;
  const std::string dir = vtm_test::temp_dir("pictures_painter");
  vtm::write_cutaway_svg(dir + "/p.svg", m, o);
  const SvgSummary sum = summarise(dir + "/p.svg");
  INFO(sum.raw);
  REQUIRE(sum.ok);
  const int want = int(expected_faces(m, o.normal, o.offset, o.view));
  REQUIRE(polygons(sum) == want);
  REQUIRE(want >= 3);
  // The faces of the regular (near) tet are yellow (red >= 0.62 * 253 with
  // the shading), those of the flat (far) tet teal to purple (red <= 71);
  // all the near ones come last.
  std::vector<bool> near;
  for (const std::string& f : sum.fills) {
    const int red = std::stoi(f.substr(1, 2), nullptr, 16);
    near.push_back(red > 120);
  }
  CHECK(std::is_sorted(near.begin(), near.end()));  // false..., true...
  CHECK(near.front() == false);
  CHECK(near.back() == true);
}

TEST_CASE("pictures: errors") {
  const vtm::TetMesh m = cube6();
  const vtm::QualityReport r = vtm::quality_report(m);
  const std::string bad = "/nonexistent_dir_vtm/x.svg";
  try {
    vtm::write_histogram_svg(bad, r);
    FAIL("no error");
  } catch (const vtm::Error& e) {
    CHECK(e.code() == vtm::Error::Code::CannotCreate);
  }
  try {
    vtm::write_cutaway_svg(bad, m);
    FAIL("no error");
  } catch (const vtm::Error& e) {
    CHECK(e.code() == vtm::Error::Code::CannotCreate);
  }
  vtm::CutawayOptions zero;
  zero.normal[0] = 0;
  CHECK_THROWS_AS(vtm::cutaway_svg(m, zero), vtm::Error);
  try {
    vtm::cutaway_svg(m, zero);
  } catch (const vtm::Error& e) {
    CHECK(e.code() == vtm::Error::Code::Usage);
  }
  vtm::CutawayOptions noview;
  noview.view[0] = noview.view[1] = noview.view[2] = 0;
  try {
    vtm::cutaway_svg(m, noview);
    FAIL("no error");
  } catch (const vtm::Error& e) {
    CHECK(e.code() == vtm::Error::Code::Usage);
  }
  vtm::CutawayOptions tiny;
  tiny.width = 10;
  try {
    vtm::cutaway_svg(m, tiny);
    FAIL("no error");
  } catch (const vtm::Error& e) {
    CHECK(e.code() == vtm::Error::Code::Usage);
  }
  vtm::TetMesh broken = m;
  broken.tets[7] = 99;
  try {
    vtm::cutaway_svg(broken);
    FAIL("no error");
  } catch (const vtm::Error& e) {
    CHECK(e.code() == vtm::Error::Code::BadInput);
    CHECK(std::string(e.what()).find("tet 1") != std::string::npos);
  }
}

TEST_CASE("cutaway: 10^5 tets give a few MB at most") {
  const vtm::TetMesh m = grid_delaunay(27, 5);  // 19683 points
  CHECK(m.num_tets() >= 100000);
  size_t faces = 0;
  const std::string doc = vtm::cutaway_svg(m, vtm::CutawayOptions(), &faces);
  MESSAGE(m.num_tets() << " tets: " << faces << " faces, " << doc.size() << " bytes");
  CHECK(faces > 1000);
  CHECK(doc.size() < 3u * 1024 * 1024);
  CHECK(doc.size() < 120 * faces);  // no per-face overhead beyond the points and the fill
}

TEST_CASE("CLI: vtm quality --histogram --cutaway --compare") {
  const std::string dir = vtm_test::temp_dir("pictures_cli");
  const vtm::TetMesh a = grid_delaunay(6, 7), b = grid_delaunay(7, 8);
  vtm::write_mesh(dir + "/a.mesh", a);
  vtm::write_mesh(dir + "/b.mesh", b);
  auto r = run_vtm("quality " + dir + "/a.mesh -q --histogram " + dir + "/h.svg --cutaway " + dir +
                   "/c.svg --cut-normal 0,0,1 --cut-offset 1.2 --view 0.3,0.2,-1");
  INFO(r.out);
  CHECK(r.exit_code == 0);
  SvgSummary h = summarise(dir + "/h.svg");
  REQUIRE(h.ok);
  CHECK(rects(h, "rr-a") == 20);
  CHECK(rects(h, "dh-a") == 18);
  CHECK(rects(h, "rr-b") == -1);
  CHECK(has_text(h, "Mesh quality: " + dir + "/a.mesh"));
  SvgSummary c = summarise(dir + "/c.svg");
  REQUIRE(c.ok);
  const double normal[3] = {0, 0, 1}, view[3] = {0.3, 0.2, -1};
  // The mesh read back has the same coordinates (%.17g) and tets.
  CHECK(polygons(c) == int(expected_faces(a, normal, 1.2, view)));
  // The defaults: the same picture as the library's.
  r = run_vtm("quality " + dir + "/a.mesh -q --cutaway " + dir + "/c2.svg");
  CHECK(r.exit_code == 0);
  CHECK(read_file(dir + "/c2.svg") == vtm::cutaway_svg(a));

  r = run_vtm("quality " + dir + "/a.mesh -q --histogram " + dir + "/o.svg --compare " + dir +
              "/b.mesh");
  CHECK(r.exit_code == 0);
  h = summarise(dir + "/o.svg");
  REQUIRE(h.ok);
  CHECK(rects(h, "rr-a") == 20);
  CHECK(rects(h, "rr-b") == 20);
  CHECK(rects(h, "dh-b") == 18);

  // Usage errors and an unwritable picture.
  CHECK(run_vtm("quality " + dir + "/a.mesh --compare " + dir + "/b.mesh").exit_code == 64);
  CHECK(run_vtm("quality " + dir + "/a.mesh --cut-normal 1,0,0").exit_code == 64);
  CHECK(run_vtm("quality " + dir + "/a.mesh --cutaway x.svg --cut-normal 0,0,0").exit_code == 64);
  CHECK(run_vtm("quality " + dir + "/a.mesh --cutaway x.svg --view 1,2").exit_code == 64);
  CHECK(run_vtm("quality " + dir + "/a.mesh --cutaway x.svg --cut-offset abc").exit_code == 64);
  CHECK(run_vtm("quality " + dir + "/a.mesh --histogram").exit_code == 64);
  CHECK(run_vtm("quality " + dir + "/a.mesh -q --histogram /nonexistent_dir_vtm/h.svg").exit_code ==
        73);
  CHECK(run_vtm("quality " + dir + "/a.mesh -q --histogram " + dir + "/x.svg --compare " + dir +
                "/missing.mesh")
            .exit_code == 66);
}

TEST_CASE("CLI: vtm mesh --histogram --cutaway") {
  const std::string dir = vtm_test::temp_dir("pictures_mesh_cli");
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 0.8, 0.6};
  const vtm::Surface box = vtm::make_box(lo, hi, 4);
  std::ostringstream off;
  off.precision(17);
  off << "OFF\n" << box.num_vertices() << " " << box.num_triangles() << " 0\n";
  for (size_t v = 0; v < box.num_vertices(); ++v)
    off << box.points[3 * v] << " " << box.points[3 * v + 1] << " " << box.points[3 * v + 2]
        << "\n";
  for (size_t t = 0; t < box.num_triangles(); ++t)
    off << "3 " << box.triangles[3 * t] << " " << box.triangles[3 * t + 1] << " "
        << box.triangles[3 * t + 2] << "\n";
  vtm_test::write_file(dir + "/box.off", off.str());
  const auto r = run_vtm("mesh " + dir + "/box.off -n 150 --iterations 5 -q -o " + dir +
                         "/box.mesh --histogram " + dir + "/h.svg --cutaway " + dir +
                         "/c.svg --view -1,-1,-1");
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  const vtm::TetMesh m = vtm::read_mesh(dir + "/box.mesh");
  const SvgSummary h = summarise(dir + "/h.svg");
  REQUIRE(h.ok);
  CHECK(rects(h, "rr-a") == 20);
  CHECK(rects(h, "dh-a") == 18);
  CHECK(has_text(h, "Mesh quality: " + dir + "/box.off"));
  const SvgSummary c = summarise(dir + "/c.svg");
  REQUIRE(c.ok);
  vtm::CutawayOptions o;
  o.view[0] = o.view[1] = o.view[2] = -1;
  CHECK(read_file(dir + "/c.svg") == vtm::cutaway_svg(m, o));
  CHECK(polygons(c) > 0);
  // Pictures alone are an output; cut options need --cutaway.
  CHECK(run_vtm("mesh " + dir + "/box.off -n 100 --iterations 2 -q --histogram " + dir + "/h2.svg")
            .exit_code == 0);
  CHECK(run_vtm("mesh " + dir + "/box.off -o " + dir + "/x.mesh --view 1,1,1").exit_code == 64);
  CHECK(run_vtm("mesh --help").out.find("--cutaway FILE.svg") != std::string::npos);
}
