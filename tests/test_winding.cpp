// The generalized winding number: solid angles against closed forms, the
// values that define the domain of imperfect surfaces (overlapping shells,
// a missing face, reversed shells, a torus), and the fast evaluation by the
// cluster tree against the exact sum everywhere, near the surface too.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

#include "mesh_fixtures.h"
#include "vtm.h"
#include "vtm/domain/winding.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

vtm::Surface translated(vtm::Surface s, double dx) {
  for (size_t i = 0; i < s.num_vertices(); ++i) s.points[3 * i] += dx;
  return s;
}

// The exact sum equals value; the fast one is within its error at the
// default accuracy (0.04 measured on bunny00: tests allow 0.08), and the
// inside decision is the exact one's.
void check_winding(const vtm::WindingNumber& w, const double* q, double value) {
  CAPTURE(q[0]);
  CAPTURE(q[1]);
  CAPTURE(q[2]);
  CHECK(std::abs(w.exact(q) - value) < 1e-9);
  CHECK(std::abs(w(q) - value) < 0.08);
  CHECK(w.inside(q) == (value >= 0.5));
}

}  // namespace

TEST_CASE("solid angle of a triangle: closed forms and signs") {
  const double o[3] = {0, 0, 0}, x[3] = {1, 0, 0}, y[3] = {0, 1, 0}, z[3] = {0, 0, 1};
  // The octant triangle seen from the origin: an eighth of the sphere, and
  // counterclockwise seen from there.
  CHECK(vtm::triangle_solid_angle(x, y, z, o) == doctest::Approx(4 * kPi / 8).epsilon(1e-14));
  CHECK(vtm::triangle_solid_angle(x, z, y, o) == doctest::Approx(-4 * kPi / 8).epsilon(1e-14));
  // From a point in its plane: 0.
  const double in_plane[3] = {2, -1, 0};
  CHECK(vtm::triangle_solid_angle(x, y, o, in_plane) == 0);
  // From just above the centre of a big triangle: close to a hemisphere.
  const double a[3] = {-1e3, -1e3, 0}, b[3] = {1e3, -1e3, 0}, c[3] = {0, 1e3, 0},
               q[3] = {0, 0, -1e-3};
  CHECK(vtm::triangle_solid_angle(a, b, c, q) == doctest::Approx(2 * kPi).epsilon(1e-5));
}

TEST_CASE("winding number: 1 inside a closed shell, 0 outside, -1 for a reversed one") {
  const vtm::Surface sphere = vtm::make_sphere(1.0, 3);
  const vtm::WindingNumber w(sphere);
  const double centre[3] = {0, 0, 0}, near_in[3] = {0.97, 0, 0}, near_out[3] = {0, 1.03, 0},
               far[3] = {5, 4, 3};
  check_winding(w, centre, 1);
  check_winding(w, near_in, 1);
  check_winding(w, near_out, 0);
  check_winding(w, far, 0);
  const vtm::WindingNumber reversed(vtm::flipped(sphere));
  check_winding(reversed, centre, -1);

  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 48, 16);
  const vtm::WindingNumber wt(torus);
  const double in_tube[3] = {1, 0, 0.1}, in_hole[3] = {0, 0, 0}, above[3] = {1, 0, 0.5};
  check_winding(wt, in_tube, 1);
  check_winding(wt, in_hole, 0);
  check_winding(wt, above, 0);
}

TEST_CASE("winding number of imperfect surfaces: overlapping shells, a missing face") {
  // Two overlapping spheres as one soup: 2 where they overlap, 1 in either
  // alone, 0 outside; {w >= 1/2} is their union.
  const vtm::Surface a = vtm::make_sphere(1.0, 3);
  const vtm::WindingNumber w(vtm::merge_surfaces({a, translated(a, 1.2)}));
  const double both[3] = {0.6, 0, 0}, left[3] = {-0.5, 0, 0}, right[3] = {1.8, 0, 0},
               outside[3] = {0.6, 0, 0.95};
  check_winding(w, both, 2);
  check_winding(w, left, 1);
  check_winding(w, right, 1);
  check_winding(w, outside, 0);

  // A cube with its face x = 1 missing: from the centre each face is a
  // sixth of the sphere, so 5/6; the value falls through 1/2 across the
  // hole, and is about 0 beyond it.
  const vtm::WindingNumber open(vtm_test::cube_without_face_x1());
  const double centre[3] = {0.5, 0.5, 0.5}, in_hole[3] = {1.0, 0.5, 0.5},
               beyond[3] = {3.0, 0.5, 0.5};
  check_winding(open, centre, 5.0 / 6.0);
  CHECK(std::abs(open.exact(in_hole) - 0.5) < 1e-9);  // on the level set itself
  CHECK(std::abs(open.exact(beyond)) < 0.05);
  const double just_in[3] = {0.99, 0.5, 0.5}, just_out[3] = {1.01, 0.5, 0.5};
  CHECK(open.exact(just_in) > 0.5);
  CHECK(open.exact(just_out) < 0.5);
  CHECK(open.inside(just_in));
  CHECK(!open.inside(just_out));
}

TEST_CASE("winding number: the cluster tree agrees with the exact sum") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 96, 32);
  const vtm::Surface soup = vtm::merge_surfaces(
      {torus, translated(vtm::make_sphere(0.5, 4), 1.0), vtm_test::cube_without_face_x1()});
  const vtm::WindingNumber w(soup);
  REQUIRE(w.num_triangles() == soup.num_triangles());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> box(-1.6, 2.0);
  std::uniform_int_distribution<size_t> vertex(0, soup.num_vertices() - 1);
  std::normal_distribution<double> jitter(0.0, 1e-3);
  double worst = 0;
  for (int i = 0; i < 3000; ++i) {
    double q[3];
    if (i % 2) {
      for (double& c : q) c = box(rng);
    } else {  // near the surface, where clusters are opened down to triangles
      const size_t v = vertex(rng);
      for (int k = 0; k < 3; ++k) q[k] = soup.points[3 * v + k] + jitter(rng);
    }
    worst = std::max(worst, std::abs(w(q) - w.exact(q)));
  }
  MESSAGE("largest |fast - exact| over 3000 points: " << worst);
  CHECK(worst < 0.08);
  // The error falls as 1 / accuracy^2; the inside decisions are the exact
  // sum's wherever that is not within 1e-3 of 1/2.
  double worst_fine = 0;
  int decided = 0;
  for (int i = 0; i < 500; ++i) {
    double q[3];
    for (double& c : q) c = box(rng);
    const double e = w.exact(q);
    worst_fine = std::max(worst_fine, std::abs(w.at(q, vtm::WindingNumber::kFineAccuracy) - e));
    if (std::abs(e - 0.5) < 1e-3) continue;
    CHECK(w.inside(q) == (e >= 0.5));
    ++decided;
  }
  CHECK(decided > 450);
  CHECK(worst_fine < 2e-3);
  CHECK(worst_fine < worst / 8);
}
