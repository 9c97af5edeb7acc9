// What the winding-number repair sees in the imperfect surfaces of issue
// 17: overlapping spheres (the union), a cube with a face missing (closed
// over), a sphere with a repeated inward patch, two tets sharing a vertex,
// a torus whose tube passes through itself; and a clean surface, kept whole.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "mesh_fixtures.h"
#include "vtm.h"
#include "vtm/domain/repair.h"
#include "vtm/domain/surface_check.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

vtm::Surface translated(vtm::Surface s, double dx) {
  for (size_t i = 0; i < s.num_vertices(); ++i) s.points[3 * i] += dx;
  return s;
}

double enclosed_volume(const vtm::Surface& s) {
  double v = 0;
  for (size_t t = 0; t < s.num_triangles(); ++t) {
    const double* a = &s.points[3 * s.triangles[3 * t]];
    const double* b = &s.points[3 * s.triangles[3 * t + 1]];
    const double* c = &s.points[3 * s.triangles[3 * t + 2]];
    v += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
          a[2] * (b[0] * c[1] - b[1] * c[0])) /
         6;
  }
  return v;
}

vtm::RepairedBoundary repaired(const vtm::Surface& s) {
  vtm::RepairOptions o;
  o.volume_grid = 80;
  return vtm::repair_boundary(s, o);
}

}  // namespace

TEST_CASE("repair: a clean surface is kept whole, with its volume") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 64, 24);
  const auto r = repaired(vtm::flipped(torus));  // inward: oriented back out
  CHECK(r.report.kept == torus.num_triangles());
  CHECK(r.report.kept_reversed == 0);
  CHECK(r.report.flipped_triangles == torus.num_triangles());
  CHECK(r.report.buried + r.report.outside == 0);
  CHECK(r.report.holes == 0);
  CHECK(r.report.kept_area == doctest::Approx(r.report.input_area));
  const double v = enclosed_volume(torus);
  CHECK(r.report.volume == doctest::Approx(v).epsilon(0.01));
  CHECK(enclosed_volume(r.boundary) == doctest::Approx(v).epsilon(1e-12));
}

TEST_CASE("repair: two overlapping spheres give their union") {
  const vtm::Surface a = vtm::make_sphere(1.0, 3);
  const double d = 1.2;
  const auto r = repaired(vtm::merge_surfaces({a, translated(a, d)}));
  // The lens of two unit spheres d apart: pi (4 + d) (2 - d)^2 / 12.
  const double sphere = enclosed_volume(a);
  const double lens = kPi * (4 + d) * (2 - d) * (2 - d) / 12;
  CHECK(r.report.volume == doctest::Approx(2 * sphere - lens).epsilon(0.02));
  // The triangles of each sphere inside the other are dropped: the caps
  // beyond the plane x = d / 2, a share (1 - d/2) / 2 of each sphere's area.
  CHECK(r.report.buried > 0);
  CHECK(r.report.kept_area / r.report.input_area ==
        doctest::Approx(1 - (1 - d / 2) / 2).epsilon(0.02));
  CHECK(r.report.pieces == 2);
  // The cuts along the circle where they cross are not holes: their caps
  // would lie inside the union.
  CHECK(r.report.holes > 0);
  CHECK(r.report.filled_holes == 0);
  CHECK(r.report.components == 1);
}

TEST_CASE("repair: a cube with a face missing is closed over") {
  const vtm::Surface open = vtm_test::cube_without_face_x1(4);
  const auto r = repaired(open);
  CHECK(r.report.kept == open.num_triangles());
  CHECK(r.report.holes == 1);
  CHECK(r.report.hole_edges == 16);
  CHECK(r.report.hole_length == doctest::Approx(4));
  // Capped: w = 1/2 all over the open square (the other five faces fill
  // half the view from it), so the cap is flat, and the boundary closed.
  CHECK(r.report.filled_holes == 1);
  CHECK(r.report.fill_triangles > 0);
  for (size_t v = 0; v < r.boundary.num_vertices(); ++v)
    if (r.boundary.points[3 * v] > 0.999)
      CHECK(r.boundary.points[3 * v] == doctest::Approx(1).epsilon(1e-4));
  vtm::Surface closed = r.boundary;
  CHECK_NOTHROW(vtm::check_surface(closed));
  CHECK(enclosed_volume(r.boundary) == doctest::Approx(1).epsilon(1e-3));
  // {w >= 1/2} is the cube, its open side spanned nearly flat.
  CHECK(r.report.volume == doctest::Approx(1).epsilon(0.03));
}

TEST_CASE("repair: a repeated inward patch, two tets sharing a vertex") {
  vtm::Surface sphere = vtm::make_sphere(1.0, 3);
  const size_t n = sphere.num_triangles();
  for (size_t t = 0; t < n / 10; ++t) {  // a tenth of the triangles again, reversed
    const uint32_t* v = &sphere.triangles[3 * t];
    sphere.triangles.insert(sphere.triangles.end(), {v[0], v[2], v[1]});
  }
  const auto r = repaired(sphere);
  CHECK(r.report.duplicate_triangles == n / 10);
  CHECK(r.report.kept == n);
  CHECK(r.report.holes == 0);
  CHECK(r.report.volume ==
        doctest::Approx(enclosed_volume(vtm::make_sphere(1.0, 3))).epsilon(0.01));

  // Two tets sharing the vertex (0, 0, 0): a non-manifold vertex.
  vtm::Surface bowtie;
  bowtie.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1};
  bowtie.triangles = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 4, 5, 0, 6, 4, 0, 5, 6, 4, 6, 5};
  const auto b = repaired(bowtie);
  CHECK(b.report.kept + b.report.kept_reversed == 8);
  CHECK(b.report.holes == 0);
  CHECK(b.report.volume == doctest::Approx(2.0 / 6.0).epsilon(0.03));
}

TEST_CASE("repair: a torus whose tube passes through itself") {
  // A spindle torus (R < r): around the axis the inner side of the tube
  // passes through itself. Its sheets there face the axis, so the lemon
  // they enclose has w = 0: {w >= 1/2} is the apple swept by the meridian
  // disk at +R, less the lemon swept by the disk at -R. Every triangle
  // bounds it: none is dropped, no hole.
  const double R = 0.3, r = 0.5;
  const auto rep = repaired(vtm_test::any_torus(R, r, 96, 48));
  CHECK(rep.report.buried + rep.report.outside == 0);
  CHECK(rep.report.holes == 0);
  const double solid = vtm_test::spindle_torus_solid(R, r);
  CHECK(rep.report.volume == doctest::Approx(solid).epsilon(0.02));
  const double axis[3] = {0, 0, 0}, tube[3] = {0.5, 0, 0};
  CHECK(!rep.winding.inside(axis));
  CHECK(rep.winding.inside(tube));
}

TEST_CASE("repair: a shell inside another is a void, whichever way it faces") {
  const vtm::Surface outer = vtm::make_sphere(1.0, 3), inner = vtm::make_sphere(0.5, 3);
  const double expected = enclosed_volume(outer) - enclosed_volume(inner);
  for (const vtm::Surface& in : {inner, vtm::flipped(inner)}) {
    const auto r = repaired(vtm::merge_surfaces({outer, in}));
    CHECK(r.report.pieces == 2);
    CHECK(r.report.kept == outer.num_triangles() + inner.num_triangles());
    CHECK(r.report.volume == doctest::Approx(expected).epsilon(0.02));
    const double centre[3] = {0, 0, 0}, shell[3] = {0.75, 0, 0};
    CHECK(!r.winding.inside(centre));
    CHECK(r.winding.inside(shell));
  }
}
