// check_surface: repairs (welding, unused vertices, orientation of shells
// and voids) and refusals (open, non-manifold, non-orientable,
// self-intersecting, zero-area, too small), with messages naming the
// offending element; and the exact triangle-pair tests behind it.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "vtm.h"
#include "vtm/domain/surface_check.h"
#include "test_util.h"

namespace {

const double kPi = 3.141592653589793;

using vtm_test::closed_and_oriented;
using vtm_test::signed_volume;

vtm::Surface translated(vtm::Surface s, double dx, double dy, double dz) {
  for (size_t i = 0; i < s.num_vertices(); ++i) {
    s.points[3 * i] += dx;
    s.points[3 * i + 1] += dy;
    s.points[3 * i + 2] += dz;
  }
  return s;
}

vtm::Surface box(double x0, double y0, double z0, double x1, double y1, double z1, int n) {
  const double lo[3] = {x0, y0, z0}, hi[3] = {x1, y1, z1};
  return vtm::make_box(lo, hi, n);
}

// The message of the BadInput error check_surface throws ("" if none).
std::string refusal(vtm::Surface s, vtm::SurfaceCheckOptions opt = {}) {
  try {
    vtm::check_surface(s, opt);
  } catch (const vtm::Error& e) {
    CHECK(e.code() == vtm::Error::Code::BadInput);
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Unit cubes added by hand, sharing vertices by exact coordinates.
struct CubeBuilder {
  vtm::Surface s;
  std::map<std::array<double, 3>, uint32_t> index;
  uint32_t vertex(double x, double y, double z) {
    auto [it, fresh] = index.emplace(std::array<double, 3>{x, y, z}, uint32_t(s.num_vertices()));
    if (fresh) s.points.insert(s.points.end(), {x, y, z});
    return it->second;
  }
  void cube(double x, double y, double z) {
    uint32_t v[8];
    for (int i = 0; i < 8; ++i) v[i] = vertex(x + (i & 1), y + ((i >> 1) & 1), z + ((i >> 2) & 1));
    // Outward quads (counterclockwise from outside), two triangles each.
    const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads)
      s.triangles.insert(s.triangles.end(), {v[q[0]], v[q[1]], v[q[2]], v[q[0]], v[q[2]], v[q[3]]});
  }
};

}  // namespace

TEST_CASE("valid shapes pass unchanged, with the right counts") {
  vtm::Surface sphere = vtm::make_sphere(2.0, 3);
  const vtm::Surface before = sphere;
  vtm::SurfaceReport r = vtm::check_surface(sphere);
  CHECK(sphere.points == before.points);
  CHECK(sphere.triangles == before.triangles);
  CHECK(r.repairs.empty());
  CHECK(r.vertices == before.num_vertices());
  CHECK(r.triangles == before.num_triangles());
  CHECK(r.edges == 3 * before.num_triangles() / 2);
  CHECK(r.euler == 2);
  CHECK(r.shells == 1);
  CHECK(r.components == 1);
  CHECK(r.voids == 0);
  CHECK(r.volume == doctest::Approx(signed_volume(before)));
  CHECK(r.lo[0] == doctest::Approx(-2.0));
  CHECK(r.hi[2] == doctest::Approx(2.0));
  CHECK(!r.summary().empty());

  vtm::Surface torus = vtm::make_torus(1.0, 0.3, 48, 16);
  r = vtm::check_surface(torus);
  CHECK(r.repairs.empty());
  CHECK(r.euler == 0);
  CHECK(r.shell.at(0).euler == 0);
  CHECK(r.volume == doctest::Approx(2 * kPi * kPi * 0.09).epsilon(0.03));

  vtm::Surface b = box(-1, 0, 2, 1, 3, 2.5, 3);  // flat neighbours on each face
  r = vtm::check_surface(b);
  CHECK(r.repairs.empty());
  CHECK(r.volume == doctest::Approx(3.0));
}

TEST_CASE("open surface: a box minus one triangle") {
  vtm::Surface b = box(0, 0, 0, 1, 1, 1, 2);
  const uint32_t x = b.triangles[3 * 5], y = b.triangles[3 * 5 + 1], z = b.triangles[3 * 5 + 2];
  b.triangles.erase(b.triangles.begin() + 15, b.triangles.begin() + 18);
  // Expected: the first remaining triangle, in order, on an edge of the removed one.
  size_t first = b.num_triangles();
  std::pair<uint32_t, uint32_t> edge;
  for (size_t t = 0; t < b.num_triangles() && first == b.num_triangles(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t u = b.triangles[3 * t + k], v = b.triangles[3 * t + (k + 1) % 3];
      for (auto [p, q] : {std::pair{x, y}, std::pair{y, z}, std::pair{z, x}})
        if (u == q && v == p && first == b.num_triangles()) {
          first = t;
          edge = {std::min(u, v), std::max(u, v)};
        }
    }
  const std::string msg = refusal(b);
  CHECK(contains(msg, "open boundary"));
  CHECK(contains(msg,
                 "edge (" + std::to_string(edge.first) + ", " + std::to_string(edge.second) + ")"));
  CHECK(contains(msg, "triangle " + std::to_string(first) + " "));
}

TEST_CASE("non-manifold edge: two cubes sharing an edge") {
  CubeBuilder cb;
  cb.cube(0, 0, 0);
  cb.cube(1, 1, 0);  // touches the first along x = y = 1
  const uint32_t a = cb.vertex(1, 1, 0), b = cb.vertex(1, 1, 1);
  CHECK(cb.s.num_vertices() == 14);
  const std::string msg = refusal(cb.s);
  CHECK(contains(msg, "non-manifold edge (" + std::to_string(std::min(a, b)) + ", " +
                          std::to_string(std::max(a, b)) + ")"));
  CHECK(contains(msg, "shared by 4 triangles"));
}

TEST_CASE("non-manifold vertex: two tetrahedra sharing one vertex") {
  vtm::Surface s;
  s.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1};
  s.triangles = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3,   // first, outward
                 0, 4, 5, 0, 6, 4, 0, 5, 6, 4, 6, 5};  // second (orientation irrelevant here)
  const std::string msg = refusal(s);
  CHECK(contains(msg, "non-manifold vertex 0"));
  CHECK(contains(msg, "more than one fan"));
}

TEST_CASE("non-orientable: the 6-vertex projective plane") {
  vtm::Surface s;
  s.points = {0, 0, 1, 1, 0, 0.2, 0.3, 1, 0.1, -0.8, 0.6, 0, -0.8, -0.6, 0.3, 0.3, -1, -0.2};
  const uint32_t f[10][3] = {{1, 2, 3}, {1, 3, 4}, {1, 4, 5}, {1, 5, 6}, {1, 6, 2},
                             {2, 3, 5}, {3, 4, 6}, {4, 5, 2}, {5, 6, 3}, {6, 2, 4}};
  for (const auto& t : f) s.triangles.insert(s.triangles.end(), {t[0] - 1, t[1] - 1, t[2] - 1});
  const std::string msg = refusal(s);
  CHECK(contains(msg, "cannot be oriented consistently"));
  CHECK(contains(msg, "triangle "));
}

TEST_CASE("self-intersections are refused unless allowed") {
  // Two overlapping spheres.
  vtm::Surface two = vtm::merge_surfaces(
      {vtm::make_sphere(1.0, 2), translated(vtm::make_sphere(1.0, 2), 0.7, 0.1, 0)});
  std::string msg = refusal(two);
  CHECK(contains(msg, "self-intersection: triangle "));
  vtm::SurfaceCheckOptions allow;
  allow.allow_self_intersections = true;
  CHECK(refusal(two, allow) == "");

  // A box with the centre vertex of its top face pushed through the bottom.
  vtm::Surface b = box(0, 0, 0, 1, 1, 1, 2);
  bool moved = false;
  for (size_t i = 0; i < b.num_vertices(); ++i)
    if (b.points[3 * i] == 0.5 && b.points[3 * i + 1] == 0.5 && b.points[3 * i + 2] == 1.0) {
      b.points[3 * i + 2] = -0.5;
      moved = true;
    }
  REQUIRE(moved);
  msg = refusal(b);
  CHECK(contains(msg, "self-intersection"));

  // Pushed only inside: a valid dent.
  vtm::Surface dent = box(0, 0, 0, 1, 1, 1, 2);
  for (size_t i = 0; i < dent.num_vertices(); ++i)
    if (dent.points[3 * i] == 0.5 && dent.points[3 * i + 1] == 0.5 && dent.points[3 * i + 2] == 1.0)
      dent.points[3 * i + 2] = 0.25;
  CHECK(refusal(dent) == "");

  // Touching the bottom exactly (a vertex inside a face) is an intersection too.
  for (size_t i = 0; i < dent.num_vertices(); ++i)
    if (dent.points[3 * i] == 0.5 && dent.points[3 * i + 1] == 0.5 &&
        dent.points[3 * i + 2] == 0.25) {
      dent.points[3 * i] = 0.3;
      dent.points[3 * i + 1] = 0.4;
      dent.points[3 * i + 2] = 0.0;
    }
  CHECK(contains(refusal(dent), "self-intersection"));
}

TEST_CASE("self-intersections: the first pair in triangle order is named, on any thread count") {
  // Four spheres of 5,120 triangles; the last two cross. The test runs in
  // runs of 4,096 triangles on the threads: the third sphere's triangles
  // fall in two runs, which both find pairs.
  vtm::Surface four =
      vtm::merge_surfaces({vtm::make_sphere(1.0, 4), translated(vtm::make_sphere(1.0, 4), 5, 0, 0),
                           translated(vtm::make_sphere(1.0, 4), 10, 0, 0),
                           translated(vtm::make_sphere(1.0, 4), 10.9, 0.3, 0.2)});
  const size_t nt = four.num_triangles(), per = nt / 4;
  REQUIRE(nt == 4 * 5120);
  // The first pair (i, j > i) by brute force: boxes, then the exact test
  // (spheres share no vertex; triangles of one sphere never cross).
  auto corner = [&](size_t t, int c) {
    return &four.points[3 * size_t(four.triangles[3 * t + c])];
  };
  auto boxes_meet = [&](size_t a, size_t b) {
    for (int k = 0; k < 3; ++k) {
      const double alo = std::min({corner(a, 0)[k], corner(a, 1)[k], corner(a, 2)[k]});
      const double ahi = std::max({corner(a, 0)[k], corner(a, 1)[k], corner(a, 2)[k]});
      const double blo = std::min({corner(b, 0)[k], corner(b, 1)[k], corner(b, 2)[k]});
      const double bhi = std::max({corner(b, 0)[k], corner(b, 1)[k], corner(b, 2)[k]});
      if (ahi < blo || bhi < alo) return false;
    }
    return true;
  };
  size_t first_i = nt, first_j = nt;
  for (size_t i = 0; i < nt && first_i == nt; ++i)
    for (size_t j = (i / per + 1) * per; j < nt; ++j)
      if (boxes_meet(i, j) &&
          vtm::surface_check_detail::triangles_intersect(
              corner(i, 0), corner(i, 1), corner(i, 2), corner(j, 0), corner(j, 1), corner(j, 2))) {
        first_i = i;
        first_j = j;
        break;
      }
  REQUIRE(first_i >= 2 * per);
  REQUIRE(first_i < 3 * per);
  const std::string named = "self-intersection: triangle " + std::to_string(first_i) + " ";
  const std::string other = " and triangle " + std::to_string(first_j) + " ";
  for (int threads : {1, 2, 3, 0}) {
    CAPTURE(threads);
    vtm::SurfaceCheckOptions o;
    o.threads = threads;
    const std::string msg = refusal(four, o);
    CHECK(msg.rfind(named, 0) == 0);
    CHECK(contains(msg, other));
  }
}

TEST_CASE("zero-area triangle") {
  // A tetrahedron whose edge 0-1 is split by vertex 4 on one side only,
  // closed by the flat triangle (0, 4, 1).
  vtm::Surface s;
  s.points = {0, 0, 0, 2, 0, 0, 0, 2, 0, 0, 0, 2, 1, 0, 0};
  s.triangles = {0, 2, 4, 4, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 4, 1};
  CHECK(contains(refusal(s), "triangle 5 (vertices 0, 4, 1) has zero area"));
  // A repeated vertex is zero area as well.
  vtm::Surface r = vtm::make_sphere(1, 1);
  r.triangles[3 * 7 + 2] = r.triangles[3 * 7];
  CHECK(contains(refusal(r), "triangle 7 "));
  CHECK(contains(refusal(r), "zero area"));
}

TEST_CASE("too few vertices, bad indices, non-finite coordinates, duplicate triangles") {
  vtm::Surface s;
  s.points = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  s.triangles = {0, 1, 2, 0, 2, 1};
  CHECK(contains(refusal(s), "at least 4"));
  vtm::Surface t = vtm::make_sphere(1, 0);
  t.triangles[4] = 99;
  CHECK(contains(refusal(t), "triangle 1 refers to vertex 99"));
  vtm::Surface n = vtm::make_sphere(1, 0);
  n.points[7] = std::nan("");
  CHECK(contains(refusal(n), "vertex 2 has a non-finite coordinate"));
  vtm::Surface d = vtm::make_sphere(1, 0);
  d.triangles.insert(d.triangles.end(), {d.triangles[6], d.triangles[8], d.triangles[7]});
  CHECK(contains(refusal(d), "triangles 2 and 20 use the same three vertices"));
  vtm::Surface empty;
  CHECK(contains(refusal(empty), "at least 4"));
}

TEST_CASE("inverted input comes out outward") {
  for (vtm::Surface s : {vtm::make_sphere(1.5, 3), vtm::make_torus(2.0, 0.5, 40, 20)}) {
    const double v = signed_volume(s);
    vtm::Surface f = vtm::flipped(s);
    vtm::SurfaceReport r = vtm::check_surface(f);
    CHECK(closed_and_oriented(f));
    CHECK(signed_volume(f) == doctest::Approx(v));
    CHECK(r.volume == doctest::Approx(v));
    REQUIRE(r.repairs.size() == 1);
    CHECK(r.repairs[0] ==
          "reoriented shell 0 (" + std::to_string(s.num_triangles()) + " triangles)");
  }
  // Inconsistent: every third triangle flipped.
  vtm::Surface s = vtm::make_sphere(1.0, 3);
  const double v = signed_volume(s);
  size_t nflip = 0;
  for (size_t t = 0; t < s.num_triangles(); t += 3, ++nflip)
    std::swap(s.triangles[3 * t + 1], s.triangles[3 * t + 2]);
  vtm::SurfaceReport r = vtm::check_surface(s);
  CHECK(closed_and_oriented(s));
  CHECK(signed_volume(s) == doctest::Approx(v));
  REQUIRE(r.repairs.size() == 1);
  CHECK(contains(r.repairs[0], "flipped " + std::to_string(nflip) + " of the"));
}

TEST_CASE("duplicated vertices are welded, unreferenced ones dropped") {
  for (int n : {1, 2}) {
    vtm::Surface b = box(0, 0, 0, 2, 1, 1, n);
    const size_t nv = b.num_vertices();
    vtm::Surface soup;  // every triangle with its own copies of its corners
    for (uint32_t v : b.triangles) {
      soup.triangles.push_back(uint32_t(soup.num_vertices()));
      soup.points.insert(soup.points.end(),
                         {b.points[3 * v], b.points[3 * v + 1], b.points[3 * v + 2]});
    }
    vtm::SurfaceReport r = vtm::check_surface(soup);
    CHECK(soup.num_vertices() == nv);
    CHECK(r.vertices == nv);
    CHECK(r.euler == 2);
    CHECK(closed_and_oriented(soup));
    CHECK(r.volume == doctest::Approx(2.0));
    REQUIRE(r.repairs.size() == 1);
    CHECK(r.repairs[0] ==
          "welded " + std::to_string(3 * b.num_triangles() - nv) + " duplicate vertices");
  }
  vtm::Surface s = vtm::make_sphere(1.0, 2);
  const vtm::Surface before = s;
  s.points.insert(s.points.begin(), {5, 5, 5, 6, 6, 6});  // two unused vertices in front
  for (uint32_t& v : s.triangles) v += 2;
  s.points.insert(s.points.end(), {7, 7, 7});  // and one at the end
  vtm::SurfaceReport r = vtm::check_surface(s);
  CHECK(s.points == before.points);
  CHECK(s.triangles == before.triangles);
  REQUIRE(r.repairs.size() == 1);
  CHECK(r.repairs[0] == "dropped 3 unreferenced vertices");
}

TEST_CASE("a sphere with a void given the wrong orientation") {
  vtm::Surface s = vtm::merge_surfaces({vtm::make_sphere(2.0, 3), vtm::make_sphere(1.0, 3)});
  const size_t outer = vtm::make_sphere(2.0, 3).num_triangles();
  vtm::SurfaceReport r = vtm::check_surface(s);
  CHECK(closed_and_oriented(s));
  CHECK(r.shells == 2);
  CHECK(r.components == 1);
  CHECK(r.voids == 1);
  CHECK(r.euler == 4);
  CHECK(r.shell.at(0).depth == 0);
  CHECK(r.shell.at(1).depth == 1);
  CHECK(r.shell.at(1).volume < 0);
  CHECK(r.volume == doctest::Approx(4.0 / 3.0 * kPi * 7).epsilon(0.03));
  CHECK(r.volume == doctest::Approx(signed_volume(s)));
  REQUIRE(r.repairs.size() == 1);
  CHECK(r.repairs[0] ==
        "reoriented shell 1 (" + std::to_string(s.num_triangles() - outer) + " triangles)");
  // Inner triangles face the centre (into the void), outer ones away.
  for (size_t t = 0; t < s.num_triangles(); ++t) {
    const double* a = &s.points[3 * s.triangles[3 * t]];
    const double* b = &s.points[3 * s.triangles[3 * t + 1]];
    const double* c = &s.points[3 * s.triangles[3 * t + 2]];
    double n[3], m[3];
    for (int k = 0; k < 3; ++k) m[k] = a[k] + b[k] + c[k];
    n[0] = (b[1] - a[1]) * (c[2] - a[2]) - (b[2] - a[2]) * (c[1] - a[1]);
    n[1] = (b[2] - a[2]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[2] - a[2]);
    n[2] = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    const double dot = n[0] * m[0] + n[1] * m[1] + n[2] * m[2];
    if (t < outer)
      CHECK(dot > 0);
    else
      CHECK(dot < 0);
  }
  // Given right, nothing to repair; an island inside the void is a component.
  vtm::Surface ok =
      vtm::merge_surfaces({vtm::make_sphere(2.0, 2), vtm::flipped(vtm::make_sphere(1.0, 2))});
  CHECK(vtm::check_surface(ok).repairs.empty());
  vtm::Surface nest = vtm::merge_surfaces(
      {vtm::make_sphere(0.5, 2), vtm::flipped(vtm::make_sphere(3.0, 2)), vtm::make_sphere(2.0, 2)});
  r = vtm::check_surface(nest);
  CHECK(closed_and_oriented(nest));
  CHECK(r.components == 2);
  CHECK(r.voids == 1);
  CHECK(r.shell.at(0).depth == 2);
  CHECK(r.shell.at(1).depth == 0);
  CHECK(r.shell.at(2).depth == 1);
  CHECK(r.repairs.size() == 2);  // shells 1 and 2
  CHECK(r.volume == doctest::Approx(signed_volume(nest)));
  CHECK(r.volume > 0);
}

TEST_CASE("two disjoint tori") {
  vtm::Surface a = vtm::make_torus(1.0, 0.4, 48, 24);
  vtm::Surface b = translated(vtm::flipped(vtm::make_torus(1.0, 0.4, 48, 24)), 3.0, 0.5, 0.1);
  vtm::Surface s = vtm::merge_surfaces({a, b});
  vtm::SurfaceReport r = vtm::check_surface(s);
  CHECK(closed_and_oriented(s));
  CHECK(r.shells == 2);
  CHECK(r.components == 2);
  CHECK(r.voids == 0);
  CHECK(r.euler == 0);
  CHECK(r.volume == doctest::Approx(2 * signed_volume(a)));
  REQUIRE(r.repairs.size() == 1);
  CHECK(r.repairs[0] == "reoriented shell 1 (" + std::to_string(b.num_triangles()) + " triangles)");
  // Overlapping tori: refused.
  vtm::Surface linked = vtm::merge_surfaces({a, translated(a, 1.0, 0, 0)});
  CHECK(contains(refusal(linked), "self-intersection"));
}

TEST_CASE("exact triangle pair tests") {
  using namespace vtm::surface_check_detail;
  const double a[3] = {0, 0, 0}, b[3] = {4, 0, 0}, c[3] = {0, 4, 0};
  // A vertex exactly on the face, and just above it.
  const double d[3] = {1, 1, 0}, e[3] = {1, 1, 3}, f[3] = {2, 1, 3};
  CHECK(triangles_intersect(a, b, c, d, e, f));
  const double d2[3] = {1, 1, 1e-30};
  CHECK(!triangles_intersect(a, b, c, d2, e, f));
  // Crossing through the interior.
  const double g[3] = {1, 1, -1};
  CHECK(triangles_intersect(a, b, c, g, e, f));
  // Coplanar: overlapping, disjoint, nested, touching at an edge point.
  const double p[3] = {1, 1, 0}, q[3] = {5, 1, 0}, r[3] = {1, 5, 0};
  CHECK(triangles_intersect(a, b, c, p, q, r));
  const double p2[3] = {3, 3, 0}, q2[3] = {6, 3, 0}, r2[3] = {3, 6, 0};
  CHECK(!triangles_intersect(a, b, c, p2, q2, r2));
  const double s1[3] = {0.5, 0.5, 0}, s2[3] = {1, 0.5, 0}, s3[3] = {0.5, 1, 0};
  CHECK(triangles_intersect(a, b, c, s1, s2, s3));
  const double t1[3] = {2, 2, 0}, t2[3] = {5, 5, 0}, t3[3] = {2, 5, 0};
  CHECK(triangles_intersect(a, b, c, t1, t2, t3));  // t1 on the hypotenuse
  // Sharing vertex a: flat cones side by side, overlapping, a fin.
  const double u1[3] = {-4, 0, 0}, u2[3] = {0, -4, 0}, w1[3] = {1, 1, 0}, w2[3] = {1, 3, 0};
  CHECK(!triangles_overlap_at_vertex(a, b, c, u1, u2));
  CHECK(triangles_overlap_at_vertex(a, b, c, w1, w2));
  const double z1[3] = {1, 1, 1}, z2[3] = {1, 2, 1};
  CHECK(!triangles_overlap_at_vertex(a, b, c, z1, z2));
  const double y1[3] = {1, 1, 0}, y2[3] = {1, 1, 5};  // an edge from a along the face
  CHECK(triangles_overlap_at_vertex(a, b, c, y1, y2));
  const double x1[3] = {1, 1, -1}, x2[3] = {1.5, 1, 1};  // opposite edge pierces the face
  CHECK(triangles_overlap_at_vertex(a, b, c, x1, x2));
  // Sharing edge ab: flat continuation, a fold back, a dihedral.
  const double o1[3] = {0, -4, 0}, o2[3] = {1, 1, 0}, o3[3] = {1, 1, 1};
  CHECK(!triangles_overlap_at_edge(a, b, c, o1));
  CHECK(triangles_overlap_at_edge(a, b, c, o2));
  CHECK(!triangles_overlap_at_edge(a, b, c, o3));
  CHECK(collinear(a, b, b));
  const double m[3] = {2, 0, 0};
  CHECK(collinear(a, m, b));
  CHECK(!collinear(a, b, c));
}
