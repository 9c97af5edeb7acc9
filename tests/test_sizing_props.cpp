// The sizing field's defining properties on the real pipeline
// (prepare_domain + build_sizing, with the lfs estimated from the poles, as
// `vtm mesh` and `vtm sizing` use it); tests/test_sizing.cpp checks the
// same on hand-made lfs functions.
//   - mu is K-Lipschitz between grid neighbours (up to float storage);
//   - mu <= lfs at the boundary samples, and mu = lfs there when K >= 1
//     (the estimated lfs is a distance to the poles, hence 1-Lipschitz):
//     exactly for the exact evaluation, within the grid's tolerance
//     K h sqrt(3) for the interpolated grid;
//   - the fast marching agrees with the exact evaluation at the inside
//     nodes within 1%.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "vtm.h"
#include "vtm/mesher.h"
#include "vtm/sizing/sizing_field.h"

using namespace vtm;

namespace {

struct Shape {
  std::string name;
  Surface surface;
};

std::vector<Shape> shapes() {
  const double lo[3] = {-1, -0.6, -0.3}, hi[3] = {1, 0.6, 0.3};
  return {
      {"torus", make_torus(1.0, 0.4, 64, 32)},
      {"box", make_box(lo, hi, 6)},  // sharp creases: lfs small near the edges
      {"sphere", make_sphere(1.0, 3)},
  };
}

// The field as `vtm mesh` builds it for a 1000-vertex budget, and its
// boundary samples.
struct Built {
  Domain domain;
  SizingGrid field;
  BoundarySizes b;
};

Built build(const Surface& s, double K) {
  Options options;
  options.gradation = K;
  MeshInfo info;
  Built out;
  out.domain = prepare_domain(s, options, info);
  out.field = build_sizing(out.domain, options, 1000, info);
  out.b.xyz = out.domain.lfs.samples();
  out.b.lfs = out.domain.lfs.sample_lfs();
  return out;
}

}  // namespace

TEST_CASE(
    "sizing field on the real lfs: K-Lipschitz on the grid, mu = lfs on the boundary for K >= 1") {
  for (const Shape& shape : shapes()) {
    for (double K : {0.25, 1.0, 2.0}) {
      const Built built = build(shape.surface, K);
      const SizingGrid& field = built.field;
      const GridSpec& g = field.grid;
      const BoundarySizes& b = built.b;
      REQUIRE(b.size() > 0);
      const double lfs_max = *std::max_element(b.lfs.begin(), b.lfs.end());

      // K-Lipschitz between the 6-neighbours of every node.
      double excess = 0;
      for (int k = 0; k < g.n[2]; ++k)
        for (int j = 0; j < g.n[1]; ++j)
          for (int i = 0; i + 1 < g.n[0]; ++i) {
            const double m = field.mu[g.index(i, j, k)];
            excess = std::max(excess, std::abs(field.mu[g.index(i + 1, j, k)] - m) - K * g.h);
            if (j + 1 < g.n[1])
              excess = std::max(excess, std::abs(field.mu[g.index(i, j + 1, k)] - m) - K * g.h);
            if (k + 1 < g.n[2])
              excess = std::max(excess, std::abs(field.mu[g.index(i, j, k + 1)] - m) - K * g.h);
          }
      // float storage: a few ulps of the largest value.
      const double float_tol = 4e-7 * (lfs_max + K * g.h * (g.n[0] + g.n[1] + g.n[2]));
      MESSAGE(std::string(shape.name)
              << " K=" << K << ": grid " << g.n[0] << "x" << g.n[1] << "x" << g.n[2]
              << ", Lipschitz excess " << excess << " (tolerance " << float_tol << ")");
      CHECK(excess <= float_tol);

      // mu against lfs at the boundary samples.
      ExactSizing exact(b, K);
      double above_exact = 0, above_grid = 0, off_exact = 0, off_grid = 0;
      for (size_t s = 0; s < b.size(); s += 3) {
        const double* p = &b.xyz[3 * s];
        const double e = exact.eval(p), f = field.eval(p);
        above_exact = std::max(above_exact, e - b.lfs[s]);
        above_grid = std::max(above_grid, f - b.lfs[s]);
        off_exact = std::max(off_exact, std::abs(e - b.lfs[s]) / b.lfs[s]);
        off_grid = std::max(off_grid, std::abs(f - b.lfs[s]));
      }
      const double grid_tol = K * g.h * std::sqrt(3.0) + float_tol;
      CHECK(above_exact <= 0);
      CHECK(above_grid <= grid_tol);
      if (K >= 1) {
        MESSAGE(std::string(shape.name)
                << " K=" << K << ": on the boundary max |mu - lfs| = " << off_grid
                << " (grid; tolerance " << grid_tol << "), relative " << off_exact << " (exact)");
        CHECK(off_exact <= 1e-12);
        CHECK(off_grid <= grid_tol);
      }
    }
  }
}

TEST_CASE("sizing field on the real lfs: fast marching within 1% of the exact evaluation") {
  for (const Shape& shape : shapes()) {
    for (double K : {0.25, 1.0, 2.0}) {
      const Built built = build(shape.surface, K);
      const SizingGrid& field = built.field;
      const GridSpec& g = field.grid;
      ExactSizing exact(built.b, K);
      // Fast marching against the exact evaluation at random inside nodes.
      std::mt19937_64 rng(5);
      double worst = 0;
      int probes = 0;
      while (probes < 1500) {
        const size_t node = size_t(rng() % g.num_nodes());
        if (!field.inside[node]) continue;
        ++probes;
        const int i = int(node % size_t(g.n[0])), j = int(node / size_t(g.n[0]) % size_t(g.n[1])),
                  k = int(node / (size_t(g.n[0]) * size_t(g.n[1])));
        double x[3];
        g.position(i, j, k, x);
        const double e = exact.eval(x);
        worst = std::max(worst, std::abs(field.mu[node] - e) / e);
      }
      MESSAGE(std::string(shape.name)
              << " K=" << K << ": fast marching vs exact, max relative error " << worst * 100
              << "% at 1500 inside nodes");
      CHECK(worst <= 0.01);
    }
  }
}
