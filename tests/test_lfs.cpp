// Local feature size (vtm/domain/lfs.h): known values on spheres, tori, slabs and
// boxes; positive and finite everywhere; deterministic; with the creases,
// the feature size of a piecewise smooth surface.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "delaunay/delaunay.h"
#include "vtm.h"
#include "vtm/domain/features.h"
#include "vtm/domain/lfs.h"
#include "vtm/domain/surface_check.h"
#include "vtm/report/quality.h"

namespace {

// lfs at the vertices and at the triangle centroids.
std::vector<double> lfs_on_surface(const vtm::LocalFeatureSize& lfs, const vtm::Surface& s) {
  std::vector<double> q = s.points;
  for (size_t f = 0; f < s.num_triangles(); ++f)
    for (int k = 0; k < 3; ++k)
      q.push_back((s.points[3 * s.triangles[3 * f] + k] + s.points[3 * s.triangles[3 * f + 1] + k] +
                   s.points[3 * s.triangles[3 * f + 2] + k]) /
                  3);
  std::vector<double> out(q.size() / 3);
  lfs.evaluate(q.data(), out.size(), out.data());
  return out;
}

void check_all_within(const std::vector<double>& v, double expected, double tolerance) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  CHECK(*lo >= expected * (1 - tolerance));
  CHECK(*hi <= expected * (1 + tolerance));
}

}  // namespace

TEST_CASE("sphere: lfs = radius") {
  const double r = 2.0;
  const vtm::Surface sphere = vtm::make_sphere(r, 5);
  vtm::LocalFeatureSize lfs;
  lfs.build(sphere);
  check_all_within(lfs_on_surface(lfs, sphere), r, 0.03);
  // A fine smooth mesh needs no supersamples.
  CHECK(lfs.num_samples() == sphere.num_vertices());
  CHECK(lfs.rounds() == 1);
  const double centre[3] = {0, 0, 0};
  CHECK(lfs(centre) < 0.05 * r);  // the poles gather at the centre
}

TEST_CASE("torus: lfs = tube radius") {
  const double R = 1.0, r = 0.3;
  const vtm::Surface torus = vtm::make_torus(R, r, 160, 48);
  vtm::LocalFeatureSize lfs;
  lfs.build(torus);
  check_all_within(lfs_on_surface(lfs, torus), r, 0.03);
}

TEST_CASE("hollow sphere: lfs = half the gap") {
  const vtm::Surface hollow =
      vtm::merge_surfaces({vtm::make_sphere(2.0, 4), vtm::flipped(vtm::make_sphere(1.6, 4))});
  vtm::LocalFeatureSize lfs;
  lfs.build(hollow);
  // At the samples the poles sit straight across the gap: within 5%.
  std::vector<double> at_samples(hollow.num_vertices());
  lfs.evaluate(hollow.points.data(), at_samples.size(), at_samples.data());
  check_all_within(at_samples, 0.2, 0.05);
  // Between samples the nearest pole is also up to one edge length h
  // sideways, so the bound there is sqrt(0.2^2 + h^2) (h = 0.15 at level 4).
  const double h = 0.15;
  for (double v : lfs_on_surface(lfs, hollow)) {
    CHECK(v >= 0.2 * 0.95);
    CHECK(v <= std::sqrt(0.2 * 0.2 + h * h));
  }
}

TEST_CASE("thin slab: half the thickness at the centre of a big face") {
  const double t = 0.1;
  const double lo[3] = {-1, -1, -t / 2}, hi[3] = {1, 1, t / 2};
  for (int n : {1, 4}) {
    CAPTURE(n);
    const vtm::Surface slab = vtm::make_box(lo, hi, n);
    vtm::LocalFeatureSize lfs;
    lfs.build(slab);
    CHECK(lfs.num_samples() > slab.num_vertices());  // coarse faces get supersamples
    for (double x : {0.0, 0.3, -0.5}) {
      const double top[3] = {x, 0.2, t / 2}, bottom[3] = {0.1, x, -t / 2};
      CHECK(lfs(top) == doctest::Approx(t / 2).epsilon(0.1));
      CHECK(lfs(bottom) == doctest::Approx(t / 2).epsilon(0.1));
    }
  }
}

TEST_CASE("box: positive and finite everywhere, sensible on the faces") {
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  for (int n : {1, 4}) {
    CAPTURE(n);
    const vtm::Surface cube = vtm::make_box(lo, hi, n);
    vtm::LocalFeatureSize lfs;
    lfs.build(cube);
    std::vector<double> v = lfs_on_surface(lfs, cube);
    v.insert(v.end(), lfs.sample_lfs().begin(), lfs.sample_lfs().end());
    for (double x : v) {
      CHECK(std::isfinite(x));
      CHECK(x > 0);
    }
    CHECK(*std::max_element(v.begin(), v.end()) < 0.5);
    // At a face centre: the distance to the medial axis (the planes at 45
    // degrees through the face's edges) is 0.5 / sqrt(2).
    const double centre[3] = {0.5, 0.5, 1.0};
    CHECK(lfs(centre) == doctest::Approx(0.5 / std::sqrt(2.0)).epsilon(0.1));
    // Towards an edge it decreases: at distance d from it, about d / sqrt(2).
    const double near_edge[3] = {0.5, 0.9, 1.0};
    CHECK(lfs(near_edge) == doctest::Approx(0.1 / std::sqrt(2.0)).epsilon(0.25));
  }
}

// With the creases the mesher fits, the medial sheets the edges of a box
// make are no poles: lfs is the distance to non-adjacent faces, not zero at
// the edges (the refinement rounds no longer chase it down), while a thin
// plate keeps its thickness.
TEST_CASE("box with its creases: the feature size of a piecewise smooth surface") {
  struct Case {
    double height, face_lfs, edge_lfs_min;
  };
  // Unit cube: half its side at a face centre (the centre of the cube),
  // and no less than a quarter of it anywhere. Plate 1 x 1 x 0.1: half its
  // thickness on its big faces, as without creases.
  for (const Case c : {Case{1.0, 0.5, 0.25}, Case{0.1, 0.05, 0.025}}) {
    CAPTURE(c.height);
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, c.height};
    const vtm::Surface box = vtm::make_box(lo, hi, 4);
    const vtm::Features features = vtm::detect_features(box, 20.0);
    REQUIRE(features.num_edges() == 12 * 4);
    vtm::LfsOptions with;
    with.creases = &features.edges;
    vtm::LocalFeatureSize plain, creased;
    plain.build(box);
    creased.build(box, with);
    const double centre[3] = {0.5, 0.5, c.height};
    CHECK(creased(centre) == doctest::Approx(c.face_lfs).epsilon(0.15));
    const double mid_edge[3] = {0.5, 0.0, c.height};
    CHECK(plain(mid_edge) < 0.25 * c.edge_lfs_min);  // the medial sheet reaches the edge
    const std::vector<double>& l = creased.sample_lfs();
    CHECK(*std::min_element(l.begin(), l.end()) >= c.edge_lfs_min);
    // The rounds stop early: the sheets no longer pull the spacing down.
    CHECK(creased.num_samples() < plain.num_samples());
  }
}

TEST_CASE("deterministic, and movable") {
  const double lo[3] = {0, 0, 0}, hi[3] = {2, 1, 0.5};
  const vtm::Surface box = vtm::make_box(lo, hi, 2);
  vtm::LocalFeatureSize a, b;
  a.build(box);
  b.build(box);
  CHECK(a.poles() == b.poles());
  CHECK(a.samples() == b.samples());
  CHECK(a.sample_lfs() == b.sample_lfs());
  const double p[3] = {1.0, 0.5, 0.5};
  const double before = a(p);
  vtm::LocalFeatureSize c = std::move(a);
  CHECK(c(p) == before);
  vtm::LocalFeatureSize d;
  d = std::move(c);
  CHECK(d(p) == before);
}

TEST_CASE("compute_poles on a sampled sphere") {
  // Samples on a sphere: every sample is on the hull, its second pole is at
  // the centre (all circumcenters are, up to rounding).
  const vtm::Surface sphere = vtm::make_sphere(1.0, 3);
  vtm_delaunay::Delaunay dt;
  dt.build(sphere.points.data(), sphere.num_vertices());
  const std::vector<double> poles = vtm::compute_poles(dt, sphere.points.data());
  REQUIRE(!poles.empty());
  for (double x : poles) CHECK(std::abs(x) < 1e-6);
}

TEST_CASE("options: feature angle and round limit") {
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  const vtm::Surface cube = vtm::make_box(lo, hi, 1);
  vtm::LfsOptions only_vertices;
  only_vertices.max_rounds = 0;
  vtm::LocalFeatureSize lfs;
  lfs.build(cube, only_vertices);
  CHECK(lfs.rounds() == 1);
  CHECK(lfs.num_samples() == 8);
  // The 8 corners are cospherical: one pole, at the centre.
  CHECK(lfs.sample_lfs()[0] == doctest::Approx(std::sqrt(3.0) / 2));
}

TEST_CASE("bad input") {
  vtm::Surface flat;
  flat.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  flat.triangles = {0, 1, 2, 1, 3, 2, 0, 2, 1, 1, 2, 3};
  vtm::LocalFeatureSize lfs;
  CHECK_THROWS_AS(lfs.build(flat), vtm::Error);
}

// End to end, K = 1: the creases of a box no longer pull its tets onto its
// edges (lfs driven to zero there gave a mean radius ratio of 0.84 with
// creases against 0.89 without at 5,000 vertices).
TEST_CASE("box at K = 1: as round with its creases as without") {
  const double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
  const vtm::Surface box = vtm::make_box(lo, hi, 4);
  vtm::Options o;
  o.vertices = 3000;
  o.gradation = 1;
  vtm::MeshInfo with_info, without_info;
  const vtm::TetMesh with = vtm::mesh(box, o, &with_info);
  o.feature_angle = 0;
  const vtm::TetMesh without = vtm::mesh(box, o, &without_info);
  REQUIRE(with_info.crease_edges == 12 * 4);
  REQUIRE(without_info.crease_edges == 0);
  const double mean_with = vtm::quality_report(with).radius_ratio_mean;
  const double mean_without = vtm::quality_report(without).radius_ratio_mean;
  CAPTURE(mean_with);
  CAPTURE(mean_without);
  CHECK(mean_with >= mean_without - 0.01);
}

TEST_CASE("rounds: each one brings new samples; a round would repeat the last is not built") {
  // A coarse thin torus with its creases (8 sides around the tube): its
  // spacings settle after a round whose samples are those of the round
  // before (a spacing shrank, but not enough to change them). That round
  // is not built again: the same field, sooner.
  vtm::Surface torus = vtm::make_torus(1, 0.15, 24, 8);
  vtm::check_surface(torus);
  const vtm::Features features = vtm::detect_features(torus, vtm::FeatureOptions());
  REQUIRE(features.num_edges() > 0);
  vtm::LfsOptions options;
  options.creases = &features.edges;
  vtm::LocalFeatureSize full;
  full.build(torus, options);
  REQUIRE(full.rounds() >= 3);
  std::vector<double> last;
  for (int k = 0; k < full.rounds(); ++k) {
    vtm::LfsOptions o = options;
    o.max_rounds = k;
    vtm::LocalFeatureSize l;
    l.build(torus, o);
    CHECK(l.rounds() == k + 1);
    if (k > 0) CHECK(l.samples() != last);
    last = l.samples();
  }
  // More rounds allowed: the same field.
  vtm::LfsOptions more = options;
  more.max_rounds = full.rounds() + 3;
  vtm::LocalFeatureSize m;
  m.build(torus, more);
  CHECK(m.rounds() == full.rounds());
  CHECK(m.samples() == full.samples());
  CHECK(lfs_on_surface(m, torus) == lfs_on_surface(full, torus));
}
