// The optimiser's phases (vtm/optimise/odt_state.h) on small hand-made
// configurations: Eq. 8 targets of known stars, CCVT centroids of known
// samples, the sample owners' walks (slack, safe radius), the capture threshold,
// corner pinning, the boundary blend and the circumcenter guard.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "delaunay/delaunay.h"
#include "vtm.h"
#include "vtm/domain/aabb_tree.h"
#include "vtm/optimise/odt_state.h"

using namespace vtm::odt_detail;
using doctest::Approx;

namespace {

// The inputs an OdtState keeps references to. One thread, the paper's
// rules (no blend, no over-relaxation, no capture threshold), mu = 1.
struct Run {
  std::vector<double> points;
  vtm::OdtBoundary boundary;
  vtm::SizingFunction mu = [](const double*) { return 1.0; };
  vtm::OdtOptions options;
  vtm_delaunay::Delaunay dt;
  explicit Run(std::vector<double> p) : points(std::move(p)) {
    options.threads = 1;
    options.boundary_odt = 0;
    options.over_relaxation = 1;
    options.capture_area = 0;
  }
};

// The phases of an iteration up to the per-vertex sums, as optimize runs
// them.
vtm::OdtIteration run_to_sums(OdtState& s, int iteration) {
  vtm::OdtIteration it = begin_iteration(s, iteration);
  triangulate(s, it);
  boundary_quadrature(s, it);
  compute_tet_terms(s);
  sum_odt_terms(s);
  return it;
}

void check_point(const double* p, double x, double y, double z) {
  CHECK(p[0] == Approx(x));
  CHECK(p[1] == Approx(y));
  CHECK(p[2] == Approx(z));
}

// The origin and the points a1 e_x, -a2 e_x, b1 e_y, -b2 e_y, c1 e_z,
// -c2 e_z. The star of the origin is the 8 tets (0, +-a e_x, +-b e_y,
// +-c e_z), each right-angled at 0: circumcenter (+-a/2, +-b/2, +-c/2),
// volume a b c / 6, and Delaunay (the sphere through 0 and a e_x, b e_y,
// c e_z leaves -a2 e_x outside for any a, b, c > 0). Summing Eq. 8 over the
// eight, with B = b1 + b2 and C = c1 + c2:
//   x* = (a1^2 - a2^2) / 2 * B C / 6  /  ((a1 + a2) B C / 6) = (a1 - a2) / 2,
// and likewise y* = (b1 - b2) / 2, z* = (c1 - c2) / 2.
std::vector<double> octahedron_star() {
  return {0, 0, 0, 2, 0, 0, -1, 0, 0, 0, 3, 0, 0, -1, 0, 0, 0, 1, 0, 0, -2};
}

// Four vertices, far apart, for the boundary tests.
std::vector<double> corner_tet(double edge) {
  return {0, 0, 0, edge, 0, 0, 0, edge, 0, 0, 0, edge};
}

}  // namespace

TEST_CASE("Eq. 8: the centre of a known star goes to the mass-weighted mean of the circumcenters") {
  Run r(octahedron_star());
  OdtState s(r.points, r.boundary, r.mu, r.options, r.dt);
  run_to_sums(s, 1);
  CHECK(r.dt.num_finite_tets() == 8);
  // The mass of the star: (a1 + a2)(b1 + b2)(c1 + c2) / 6 = 3 * 4 * 3 / 6.
  CHECK(s.interior[3] == Approx(6));
  double p[3];
  vertex_target(s, 0, p);
  check_point(p, 0.5, 1, -0.5);
}

TEST_CASE("Eq. 8 with a sizing field: the tets weigh |T| / mu^3 at their centroids") {
  Run r(octahedron_star());
  // mu = 1/2 on the side x < 0: the tets there weigh 8 times more. In x:
  // (a1^2 - 8 a2^2) / (2 (a1 + 8 a2)) = (4 - 8) / 20; y and z unchanged, as
  // the weight depends on the x side only.
  r.mu = [](const double* g) { return g[0] < 0 ? 0.5 : 1.0; };
  OdtState s(r.points, r.boundary, r.mu, r.options, r.dt);
  run_to_sums(s, 1);
  CHECK(s.interior[3] == Approx((2 + 8 * 1) * 4 * 3 / 6.0));
  double p[3];
  vertex_target(s, 0, p);
  check_point(p, -0.2, 1, -0.5);
}

TEST_CASE("over-relaxation: x + w (x* - x) until over_relaxation_until") {
  Run r(octahedron_star());
  r.options.over_relaxation = 1.5;
  r.options.over_relaxation_until = 0.5;
  r.options.max_iterations = 10;
  OdtState s(r.points, r.boundary, r.mu, r.options, r.dt);
  run_to_sums(s, 1);
  double p[3];
  vertex_target(s, 0, p);
  check_point(p, 0.75, 1.5, -0.75);  // from x = 0: 1.5 x*
  begin_iteration(s, 6);             // past the cut-off: the paper's update
  vertex_target(s, 0, p);
  check_point(p, 0.5, 1, -0.5);
}

TEST_CASE("CCVT: a boundary vertex's target is the weighted centroid of its samples") {
  Run r(corner_tet(10));
  r.boundary.surface_points = {1, 0, 0, 0, 2, 0, 9, 1, 0};
  r.boundary.surface_weights = {1, 3, 2};
  r.boundary.surface_areas = {0.5, 0.25, 1};
  OdtState s(r.points, r.boundary, r.mu, r.options, r.dt);
  const vtm::OdtIteration it = run_to_sums(s, 1);
  CHECK(s.owner == std::vector<uint32_t>{0, 0, 1});
  CHECK(it.walks == 3);  // the kd-tree answers every sample
  CHECK(it.boundary == 2);
  CHECK(s.is_boundary == std::vector<uint8_t>{1, 1, 0, 0});
  CHECK(s.area[0] == Approx(0.75));
  double p[3];
  vertex_target(s, 0, p);
  check_point(p, 0.25, 1.5, 0);  // (1 (1, 0, 0) + 3 (0, 2, 0)) / 4
  vertex_target(s, 1, p);
  check_point(p, 9, 1, 0);
}

TEST_CASE("CCVT on creases: the crease samples' centroid wins, their distinct edges kept") {
  Run r(corner_tet(10));
  r.boundary.surface_points = {0.5, 0.5, 0};
  r.boundary.surface_weights = {1};
  r.boundary.surface_areas = {1};
  r.boundary.crease_points = {0, 0, 1, 0, 0, 2, 0, 0, 3};
  r.boundary.crease_weights = {2, 1, 1};
  r.boundary.crease_elements = {5, 5, 7};
  OdtState s(r.points, r.boundary, r.mu, r.options, r.dt);
  run_to_sums(s, 1);
  CHECK(s.owner == std::vector<uint32_t>{0, 0, 0, 0});
  CHECK(s.crease_edge[0] == 5);
  CHECK(s.crease_edge[1] == 7);
  CHECK(s.crease_edge[2] == vtm_delaunay::kNone);
  double p[3];
  vertex_target(s, 0, p);
  check_point(p, 0, 0, 1.75);  // (2 * 1 + 1 * 2 + 1 * 3) / 4, not the surface sample
}

TEST_CASE(
    "sample owners: walks from given owners, none while the slack lasts or within the safe "
    "radius") {
  Run r(corner_tet(10));
  r.boundary.surface_points = {1, 0, 0, 0, 2, 0, 9, 1, 0};
  r.boundary.surface_weights = {1, 1, 1};
  r.boundary.surface_areas = {1, 1, 1};
  const std::vector<uint32_t> given = {3, 3, 3};  // wrong: the walks fix them
  OdtState s(r.points, r.boundary, r.mu, r.options, r.dt, nullptr, &given);
  vtm::OdtIteration it = run_to_sums(s, 1);
  CHECK(s.owner == std::vector<uint32_t>{0, 0, 1});
  CHECK(it.walks == 3);
  // Nothing moved: each owner keeps its lead, no sample walks.
  it = run_to_sums(s, 2);
  CHECK(it.walks == 0);
  CHECK(s.owner == std::vector<uint32_t>{0, 0, 1});
  // Vertex 1 comes from (10, 0, 0) to (1.2, 0, 0), next to the first
  // sample: a move larger than every sample's slack (half its owner's lead:
  // 4, 3 and about 3.8), and no sample within its owner's safe radius, so
  // all walk, and the first changes hands.
  r.points[3] = 1.2;
  s.step[1] = 8.8;
  it = run_to_sums(s, 3);
  CHECK(it.walks == 3);
  CHECK(s.owner == std::vector<uint32_t>{1, 0, 1});
  // Vertices 2 and 3 said to move a lot (they stay): no slack holds, but
  // the first sample, 0.2 from vertex 1 whose nearest neighbour is 1.2
  // away, lies within half that distance (its safe radius): no walk.
  s.step[2] = s.step[3] = 100;
  it = run_to_sums(s, 4);
  CHECK(it.walks == 2);
  CHECK(s.owner == std::vector<uint32_t>{1, 0, 1});
}

TEST_CASE("capture threshold: an interior vertex with a sliver of the surface stays interior") {
  Run r(corner_tet(10));
  r.options.capture_area = 0.25;
  r.options.edge_scale = 2;
  OdtState s(r.points, r.boundary, r.mu, r.options, r.dt);
  // The least area: 0.25 hexagonal cells of edge 2, 0.25 * sqrt(3) / 2 * 4.
  const double least = 0.25 * std::sqrt(3.0) / 2 * 4;
  const double areas[4] = {least - 0.005, least + 0.005, 0.1, 0.1};
  for (size_t v = 0; v < 4; ++v) {
    s.surface[4 * v] = 5;
    s.surface[4 * v + 3] = 1;
    s.area[v] = areas[v];
  }
  s.is_boundary[2] = 1;     // a boundary vertex already keeps its samples
  s.crease[4 * 3 + 3] = 1;  // and crease samples always capture
  vtm::OdtIteration it = begin_iteration(s, 1);
  refuse_small_captures(s, it);  // the first iteration: the paper's rule
  CHECK(it.refused == 0);
  CHECK(s.surface[3] == 1);
  it = begin_iteration(s, 2);
  refuse_small_captures(s, it);
  CHECK(it.refused == 1);
  CHECK(s.surface[0] == 0);
  CHECK(s.surface[3] == 0);
  CHECK(s.area[0] == 0);
  for (size_t v = 1; v < 4; ++v) CHECK(s.surface[4 * v + 3] == 1);
  mark_boundary_vertices(s, it);
  CHECK(s.is_boundary == std::vector<uint8_t>{0, 1, 1, 1});
  CHECK(it.captured == 2);  // vertices 1 and 3; 2 was one already
}

TEST_CASE("corners pin their nearest vertex; a second corner takes the nearest free neighbour") {
  Run r(corner_tet(1));
  // Both corners are nearest to vertex 0; of its neighbours, vertex 2 is
  // the nearest to the second (0.955, against 1.006 and 1.101).
  r.boundary.corners = {0.1, 0, 0, -0.1, 0.05, 0};
  OdtState s(r.points, r.boundary, r.mu, r.options, r.dt);
  const vtm::OdtIteration it = run_to_sums(s, 1);
  CHECK(s.pin == std::vector<int32_t>{0, -1, 1, -1});
  CHECK(it.pinned == 2);
  CHECK(it.boundary == 2);
  double p[3];
  vertex_target(s, 0, p);  // exactly onto the corners
  CHECK((p[0] == 0.1 && p[1] == 0 && p[2] == 0));
  vertex_target(s, 2, p);
  CHECK((p[0] == -0.1 && p[1] == 0.05 && p[2] == 0));
}

TEST_CASE("boundary blend: boundary_odt of the inner Eq. 8 position, projected onto the surface") {
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  const vtm::AabbTree tree(vtm::make_box(lo, hi, 2));
  Run r(corner_tet(1));
  r.boundary.tree = &tree;
  r.boundary.surface_normals = {0, 0, -1};  // kept: the vertices' normal sums are
  r.options.boundary_odt = 0.5;
  OdtState s(r.points, r.boundary, r.mu, r.options, r.dt);
  begin_iteration(s, 1);
  // Vertex 0: CCVT centroid (0.5, 0.5, 0) on the face z = 0, Eq. 8 over its
  // inside tets (0.3, 0.5, 0.2); the blend (0.4, 0.5, 0.1) is nearest to
  // the face z = 0.
  const double surface[4] = {1, 1, 0, 2}, inner[4] = {0.6, 1, 0.4, 2};
  std::copy(surface, surface + 4, &s.surface[0]);
  std::copy(inner, inner + 4, &s.inner[0]);
  s.area[0] = 1;
  s.normal_sum[2] = -1;
  double p[3];
  vertex_target(s, 0, p);
  check_point(p, 0.4, 0.5, 0);
  // Samples facing both ways (a part thinner than an edge): no blend, the
  // CCVT centroid.
  s.normal_sum[2] = 0.1;
  vertex_target(s, 0, p);
  check_point(p, 0.5, 0.5, 0);
}

TEST_CASE("the circumcenter guard: a runaway circumcenter comes back to the longest edge") {
  const double g[3] = {1, 1, 1};
  double far[3] = {7, 9, 1};  // 10 from g, longest edge 2: 1/5 of the way
  clamp_circumcenter(g, 4, far);
  check_point(far, 2.2, 2.6, 1);
  double near[3] = {2, 2, 1};  // within the ball: kept
  clamp_circumcenter(g, 4, near);
  CHECK((near[0] == 2 && near[1] == 2 && near[2] == 1));
  double overflow[3] = {1e200, 1, 1};  // its distance overflows: to g
  clamp_circumcenter(g, 4, overflow);
  CHECK((overflow[0] == 1 && overflow[1] == 1 && overflow[2] == 1));
}
