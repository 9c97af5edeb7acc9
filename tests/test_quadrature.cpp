// Quadrature samples (vtm/domain/quadrature.h): weights sum to the area and the
// crease length, samples lie on their elements, determinism for a seed.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "vtm.h"
#include "vtm/domain/features.h"
#include "vtm/domain/quadrature.h"

namespace {

double area_of(const vtm::Surface& s, size_t f) {
  const double* a = &s.points[3 * s.triangles[3 * f]];
  const double* b = &s.points[3 * s.triangles[3 * f + 1]];
  const double* c = &s.points[3 * s.triangles[3 * f + 2]];
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                       u[0] * v[1] - u[1] * v[0]};
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

// Barycentric coordinates of p in triangle f (least squares in its plane)
// and the distance of p to that plane.
void barycentric(const vtm::Surface& s, size_t f, const double* p, double w[3], double* off_plane) {
  const double* a = &s.points[3 * s.triangles[3 * f]];
  const double* b = &s.points[3 * s.triangles[3 * f + 1]];
  const double* c = &s.points[3 * s.triangles[3 * f + 2]];
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double q[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
  auto dot = [](const double* x, const double* y) {
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
  };
  const double uu = dot(u, u), uv = dot(u, v), vv = dot(v, v), qu = dot(q, u), qv = dot(q, v);
  const double det = uu * vv - uv * uv;
  w[1] = (vv * qu - uv * qv) / det;
  w[2] = (uu * qv - uv * qu) / det;
  w[0] = 1 - w[1] - w[2];
  double r2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double r = q[k] - w[1] * u[k] - w[2] * v[k];
    r2 += r * r;
  }
  *off_plane = std::sqrt(r2);
}

double sum(const std::vector<double>& x) {
  double t = 0;
  for (double v : x) t += v;
  return t;
}

}  // namespace

TEST_CASE("default counts grow with the budget") {
  const double lo[3] = {0, 0, 0}, hi[3] = {2, 2, 2};
  const vtm::Surface cube = vtm::make_box(lo, hi, 1);
  const vtm::Features f = vtm::detect_features(cube);
  CHECK(vtm::default_quadrature_counts(cube, f, 10).surface == 20000);
  CHECK(vtm::default_quadrature_counts(cube, f, 1000).surface == 100000);
  // Beyond 1K vertices: as N^(2/3), 8x the vertices -> 4x the samples.
  CHECK(vtm::default_quadrature_counts(cube, f, 8000).surface == 400000);
  CHECK(vtm::default_quadrature_counts(cube, f, 10000000).surface == 5000000);
  // Never fewer than kSamplesPerBoundaryVertex per expected boundary vertex,
  // up to kMaxSurfaceSamples; a smaller estimate changes nothing.
  CHECK(vtm::default_quadrature_counts(cube, f, 1000, 1000).surface == 100000);
  CHECK(vtm::default_quadrature_counts(cube, f, 1000, 10000).surface ==
        size_t(10000 * vtm::kSamplesPerBoundaryVertex));
  CHECK(vtm::default_quadrature_counts(cube, f, 10000000, 1e9).surface ==
        size_t(vtm::kMaxSurfaceSamples));
  // Creases at the surface spacing h = sqrt(A / surface): L / h samples.
  const vtm::QuadratureCounts c = vtm::default_quadrature_counts(cube, f, 1000);
  CHECK(c.crease == size_t(std::ceil(24.0 * std::sqrt(100000.0 / 24.0))));
  CHECK(vtm::default_quadrature_counts(vtm::make_sphere(1, 2), vtm::Features{}, 1000).crease == 0);
}

TEST_CASE("cube: weights sum to the area and the crease length; samples lie on their elements") {
  const double side = 2.0;
  const double lo[3] = {-1, 3, 0}, hi[3] = {-1 + side, 3 + side, side};
  for (int n : {1, 4}) {
    CAPTURE(n);
    const vtm::Surface cube = vtm::make_box(lo, hi, n);
    const vtm::Features f = vtm::detect_features(cube);
    vtm::QuadratureCounts counts;
    counts.surface = 30000;
    counts.crease = 1200;
    const vtm::Quadrature q = vtm::make_quadrature(cube, f, counts, 7);

    CHECK(q.surface.size() == doctest::Approx(30000).epsilon(0.001));
    CHECK(q.surface.points.size() == 3 * q.surface.size());
    CHECK(q.surface.elements.size() == q.surface.size());
    CHECK(sum(q.surface.weights) == doctest::Approx(6 * side * side).epsilon(1e-12));
    CHECK(q.crease.size() == doctest::Approx(1200).epsilon(0.01));
    CHECK(sum(q.crease.weights) == doctest::Approx(12 * side).epsilon(1e-12));

    // Surface samples inside their triangle, never on a crease (strictly
    // inside up to rounding), and per-triangle counts in proportion to area.
    std::vector<size_t> per_triangle(cube.num_triangles(), 0);
    size_t bad = 0;
    for (size_t i = 0; i < q.surface.size(); ++i) {
      const uint32_t t = q.surface.elements[i];
      REQUIRE(t < cube.num_triangles());
      ++per_triangle[t];
      double w[3], off;
      barycentric(cube, t, &q.surface.points[3 * i], w, &off);
      if (off > 1e-12 || std::min({w[0], w[1], w[2]}) < -1e-12) ++bad;
    }
    CHECK(bad == 0);
    double total_area = 0;
    for (size_t t = 0; t < cube.num_triangles(); ++t) total_area += area_of(cube, t);
    for (size_t t = 0; t < cube.num_triangles(); ++t) {
      const double share = double(q.surface.size()) * area_of(cube, t) / total_area;
      CHECK(double(per_triangle[t]) >= std::floor(share) - 1);
      CHECK(double(per_triangle[t]) <= std::ceil(share) + 1);
    }

    // Crease samples on their crease edge.
    bad = 0;
    for (size_t i = 0; i < q.crease.size(); ++i) {
      const uint32_t e = q.crease.elements[i];
      REQUIRE(e < f.num_edges());
      const double* a = &cube.points[3 * f.edges[2 * e]];
      const double* b = &cube.points[3 * f.edges[2 * e + 1]];
      const double* p = &q.crease.points[3 * i];
      double t = 0, len2 = 0;
      for (int k = 0; k < 3; ++k) {
        t += (p[k] - a[k]) * (b[k] - a[k]);
        len2 += (b[k] - a[k]) * (b[k] - a[k]);
      }
      t /= len2;
      double off = 0;
      for (int k = 0; k < 3; ++k) off += std::pow(p[k] - a[k] - t * (b[k] - a[k]), 2);
      if (t < -1e-12 || t > 1 + 1e-12 || std::sqrt(off) > 1e-12) ++bad;
      CHECK_FALSE(vtm::is_pinned(q.crease.weights[i]));
    }
    CHECK(bad == 0);

    // Corners: the 8 box corners, pinned.
    CHECK(q.corners.size() == 8);
    for (size_t i = 0; i < q.corners.size(); ++i) {
      CHECK(vtm::is_pinned(q.corners.weights[i]));
      for (int k = 0; k < 3; ++k)
        CHECK(q.corners.points[3 * i + k] == cube.points[3 * q.corners.elements[i] + k]);
    }
  }
}

TEST_CASE("stratified samples cover a coarse triangle evenly") {
  // make_box(..., 1): each face is two triangles; 20000 samples on the unit
  // square z = 0 face. Stratification: every cell of a 10 x 10 grid over the
  // face gets close to its 1/100 share (uniform random sampling would give
  // +-10% at 3 sigma; strata do much better).
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  const vtm::Surface cube = vtm::make_box(lo, hi, 1);
  vtm::QuadratureCounts counts;
  counts.surface = 120000;
  const vtm::Quadrature q = vtm::make_quadrature(cube, vtm::Features{}, counts, 3);
  std::vector<int> cells(100, 0);
  int on_face = 0;
  for (size_t i = 0; i < q.surface.size(); ++i) {
    const double* p = &q.surface.points[3 * i];
    if (p[2] != 0) continue;
    ++on_face;
    const int cx = std::min(9, int(p[0] * 10)), cy = std::min(9, int(p[1] * 10));
    ++cells[10 * cy + cx];
  }
  CHECK(on_face == doctest::Approx(20000).epsilon(0.001));
  const auto [lo_it, hi_it] = std::minmax_element(cells.begin(), cells.end());
  CHECK(*lo_it > 0.94 * on_face / 100);
  CHECK(*hi_it < 1.06 * on_face / 100);
}

TEST_CASE("the same samples on 1, 2 and 3 threads") {
  // 20,480 triangles: several chunks of triangles per thread.
  const vtm::Surface torus = vtm::make_torus(1.0, 0.3, 160, 64);
  const vtm::Features f = vtm::detect_features(torus);
  const vtm::QuadratureCounts counts = vtm::default_quadrature_counts(torus, f, 5000);
  const vtm::Quadrature one = vtm::make_quadrature(torus, f, counts, 5, nullptr, 1);
  REQUIRE(one.surface.size() == counts.surface);
  for (unsigned threads : {2u, 3u}) {
    const vtm::Quadrature q = vtm::make_quadrature(torus, f, counts, 5, nullptr, threads);
    CHECK(q.surface.points == one.surface.points);
    CHECK(q.surface.weights == one.surface.weights);
    CHECK(q.surface.elements == one.surface.elements);
    CHECK(q.crease.points == one.crease.points);
  }
}

TEST_CASE("deterministic for a seed; other seeds differ") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.3, 24, 6);  // has crease loops
  const vtm::Features f = vtm::detect_features(torus);
  REQUIRE(f.num_polylines() > 0);
  const vtm::QuadratureCounts counts = vtm::default_quadrature_counts(torus, f, 100);
  const vtm::Quadrature a = vtm::make_quadrature(torus, f, counts, 11);
  const vtm::Quadrature b = vtm::make_quadrature(torus, f, counts, 11);
  const vtm::Quadrature c = vtm::make_quadrature(torus, f, counts, 12);
  CHECK(a.surface.points == b.surface.points);
  CHECK(a.surface.weights == b.surface.weights);
  CHECK(a.surface.elements == b.surface.elements);
  CHECK(a.crease.points == b.crease.points);
  CHECK(a.crease.elements == b.crease.elements);
  CHECK(a.surface.points != c.surface.points);
  CHECK(a.crease.points != c.crease.points);
  // Closed loops: total length still exact, no corner.
  double length = 0;
  for (size_t e = 0; e < f.num_edges(); ++e) {
    const double* p = &torus.points[3 * f.edges[2 * e]];
    const double* r = &torus.points[3 * f.edges[2 * e + 1]];
    length += std::sqrt((p[0] - r[0]) * (p[0] - r[0]) + (p[1] - r[1]) * (p[1] - r[1]) +
                        (p[2] - r[2]) * (p[2] - r[2]));
  }
  CHECK(sum(a.crease.weights) == doctest::Approx(length).epsilon(1e-12));
  CHECK(a.corners.size() == 0);
}

TEST_CASE("smooth surface: area exact, no crease or corner sample") {
  const vtm::Surface sphere = vtm::make_sphere(2.0, 3);
  vtm::QuadratureCounts counts;
  counts.surface = 25000;
  counts.crease = 100;  // ignored: no crease
  const vtm::Quadrature q = vtm::make_quadrature(sphere, vtm::detect_features(sphere), counts);
  double area = 0;
  for (size_t t = 0; t < sphere.num_triangles(); ++t) area += area_of(sphere, t);
  CHECK(sum(q.surface.weights) == doctest::Approx(area).epsilon(1e-12));
  CHECK(q.crease.size() == 0);
  CHECK(q.corners.size() == 0);
  // Every sample has the same weight.
  CHECK(*std::min_element(q.surface.weights.begin(), q.surface.weights.end()) ==
        *std::max_element(q.surface.weights.begin(), q.surface.weights.end()));
}

TEST_CASE("samples laid out triangle by triangle along a curve, whatever the input's order") {
  // A sphere whose triangles are listed in a shuffled order: the samples of
  // consecutive triangles must still be near each other (the optimiser's
  // walks and sums over them stay in cache), each triangle's samples
  // consecutive, and each triangle still gets floor or ceil of its share.
  vtm::Surface sphere = vtm::make_sphere(1.0, 4);  // 5,120 triangles
  const size_t nt = sphere.num_triangles();
  std::vector<uint32_t> shuffled(sphere.triangles.size());
  uint64_t state = 12345;
  std::vector<size_t> order(nt);
  for (size_t f = 0; f < nt; ++f) order[f] = f;
  for (size_t f = nt; f-- > 1;) {  // Fisher-Yates with a fixed LCG: the same on every platform
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    std::swap(order[f], order[size_t(state >> 33) % (f + 1)]);
  }
  for (size_t f = 0; f < nt; ++f)
    for (size_t k = 0; k < 3; ++k) shuffled[3 * f + k] = sphere.triangles[3 * order[f] + k];
  sphere.triangles = shuffled;
  vtm::QuadratureCounts counts;
  counts.surface = 40000;
  const vtm::Quadrature q = vtm::make_quadrature(sphere, vtm::detect_features(sphere), counts);
  REQUIRE(q.surface.size() == counts.surface);

  // Runs of one triangle each: no triangle appears in two runs.
  std::vector<size_t> run_start;
  std::vector<uint8_t> seen(nt, 0);
  for (size_t i = 0; i < q.surface.size(); ++i) {
    if (i > 0 && q.surface.elements[i] == q.surface.elements[i - 1]) continue;
    const uint32_t f = q.surface.elements[i];
    CHECK(!seen[f]);
    seen[f] = 1;
    run_start.push_back(i);
  }
  // Floor or ceil of each triangle's share of the area.
  double total = 0;
  for (size_t f = 0; f < nt; ++f) total += area_of(sphere, f);
  std::vector<size_t> count(nt, 0);
  for (uint32_t f : q.surface.elements) ++count[f];
  for (size_t f = 0; f < nt; ++f) {
    const double share = double(counts.surface) * area_of(sphere, f) / total;
    CHECK(double(count[f]) >= std::floor(share));
    CHECK(double(count[f]) <= std::ceil(share));
  }
  // From one triangle's first sample to the next one's: about an edge
  // length (0.06 here) along the curve; in the shuffled input order it would
  // be a random chord of the unit sphere, 4/3 on average.
  double jump = 0;
  for (size_t r = 1; r < run_start.size(); ++r) {
    const double* a = &q.surface.points[3 * run_start[r - 1]];
    const double* b = &q.surface.points[3 * run_start[r]];
    jump += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                      (a[2] - b[2]) * (a[2] - b[2]));
  }
  jump /= double(run_start.size() - 1);
  CHECK(jump < 0.15);
}
