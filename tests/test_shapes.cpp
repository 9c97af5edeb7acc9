// The built-in shapes are closed, consistently outward oriented, and have
// the expected enclosed volume.
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <utility>

#include "vtm.h"
#include "test_util.h"

namespace {

using vtm_test::closed_and_oriented;
using vtm_test::signed_volume;

}  // namespace

TEST_CASE("torus, sphere and box are closed, outward and of the right volume") {
  const double pi = 3.141592653589793;
  vtm::Surface torus = vtm::make_torus(1.0, 0.4, 96, 48);
  CHECK(closed_and_oriented(torus));
  CHECK(signed_volume(torus) == doctest::Approx(2 * pi * pi * 1.0 * 0.4 * 0.4).epsilon(0.01));

  vtm::Surface sphere = vtm::make_sphere(2.0, 4);
  CHECK(sphere.num_triangles() == 20 * 256);
  CHECK(closed_and_oriented(sphere));
  CHECK(signed_volume(sphere) == doctest::Approx(4.0 / 3.0 * pi * 8).epsilon(0.01));

  const double lo[3] = {-1, 0, 2}, hi[3] = {1, 3, 2.5};
  vtm::Surface box = vtm::make_box(lo, hi, 3);
  CHECK(box.num_triangles() == 6 * 9 * 2);
  CHECK(box.num_vertices() == 6 * 16 - 12 * 4 + 8);
  CHECK(closed_and_oriented(box));
  CHECK(signed_volume(box) == doctest::Approx(2 * 3 * 0.5));

  vtm::Surface hollow =
      vtm::merge_surfaces({vtm::make_sphere(2.0, 3), vtm::flipped(vtm::make_sphere(1.0, 3))});
  CHECK(closed_and_oriented(hollow));
  CHECK(signed_volume(hollow) == doctest::Approx(4.0 / 3.0 * pi * 7).epsilon(0.02));
}

TEST_CASE("shape parameters are checked") {
  CHECK_THROWS_AS(vtm::make_torus(0.4, 1.0, 10, 10), vtm::Error);
  CHECK_THROWS_AS(vtm::make_sphere(-1, 2), vtm::Error);
  const double lo[3] = {0, 0, 0};
  CHECK_THROWS_AS(vtm::make_box(lo, lo, 2), vtm::Error);
}
