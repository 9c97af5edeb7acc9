// Tet shape measures, mesh validity and the quality report (vtm/report/quality.h).
//
//  - tet_shape: the regular tetrahedron (radius ratio 1, every dihedral angle
//    acos(1/3) = 70.528779...), a right corner, a sliver, a flat tet, and
//    random tets against an independent computation (circumcentre by solving
//    the 3x3 system, angles by acos of unit normals).
//  - check_mesh finds: an inverted tet, a flat tet, a facet in 3 tets, two
//    tets overlapping across a facet, a non-manifold boundary vertex (two
//    tets touching at a vertex) and edge, an unused vertex, wrong listed
//    triangles, indices out of range; it caps the messages per kind.
//  - quality_report: counts, histograms, slivers, validity, the surface
//    distance to a box 1% larger (exact max), notes in non-strict mode, and
//    JSON that python's json module parses.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli_run.h"
#include "tests/mesh_fixtures.h"
#include "vtm.h"
#include "vtm/report/quality.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

bool has(const std::vector<std::string>& problems, const std::string& what) {
  for (const std::string& p : problems)
    if (p.find(what) != std::string::npos) return true;
  return false;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += x + "\n";
  return s;
}

// Independent radius ratio: circumcentre from the 3x3 system 2 (p_i - a).c =
// |p_i|^2 - |a|^2 by Cramer's rule, inradius 3 V / total area.
double reference_radius_ratio(const double* a, const double* b, const double* c, const double* d) {
  const double* p[3] = {b, c, d};
  double m[3][3], r[3];
  for (int i = 0; i < 3; ++i) {
    double rhs = 0;
    for (int k = 0; k < 3; ++k) {
      m[i][k] = 2 * (p[i][k] - a[k]);
      rhs += p[i][k] * p[i][k] - a[k] * a[k];
    }
    r[i] = rhs;
  }
  auto det3 = [](double x[3][3]) {
    return x[0][0] * (x[1][1] * x[2][2] - x[1][2] * x[2][1]) -
           x[0][1] * (x[1][0] * x[2][2] - x[1][2] * x[2][0]) +
           x[0][2] * (x[1][0] * x[2][1] - x[1][1] * x[2][0]);
  };
  const double D = det3(m);
  double center[3];
  for (int k = 0; k < 3; ++k) {
    double mk[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) mk[i][j] = j == k ? r[i] : m[i][j];
    center[k] = det3(mk) / D;
  }
  const double R =
      std::sqrt((center[0] - a[0]) * (center[0] - a[0]) + (center[1] - a[1]) * (center[1] - a[1]) +
                (center[2] - a[2]) * (center[2] - a[2]));
  auto area = [](const double* x, const double* y, const double* z) {
    const double u[3] = {y[0] - x[0], y[1] - x[1], y[2] - x[2]},
                 v[3] = {z[0] - x[0], z[1] - x[1], z[2] - x[2]};
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                         u[0] * v[1] - u[1] * v[0]};
    return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  };
  const double S = area(a, b, c) + area(a, b, d) + area(a, c, d) + area(b, c, d);
  const double V = std::fabs(vtm::tet_volume(a, b, c, d));
  return 3 * (3 * V / S) / R;
}

// Independent dihedral angle at edge (p, q) of the tet with the other
// vertices r, s: the angle between the components of r - p and s - p
// orthogonal to the edge.
double reference_dihedral(const double* p, const double* q, const double* r, const double* s) {
  double e[3], u[3], v[3];
  for (int k = 0; k < 3; ++k) e[k] = q[k] - p[k], u[k] = r[k] - p[k], v[k] = s[k] - p[k];
  const double ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
  const double ue = (u[0] * e[0] + u[1] * e[1] + u[2] * e[2]) / ee,
               ve = (v[0] * e[0] + v[1] * e[1] + v[2] * e[2]) / ee;
  for (int k = 0; k < 3; ++k) u[k] -= ue * e[k], v[k] -= ve * e[k];
  const double nu = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]),
               nv = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  const double c = (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) / (nu * nv);
  return std::acos(std::max(-1.0, std::min(1.0, c))) * 180.0 / kPi;
}

vtm::TetMesh mesh_of(const std::vector<double>& points, const std::vector<uint32_t>& tets) {
  vtm::TetMesh m;
  m.points = points;
  m.tets = tets;
  return m;
}

}  // namespace

TEST_CASE("the regular tetrahedron: radius ratio 1, dihedral angles 70.53 degrees") {
  const double a[3] = {1, 1, 1}, b[3] = {1, -1, -1}, c[3] = {-1, 1, -1}, d[3] = {-1, -1, 1};
  const vtm::TetShape s = vtm::tet_shape(a, b, c, d);
  const double expected = std::acos(1.0 / 3.0) * 180.0 / kPi;  // 70.528779365509308...
  CHECK(expected == doctest::Approx(70.528779365509308).epsilon(1e-15));
  CHECK(s.radius_ratio == doctest::Approx(1.0).epsilon(1e-14));
  CHECK(s.radius_ratio <= 1.0);
  for (double angle : s.dihedral) CHECK(angle == doctest::Approx(expected).epsilon(1e-13));
  CHECK(s.min_dihedral == doctest::Approx(expected).epsilon(1e-13));
  CHECK(s.max_dihedral == doctest::Approx(expected).epsilon(1e-13));
  // Edge length 2 sqrt 2: volume (2 sqrt 2)^3 / (6 sqrt 2) = 8/3; this
  // orientation is negative (b - a, c - a, d - a is left-handed).
  CHECK(std::fabs(s.volume) == doctest::Approx(8.0 / 3.0).epsilon(1e-14));
  const vtm::TetShape t = vtm::tet_shape(a, b, d, c);
  CHECK(t.volume == doctest::Approx(-s.volume).epsilon(1e-15));
  CHECK(t.radius_ratio == doctest::Approx(s.radius_ratio).epsilon(1e-15));
  CHECK(vtm::tet_volume(a, b, c, d) * vtm::tet_volume(a, b, d, c) < 0);
}

TEST_CASE("the right corner tet, a sliver and a flat tet") {
  const double o[3] = {0, 0, 0}, x[3] = {1, 0, 0}, y[3] = {0, 1, 0}, z[3] = {0, 0, 1};
  const vtm::TetShape corner = vtm::tet_shape(o, x, y, z);
  CHECK(corner.volume == doctest::Approx(1.0 / 6.0).epsilon(1e-15));
  // r = 3V / S = (1/2) / (3/2 + sqrt(3)/2), R = sqrt(3)/2.
  const double r = 0.5 / (1.5 + std::sqrt(3.0) / 2), R = std::sqrt(3.0) / 2;
  CHECK(corner.radius_ratio == doctest::Approx(3 * r / R).epsilon(1e-14));  // 0.7320508...
  // Angles at edges ox, oy, oz are 90; at xy, xz, yz acos(1/sqrt 3) = 54.7356...
  const double e = std::acos(1 / std::sqrt(3.0)) * 180 / kPi;
  const double want[6] = {90, 90, 90, e, e, e};  // ab, ac, ad, bc, bd, cd
  for (int i = 0; i < 6; ++i) CHECK(corner.dihedral[i] == doctest::Approx(want[i]).epsilon(1e-13));

  // A sliver: a square's diagonals 0.01 apart in height; 4 vertices on a
  // sphere, nearly coplanar: dihedral angles near 0 and 180.
  const double h = 0.01;
  const double a[3] = {1, 0, 0}, b[3] = {-1, 0, 0}, c[3] = {0, 1, h}, d[3] = {0, -1, h};
  const vtm::TetShape s = vtm::tet_shape(a, b, c, d);
  CHECK(s.radius_ratio == doctest::Approx(reference_radius_ratio(a, b, c, d)).epsilon(1e-10));
  CHECK(s.radius_ratio < 0.02);
  CHECK(s.min_dihedral < 1.2);
  CHECK(s.max_dihedral > 178.8);
  // ab and cd are the two diagonals: the 180-ish angles.
  CHECK(s.dihedral[0] == doctest::Approx(reference_dihedral(a, b, c, d)).epsilon(1e-9));
  CHECK(s.dihedral[5] == doctest::Approx(reference_dihedral(c, d, a, b)).epsilon(1e-9));
  CHECK(s.dihedral[0] > 178.8);

  const double f[3] = {0.3, 0.4, 0};
  const vtm::TetShape flat = vtm::tet_shape(o, x, y, f);
  CHECK(flat.volume == 0);
  CHECK(flat.radius_ratio == 0);
  CHECK(flat.min_dihedral == doctest::Approx(0).epsilon(1e-12));
  CHECK(flat.max_dihedral == doctest::Approx(180).epsilon(1e-12));
}

TEST_CASE("tet_shape agrees with an independent computation on random tets") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  static const int kEdge[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                  {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
  double min_seen = 1, max_seen = 0;
  for (int trial = 0; trial < 500; ++trial) {
    double p[4][3];
    for (auto& q : p)
      for (double& x : q) x = u(rng);
    const vtm::TetShape s = vtm::tet_shape(p[0], p[1], p[2], p[3]);
    const double ref = reference_radius_ratio(p[0], p[1], p[2], p[3]);
    CHECK(s.radius_ratio == doctest::Approx(ref).epsilon(1e-8));
    CHECK(s.radius_ratio >= 0);
    CHECK(s.radius_ratio <= 1);
    min_seen = std::min(min_seen, s.radius_ratio);
    max_seen = std::max(max_seen, s.radius_ratio);
    for (int e = 0; e < 6; ++e) {
      const int* k = kEdge[e];
      CHECK(s.dihedral[e] ==
            doctest::Approx(reference_dihedral(p[k[0]], p[k[1]], p[k[2]], p[k[3]])).epsilon(1e-7));
    }
  }
  CHECK(min_seen < 0.1);
  CHECK(max_seen > 0.8);
}

TEST_CASE("check_mesh: a valid cube and a valid Delaunay mesh") {
  vtm::TetMesh cube = vtm_test::cube_mesh();
  CHECK(vtm::check_mesh(cube) == std::vector<std::string>{});
  const std::vector<uint32_t> bd = vtm::boundary_triangles(cube);
  CHECK(bd.size() == 36);
  // Every boundary triangle is outward: its normal points away from the centre.
  for (size_t i = 0; i < bd.size() / 3; ++i) {
    const double* p[3];
    for (int k = 0; k < 3; ++k) p[k] = &cube.points[3 * size_t(bd[3 * i + k])];
    const double centre[3] = {0.5, 0.5, 0.5};
    CHECK(vtm::tet_volume(p[0], p[1], p[2], centre) < 0);
  }
  cube.triangles = bd;
  CHECK(vtm::check_mesh(cube).empty());
  const vtm::TetMesh d = vtm_test::delaunay_mesh(400, 3, true);
  CHECK(vtm::check_mesh(d).empty());
}

namespace {

// Two tets sharing the facet (1, 2, 3): (0, 1, 2, 3) and the one with
// vertex 4 = (1, 1, 1) on the other side, both positively oriented.
vtm::TetMesh two_tets() {
  vtm::TetMesh m;
  m.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
  m.tets = {0, 1, 2, 3, 1, 3, 2, 4};
  for (size_t t = 0; t < 2; ++t) {
    uint32_t* v = &m.tets[4 * t];
    if (vtm::tet_volume(&m.points[3 * v[0]], &m.points[3 * v[1]], &m.points[3 * v[2]],
                        &m.points[3 * v[3]]) < 0)
      std::swap(v[2], v[3]);
  }
  return m;
}

// Signed volume enclosed by the triangles of tris with ref `ref` (those
// with ref `reversed_ref` counted reversed): 1/6 sum of det(a, b, c).
double enclosed(const vtm::TetMesh& m, const std::vector<uint32_t>& tris,
                const std::vector<int>& refs, int ref, int reversed_ref) {
  const double o[3] = {0, 0, 0};
  double v = 0;
  for (size_t i = 0; i < refs.size(); ++i) {
    const double* a = &m.points[3 * size_t(tris[3 * i])];
    const double* b = &m.points[3 * size_t(tris[3 * i + 1])];
    const double* c = &m.points[3 * size_t(tris[3 * i + 2])];
    if (refs[i] == ref) v += vtm::tet_volume(o, a, b, c);
    if (refs[i] == reversed_ref) v -= vtm::tet_volume(o, a, b, c);
  }
  return v;
}

}  // namespace

TEST_CASE("region_triangles: two tets of different refs share an interface triangle") {
  vtm::TetMesh m = two_tets();
  const double centroid0[3] = {0.25, 0.25, 0.25}, centroid1[3] = {0.5, 0.5, 0.5};
  const std::vector<uint32_t> bd = vtm::boundary_triangles(m);
  REQUIRE(bd.size() == 18);

  // No refs, or equal refs: the boundary, refs boundary_ref(label).
  std::vector<int> refs{-1};
  CHECK(vtm::region_triangles(m, &refs) == bd);
  CHECK(refs == std::vector<int>(6, 0));
  CHECK(vtm::region_triangles(m) == bd);
  m.tet_refs = {3, 3};
  CHECK(vtm::region_triangles(m, &refs) == bd);
  CHECK(refs == std::vector<int>(6, 3));

  // Labels 1 and 2: the 6 boundary facets and the interface, a face of tet 1
  // (label 2) whose normal points into tet 0 (label 1), in tet order.
  auto interface_of = [&](const std::vector<uint32_t>& tris, const std::vector<int>& refs) {
    REQUIRE(std::count(refs.begin(), refs.end(), 1002) == 1);
    const size_t i = size_t(std::find(refs.begin(), refs.end(), 1002) - refs.begin());
    std::vector<uint32_t> sorted(&tris[3 * i], &tris[3 * i + 3]);
    std::sort(sorted.begin(), sorted.end());
    CHECK(sorted == std::vector<uint32_t>{1, 2, 3});
    return i;
  };
  m.tet_refs = {1, 2};
  std::vector<uint32_t> tris = vtm::region_triangles(m, &refs);
  REQUIRE(tris.size() == 21);
  size_t i = interface_of(tris, refs);
  CHECK(i >= 3);  // after tet 0's three boundary facets
  CHECK(std::vector<int>(refs.begin(), refs.begin() + 3) == std::vector<int>{1, 1, 1});
  CHECK(std::count(refs.begin(), refs.end(), 2) == 3);
  for (int k = 0; k < 9; ++k) CHECK(tris[size_t(k)] == bd[size_t(k)]);  // tet 0's boundary
  const double* p[3];
  for (int k = 0; k < 3; ++k) p[k] = &m.points[3 * size_t(tris[3 * i + size_t(k)])];
  CHECK(vtm::tet_volume(p[0], p[1], p[2], centroid0) > 0);  // in front of the triangle
  CHECK(vtm::tet_volume(p[0], p[1], p[2], centroid1) < 0);  // behind it: inside its tet

  // Labels 2 and 1: the interface is now a face of tet 0, among its facets.
  m.tet_refs = {2, 1};
  tris = vtm::region_triangles(m, &refs);
  REQUIRE(tris.size() == 21);
  i = interface_of(tris, refs);
  CHECK(i < 4);
  CHECK(std::vector<int>(refs.begin() + 4, refs.end()) == std::vector<int>{1, 1, 1});
  for (int k = 0; k < 3; ++k) p[k] = &m.points[3 * size_t(tris[3 * i + size_t(k)])];
  CHECK(vtm::tet_volume(p[0], p[1], p[2], centroid1) > 0);
  CHECK(vtm::tet_volume(p[0], p[1], p[2], centroid0) < 0);
  CHECK(vtm::interface_ref(2, 1) == 1002);
}

TEST_CASE("region_triangles: a cube of 6 tets in two materials") {
  vtm::TetMesh m = vtm_test::cube_mesh();
  const std::vector<uint32_t> bd = vtm::boundary_triangles(m);
  m.tet_refs = {1, 1, 1, 2, 2, 2};
  std::vector<int> refs;
  const std::vector<uint32_t> tris = vtm::region_triangles(m, &refs);
  // 12 boundary triangles (2 per tet) and the 2 facets between tets 2, 3
  // and 5, 0; each once.
  REQUIRE(tris.size() == 3 * 14);
  REQUIRE(refs.size() == 14);
  CHECK(std::count(refs.begin(), refs.end(), 1) == 6);
  CHECK(std::count(refs.begin(), refs.end(), 2) == 6);
  CHECK(std::count(refs.begin(), refs.end(), 1002) == 2);
  // The boundary triangles are those of boundary_triangles, in the same order.
  std::vector<uint32_t> boundary_part;
  for (size_t i = 0; i < refs.size(); ++i)
    if (refs[i] < 1000) boundary_part.insert(boundary_part.end(), &tris[3 * i], &tris[3 * i + 3]);
  CHECK(boundary_part == bd);
  // Each material is closed: its boundary triangles and the interfaces
  // (reversed for material 1, the smaller label) enclose half the cube.
  CHECK(enclosed(m, tris, refs, 1, 1002) == doctest::Approx(0.5).epsilon(1e-14));
  CHECK(enclosed(m, tris, refs, 2, -1) + enclosed(m, tris, refs, 1002, -1) ==
        doctest::Approx(0.5).epsilon(1e-14));
  // Deterministic; all one label gives the boundary again.
  CHECK(vtm::region_triangles(m) == tris);
  m.tet_refs.assign(6, 2);
  CHECK(vtm::region_triangles(m, &refs) == bd);
  CHECK(refs == std::vector<int>(12, 2));
}

TEST_CASE("check_mesh with several materials: the interfaces, the refs, each material closed") {
  vtm::TetMesh m = vtm_test::cube_mesh();
  m.tet_refs = {1, 1, 1, 2, 2, 2};
  // Without triangles only the tets are checked: both halves are closed.
  CHECK(vtm::check_mesh(m) == std::vector<std::string>{});
  m.triangles = vtm::region_triangles(m, &m.triangle_refs);
  CHECK(vtm::check_mesh(m) == std::vector<std::string>{});
  size_t interface = 0;
  while (m.triangle_refs[interface] != 1002) ++interface;
  const uint32_t* f = &m.triangles[3 * interface];
  const std::string name = "triangle " + std::to_string(interface) + " (" + std::to_string(f[0]) +
                           ", " + std::to_string(f[1]) + ", " + std::to_string(f[2]) + ")";

  // The boundary alone (as for one material) is not enough.
  vtm::TetMesh boundary_only = m;
  boundary_only.triangles = vtm::boundary_triangles(m);
  boundary_only.triangle_refs.assign(12, 1);
  std::vector<std::string> p = vtm::check_mesh(boundary_only);
  CHECK(has(p, "interface facet ("));
  CHECK(has(p, "the interface between materials 1 and 2, is missing from the triangles"));
  CHECK(has(p, "has ref 1, must be 2 (the boundary of material 2)"));

  // Not strict (a mesh from another program): the differences are notes.
  vtm::QualityOptions foreign;
  foreign.triangles_must_be_boundary = false;
  const vtm::QualityReport r = vtm::quality_report(boundary_only, nullptr, foreign);
  CHECK(r.problems.empty());
  INFO(joined(r.notes));
  REQUIRE(r.notes.size() == 3);
  CHECK(r.notes[0] ==
        "the 12 triangles listed in the mesh are not exactly its 14 boundary facets, outward, and "
        "interface facets, each a face of the tet of the larger material:");
  CHECK(has(r.notes, "the interface between materials 1 and 2, is missing from the triangles"));

  // An interface triangle facing the larger material.
  vtm::TetMesh flipped = m;
  std::swap(flipped.triangles[3 * interface], flipped.triangles[3 * interface + 1]);
  p = vtm::check_mesh(flipped);
  INFO(joined(p));
  CHECK(p.size() == 1);
  CHECK(has(p, "triangle " + std::to_string(interface) + " ("));
  CHECK(has(p, "is a facet of the interface between materials 1 and 2 with the wrong orientation"));

  // A wrong ref, and a facet inside one material listed.
  vtm::TetMesh wrong_ref = m;
  wrong_ref.triangle_refs[interface] = 2;
  p = vtm::check_mesh(wrong_ref);
  CHECK(p ==
        std::vector<std::string>{name + " has ref 2, must be 1002 (the interface between materials "
                                        "1 and 2)"});
  vtm::TetMesh inner = m;
  inner.triangles.insert(inner.triangles.end(), {0, 2, 6});  // between tets 0 and 1 (material 1)
  inner.triangle_refs.push_back(1);
  CHECK(has(vtm::check_mesh(inner),
            "is neither a boundary facet of the tets nor a facet between "
            "tets of different materials"));

  // Labels 2 and 1 the other way: the interface triangles are the faces of
  // tets 0 and 2 now; the same triangles, reversed, are refused.
  vtm::TetMesh swapped = m;
  swapped.tet_refs = {2, 2, 2, 1, 1, 1};
  CHECK(has(vtm::check_mesh(swapped), "with the wrong orientation"));
  swapped.triangles = vtm::region_triangles(swapped, &swapped.triangle_refs);
  CHECK(vtm::check_mesh(swapped).empty());

  // A material that is not a manifold: tets 0 and 3 (opposite around the
  // cube's diagonal, sharing only the edge (0, 6)) in material 2, the rest in
  // material 1. The whole cube is fine; each material's own boundary has
  // the diagonal in 4 triangles.
  vtm::TetMesh pinched = vtm_test::cube_mesh();
  pinched.tet_refs = {2, 1, 1, 2, 1, 1};
  p = vtm::check_mesh(pinched);
  INFO(joined(p));
  CHECK(has(p, "material 1: boundary edge (0, 6) is in 4 boundary triangles (must be 2)"));
  CHECK(has(p, "material 2: boundary edge (0, 6) is in 4 boundary triangles (must be 2)"));
  CHECK(!has(p, "\nboundary edge"));
  for (const std::string& s : p) CHECK(s.rfind("material ", 0) == 0);
  pinched.triangles = vtm::region_triangles(pinched, &pinched.triangle_refs);
  CHECK(vtm::check_mesh(pinched) == p);  // the triangles are right, the materials are not

  // All refs equal: checked as one material, its triangle refs unchecked.
  pinched.tet_refs.assign(6, 4);
  pinched.triangles = vtm::boundary_triangles(pinched);
  pinched.triangle_refs.assign(12, 9);
  CHECK(vtm::check_mesh(pinched).empty());
}

TEST_CASE("check_mesh: an inverted tet and a flat tet") {
  vtm::TetMesh m = vtm_test::cube_mesh();
  std::swap(m.tets[4 * 2 + 0], m.tets[4 * 2 + 1]);
  const auto p = vtm::check_mesh(m);
  INFO(joined(p));
  CHECK(has(p, "tet 2 ("));
  CHECK(has(p, "is inverted (negatively oriented)"));
  // The flipped tet is on the same side of its neighbours' facets.
  CHECK(has(p, "lie on the same side of their common facet"));

  // A flat tet (4 coplanar points) between two valid ones.
  const vtm::TetMesh flat = mesh_of({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, {0, 1, 2, 3});
  const auto q = vtm::check_mesh(flat);
  CHECK(has(q, "tet 0 (0, 1, 2, 3) is flat"));
  // A repeated vertex.
  CHECK(has(vtm::check_mesh(mesh_of({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 2, 2})),
            "has a repeated vertex"));
}

TEST_CASE("check_mesh: a facet in three tets") {
  // Triangle (0, 1, 2) in the plane z = 0; apexes 3 and 4 above, 5 below.
  const std::vector<double> pts = {0,   0,   0, 1,   0,   0, 0,   1,   0,
                                   0.2, 0.2, 1, 0.3, 0.3, 2, 0.2, 0.2, -1};
  const vtm::TetMesh m = mesh_of(pts, {0, 1, 2, 3, 0, 1, 2, 4, 0, 2, 1, 5});
  for (size_t t = 0; t < 3; ++t)
    REQUIRE(vtm::tet_volume(&pts[3 * m.tets[4 * t]], &pts[3 * m.tets[4 * t + 1]],
                            &pts[3 * m.tets[4 * t + 2]], &pts[3 * m.tets[4 * t + 3]]) > 0);
  const auto p = vtm::check_mesh(m);
  INFO(joined(p));
  CHECK(has(p, "facet (0, 1, 2) is shared by 3 tets (0, 1, 2); at most 2 may share a facet"));
}

TEST_CASE("check_mesh: a non-manifold boundary vertex and edge") {
  // Two tets touching at vertex 0 only.
  const std::vector<double> pts = {0, 0,  0, 1, 0, 0,  0, 1, 0, 0, 0,
                                   1, -1, 0, 0, 0, -1, 0, 0, 0, -1};
  vtm::TetMesh m = mesh_of(pts, {0, 1, 2, 3, 0, 4, 6, 5});
  REQUIRE(vtm::tet_volume(&pts[0], &pts[12], &pts[18], &pts[15]) > 0);
  auto p = vtm::check_mesh(m);
  INFO(joined(p));
  CHECK(has(p, "boundary vertex 0: its boundary triangles form 2 separate fans"));
  CHECK(!has(p, "boundary edge"));
  // Two tets sharing only the edge (0, 1).
  const std::vector<double> q = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1};
  vtm::TetMesh e = mesh_of(q, {0, 1, 2, 3, 0, 1, 4, 5});
  REQUIRE(vtm::tet_volume(&q[0], &q[3], &q[12], &q[15]) > 0);
  const auto pe = vtm::check_mesh(e);
  INFO(joined(pe));
  CHECK(has(pe, "boundary edge (0, 1) is in 4 boundary triangles (must be 2)"));
}

TEST_CASE("check_mesh: unused vertices, capped per kind") {
  vtm::TetMesh m = vtm_test::cube_mesh();
  m.points.insert(m.points.end(), {5, 5, 5});
  auto p = vtm::check_mesh(m);
  CHECK(p == std::vector<std::string>{"vertex 8 is not used by any tet"});
  for (int i = 0; i < 24; ++i) m.points.insert(m.points.end(), {6.0 + i, 5, 5});
  p = vtm::check_mesh(m);
  CHECK(p.size() == 11);
  CHECK(has(p, "vertex 17 is not used"));
  CHECK(!has(p, "vertex 18 is not used"));
  CHECK(has(p, "... and 15 more of the kind: unused vertex"));
  CHECK(vtm::check_mesh(m, 3).size() == 4);
}

TEST_CASE("check_mesh: listed triangles must be the outward boundary; bad indices and sizes") {
  vtm::TetMesh m = vtm_test::cube_mesh();
  m.triangles = vtm::boundary_triangles(m);
  vtm::TetMesh flipped = m;
  std::swap(flipped.triangles[0], flipped.triangles[1]);
  CHECK(has(vtm::check_mesh(flipped), "triangle 0 ("));
  CHECK(has(vtm::check_mesh(flipped), "is a boundary facet with the wrong orientation"));
  vtm::TetMesh missing = m;
  missing.triangles.resize(missing.triangles.size() - 3);
  CHECK(has(vtm::check_mesh(missing), "is missing from the triangles"));
  vtm::TetMesh twice = m;
  twice.triangles.insert(twice.triangles.end(), m.triangles.begin(), m.triangles.begin() + 3);
  CHECK(has(vtm::check_mesh(twice), "is listed twice"));
  vtm::TetMesh interior = m;
  interior.triangles.insert(interior.triangles.end(), {0, 2, 6});  // the facet between tets 0 and 1
  CHECK(has(vtm::check_mesh(interior), "is not a boundary facet of the tets"));

  vtm::TetMesh out = vtm_test::cube_mesh();
  out.tets[5] = 99;
  const auto p = vtm::check_mesh(out);
  CHECK(p == std::vector<std::string>{"tet 1: vertex index 99 out of range (8 vertices)"});
  vtm::TetMesh sizes = vtm_test::cube_mesh();
  sizes.tet_refs = {1};
  CHECK(has(vtm::check_mesh(sizes), "tet_refs has 1 entries for 6 tets"));
  sizes.points.pop_back();
  CHECK(has(vtm::check_mesh(sizes), "not a multiple of 3"));
  vtm::TetMesh inf = vtm_test::cube_mesh();
  inf.points[7] = INFINITY;
  CHECK(has(vtm::check_mesh(inf), "vertex 2 has a coordinate that is not a finite number"));
}

TEST_CASE("quality_report of the cube: counts, histograms, validity") {
  const vtm::TetMesh m = vtm_test::cube_mesh(-1, 2);
  const vtm::QualityReport r = vtm::quality_report(m);
  CHECK(r.vertices == 8);
  CHECK(r.tets == 6);
  CHECK(r.boundary_triangles == 12);
  CHECK(r.volume == doctest::Approx(8).epsilon(1e-14));
  CHECK(r.problems.empty());
  CHECK(r.inverted == 0);
  CHECK(r.slivers == 0);
  // Each tet of the split cube is congruent: radius ratio sqrt(6)-ish 0.717,
  // dihedral angles 45 (x2), 60 (x1), 90 (x3).
  const double* p[4];
  for (int k = 0; k < 4; ++k) p[k] = &m.points[3 * size_t(m.tets[k])];
  const vtm::TetShape s = vtm::tet_shape(p[0], p[1], p[2], p[3]);
  CHECK(r.radius_ratio_min == doctest::Approx(s.radius_ratio).epsilon(1e-14));
  CHECK(r.radius_ratio_mean == doctest::Approx(s.radius_ratio).epsilon(1e-14));
  CHECK(r.dihedral_min == doctest::Approx(45).epsilon(1e-12));
  CHECK(r.dihedral_max == doctest::Approx(90).epsilon(1e-12));
  size_t sum = 0;
  for (size_t c : r.radius_ratio_histogram) sum += c;
  CHECK(sum == 6);
  CHECK(r.radius_ratio_histogram[int(s.radius_ratio * 20)] == 6);
  sum = 0;
  for (size_t c : r.dihedral_histogram) sum += c;
  CHECK(sum == 36);
  // 45 (12 angles), 60 (6) and 90 (18), binned by 10 degrees; an angle a
  // hair below 60 or 90 lands in the bin below, so count by neighbourhoods.
  CHECK(r.dihedral_histogram[4] == 12);
  CHECK(r.dihedral_histogram[5] + r.dihedral_histogram[6] == 6);
  CHECK(r.dihedral_histogram[8] + r.dihedral_histogram[9] == 18);
  CHECK(!r.has_surface_distance);
}

TEST_CASE("quality_report: slivers and inverted tets are counted, the mesh is invalid") {
  // A regular-ish tet and a sliver sharing no facet.
  const double h = 0.01;
  const std::vector<double> pts = {1,  1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1,
                                   11, 0, 0, 9, 0,  0,  10, 1, h,  10, -1, h};
  vtm::TetMesh m = mesh_of(pts, {0, 1, 3, 2, 4, 5, 6, 7});
  if (vtm::tet_volume(&pts[12], &pts[15], &pts[18], &pts[21]) < 0) std::swap(m.tets[6], m.tets[7]);
  vtm::QualityReport r = vtm::quality_report(m);
  CHECK(r.slivers == 1);
  CHECK(r.radius_ratio_min < 0.02);
  CHECK(r.radius_ratio_histogram[0] == 1);
  CHECK(r.radius_ratio_histogram[19] == 1);
  CHECK(r.dihedral_min < 1.2);
  CHECK(r.dihedral_max > 178.8);
  CHECK(r.problems.empty());  // two separate tets: valid
  std::swap(m.tets[0], m.tets[1]);
  r = vtm::quality_report(m);
  CHECK(r.inverted == 1);
  CHECK(has(r.problems, "tet 0 (1, 0, 3, 2) is inverted"));
  CHECK(r.volume < 0);
}

TEST_CASE("quality_report: distance to the input surface, in % of its bounding-box diagonal") {
  const vtm::TetMesh m = vtm_test::cube_mesh(0, 1);
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  const vtm::Surface same = vtm::make_box(lo, hi, 3);
  vtm::QualityReport r = vtm::quality_report(m, &same);
  CHECK(r.has_surface_distance);
  CHECK(r.distance_mean_percent < 1e-12);
  CHECK(r.distance_max_percent < 1e-12);
  // A box 0.01 larger on every side: the mesh boundary is 0.01 from it
  // everywhere, the box's corners sqrt(3) * 0.01 from the mesh.
  const double lo2[3] = {-0.01, -0.01, -0.01}, hi2[3] = {1.01, 1.01, 1.01};
  const vtm::Surface bigger = vtm::make_box(lo2, hi2, 4);
  r = vtm::quality_report(m, &bigger);
  const double diagonal = 1.02 * std::sqrt(3.0);
  CHECK(r.distance_max_percent ==
        doctest::Approx(100 * 0.01 * std::sqrt(3.0) / diagonal).epsilon(1e-9));
  CHECK(r.distance_mean_percent > 100 * 0.01 / diagonal * (1 - 1e-9));
  CHECK(r.distance_mean_percent < r.distance_max_percent);
  // Bad input surfaces are refused.
  vtm::Surface broken = bigger;
  broken.triangles[4] = 1000;
  CHECK_THROWS_AS(vtm::quality_report(m, &broken), vtm::Error);
}

TEST_CASE("quality_report options: foreign triangles are notes, not problems") {
  vtm::TetMesh m = vtm_test::cube_mesh();
  m.triangles = vtm::boundary_triangles(m);
  std::swap(m.triangles[0], m.triangles[1]);  // one inward triangle
  const vtm::QualityReport strict = vtm::quality_report(m);
  CHECK(has(strict.problems, "wrong orientation"));
  CHECK(strict.notes.empty());
  vtm::QualityOptions o;
  o.triangles_must_be_boundary = false;
  const vtm::QualityReport lenient = vtm::quality_report(m, nullptr, o);
  CHECK(lenient.problems.empty());
  CHECK(has(lenient.notes,
            "the 12 triangles listed in the mesh are not exactly its 12 boundary facets"));
  CHECK(has(lenient.notes, "wrong orientation"));
  // Tet problems stay problems.
  std::swap(m.tets[0], m.tets[1]);
  CHECK(has(vtm::quality_report(m, nullptr, o).problems, "inverted"));
}

TEST_CASE("print_quality_report and quality_report_json") {
  vtm::TetMesh m = vtm_test::delaunay_mesh(300, 21, false);
  vtm::QualityReport r = vtm::quality_report(m);
  r.name = "a \"quoted\" name";
  r.add_time("read", 0.25);
  r.add_time("quality", 0.5);
  const std::string dir = vtm_test::temp_dir("quality_print");
  FILE* f = std::fopen((dir + "/report.txt").c_str(), "w");
  REQUIRE(f);
  vtm::print_quality_report(f, r);
  std::fclose(f);
  const std::string text = vtm_test::read_file(dir + "/report.txt");
  // The line of a label, e.g. "  vertices        300".
  auto line_of = [&](const std::string& label) {
    const size_t at = text.find("  " + label + " ");
    return at == std::string::npos ? std::string() : text.substr(at, text.find('\n', at) - at);
  };
  const std::string vertices = line_of("vertices");
  CHECK(vertices.size() > 3);
  CHECK(vertices.substr(vertices.size() - 4) == " 300");
  const std::string tets = line_of("tetrahedra");
  CHECK(tets.substr(tets.find_last_of(' ') + 1) == std::to_string(m.num_tets()));
  CHECK(text.find("tetrahedra") != std::string::npos);
  CHECK(text.find("Radius ratio histogram") != std::string::npos);
  CHECK(text.find("[0.95, 1.00]") != std::string::npos);
  CHECK(text.find("[170, 180]") != std::string::npos);
  CHECK(text.find("Validity: ok") != std::string::npos);
  CHECK(text.find("total") != std::string::npos);

  // The JSON parses, and says what the report says.
  vtm_test::write_file(dir + "/r.json", vtm::quality_report_json(r));
  const vtm_test::CommandResult py = vtm_test::run_command(
      "/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); "
      "print(d[\"vertices\"], d[\"tets\"], d[\"valid\"], len(d[\"radius_ratio\"][\"histogram\"]), "
      "len(d[\"dihedral\"][\"histogram\"]), sum(d[\"radius_ratio\"][\"histogram\"]), "
      "repr(d[\"radius_ratio\"][\"min\"]), d[\"time\"][\"quality\"])' " +
      dir + "/r.json");
  REQUIRE(py.exit_code == 0);
  // repr gives the shortest round-trip text; compare as numbers.
  std::istringstream got(py.out);
  size_t v, t, n_rr, n_di, sum;
  std::string valid, min_text;
  double quality_time;
  got >> v >> t >> valid >> n_rr >> n_di >> sum >> min_text >> quality_time;
  CHECK(v == 300);
  CHECK(t == m.num_tets());
  CHECK(valid == "True");
  CHECK(n_rr == 20);
  CHECK(n_di == 18);
  CHECK(sum == m.num_tets());
  CHECK(std::strtod(min_text.c_str(), nullptr) == r.radius_ratio_min);
  CHECK(quality_time == 0.5);

  // Problems and notes with quotes and newlines stay valid JSON.
  vtm::QualityReport bad = r;
  bad.problems = {"a \"problem\"\nwith a newline\\"};
  bad.notes = {"a note"};
  bad.has_surface_distance = true;
  bad.distance_mean_percent = 0.125;
  vtm_test::write_file(dir + "/b.json", vtm::quality_report_json(bad));
  const vtm_test::CommandResult py2 = vtm_test::run_command(
      "/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); "
      "print(d[\"valid\"], d[\"problems\"][0] == \"a \\\"problem\\\"\\nwith a newline\\\\\", "
      "d[\"notes\"], "
      "d[\"surface_distance\"][\"mean_percent\"])' " +
      dir + "/b.json");
  REQUIRE(py2.exit_code == 0);
  CHECK(py2.out == "False True ['a note'] 0.125\n");
}

TEST_CASE("quality_report per material: figures, the table, the JSON array") {
  vtm::TetMesh m = vtm_test::cube_mesh(0, 2);
  // No refs, or one material: no table, no array, the outputs as before.
  const vtm::QualityReport none = vtm::quality_report(m);
  CHECK(none.regions.empty());
  m.tet_refs.assign(6, 0);
  CHECK(vtm::quality_report(m).regions.empty());
  m.tet_refs.assign(6, 5);
  vtm::QualityReport one = vtm::quality_report(m);
  REQUIRE(one.regions.size() == 1);
  CHECK(one.regions[0].label == 5);
  CHECK(one.regions[0].tets == 6);
  const std::string dir = vtm_test::temp_dir("quality_materials");
  auto printed = [&](const vtm::QualityReport& r) {
    FILE* f = std::fopen((dir + "/report.txt").c_str(), "w");
    REQUIRE(f);
    vtm::print_quality_report(f, r);
    std::fclose(f);
    return vtm_test::read_file(dir + "/report.txt");
  };
  const std::string text_none = printed(none);
  CHECK(printed(vtm::quality_report(m)) == text_none);
  CHECK(vtm::quality_report_json(vtm::quality_report(m)) == vtm::quality_report_json(none));
  CHECK(text_none.find("Materials") == std::string::npos);

  // Two materials, in label order (labels 7 then 2 in tet order).
  m.tet_refs = {7, 7, 2, 2, 2, 7};
  m.tets.insert(m.tets.end(), m.tets.begin(), m.tets.begin() + 4);  // an overlapping copy of tet 0
  m.tet_refs.push_back(2);
  const vtm::QualityReport r = vtm::quality_report(m);
  REQUIRE(r.regions.size() == 2);
  const auto& a = r.regions[0];
  const auto& b = r.regions[1];
  CHECK(a.label == 2);
  CHECK(a.tets == 4);
  CHECK(b.label == 7);
  CHECK(b.tets == 3);
  CHECK(a.volume == doctest::Approx(8.0 * 4 / 6));
  CHECK(b.volume == doctest::Approx(8.0 * 3 / 6));
  // The six tets are congruent: every figure is the whole cube's.
  CHECK(a.radius_ratio_min == doctest::Approx(none.radius_ratio_min));
  CHECK(b.radius_ratio_mean == doctest::Approx(none.radius_ratio_mean));
  CHECK(b.dihedral_min == doctest::Approx(none.dihedral_min));
  CHECK(a.slivers == 0);

  // A sliver in material 3 only.
  vtm::TetMesh s = vtm_test::cube_mesh();
  s.points.insert(s.points.end(), {3, 0, 0, 4, 0, 0, 3, 1, 0, 3.5, 0.5, 0.01});
  s.tets.insert(s.tets.end(), {8, 9, 10, 11});
  s.tet_refs = {1, 1, 1, 1, 1, 1, 3};
  const vtm::QualityReport sr = vtm::quality_report(s);
  REQUIRE(sr.regions.size() == 2);
  CHECK(sr.regions[0].slivers == 0);
  CHECK(sr.regions[1].slivers == 1);
  CHECK(sr.regions[1].radius_ratio_min == sr.radius_ratio_min);
  CHECK(sr.regions[1].radius_ratio_min == sr.regions[1].radius_ratio_mean);
  CHECK(sr.regions[0].dihedral_min > sr.regions[1].dihedral_min);

  const std::string text = printed(sr);
  INFO(text);
  const size_t at = text.find("\nMaterials (tet refs)\n");
  REQUIRE(at != std::string::npos);
  std::istringstream rows(text.substr(at + 22));
  std::string header, row1, row3;
  std::getline(rows, header);
  std::getline(rows, row1);
  std::getline(rows, row3);
  CHECK(header.find("label") != std::string::npos);
  CHECK(header.find("slivers") != std::string::npos);
  std::istringstream one_row(row1), three_row(row3);
  int label1 = 0, label3 = 0;
  size_t tets1 = 0, tets3 = 0;
  one_row >> label1 >> tets1;
  three_row >> label3 >> tets3;
  CHECK(label1 == 1);
  CHECK(tets1 == 6);
  CHECK(label3 == 3);
  CHECK(tets3 == 1);
  CHECK(row1.size() == row3.size());  // aligned
  CHECK(row3.substr(row3.size() - 2) == " 1");

  vtm_test::write_file(dir + "/m.json", vtm::quality_report_json(sr));
  const vtm_test::CommandResult py = vtm_test::run_command(
      "/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); "
      "print([(x[\"label\"], x[\"tets\"], x[\"slivers\"], x[\"radius_ratio\"][\"min\"] <= "
      "x[\"radius_ratio\"][\"mean\"], x[\"dihedral_min\"] > 0, x[\"volume\"] > 0) "
      "for x in d[\"materials\"]])' " +
      dir + "/m.json");
  REQUIRE(py.exit_code == 0);
  CHECK(py.out == "[(1, 6, 0, True, True, True), (3, 1, 1, True, True, True)]\n");
}
