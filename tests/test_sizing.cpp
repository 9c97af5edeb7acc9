// The sizing field: fast marching against the exact minimum, the Lipschitz
// bound, mu = lfs on the boundary, and the error-diffusion sampling.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "vtm.h"
#include "vtm/sizing/initial_sampling.h"
#include "vtm/sizing/sizing_field.h"

using namespace vtm;

namespace {

// Boundary samples: the vertices of a surface with an lfs from a function.
template <class F>
BoundarySizes samples_of(const Surface& s, F lfs) {
  BoundarySizes b;
  b.xyz = s.points;
  for (size_t i = 0; i < s.num_vertices(); ++i) b.lfs.push_back(lfs(&s.points[3 * i]));
  return b;
}

template <class Inside>
std::vector<uint8_t> inside_flags(const GridSpec& g, Inside in) {
  std::vector<uint8_t> flags(g.num_nodes());
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        double x[3];
        g.position(i, j, k, x);
        flags[g.index(i, j, k)] = in(x) ? 1 : 0;
      }
  return flags;
}

void bbox(const Surface& s, double lo[3], double hi[3]) {
  for (int k = 0; k < 3; ++k) lo[k] = hi[k] = s.points[k];
  for (size_t i = 0; i < s.num_vertices(); ++i)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], s.points[3 * i + k]);
      hi[k] = std::max(hi[k], s.points[3 * i + k]);
    }
}

struct Case {
  const char* name;
  Surface surface;
  double (*lfs)(const double*);
  bool (*inside)(const double*);
};

double max_relative_error(const SizingGrid& field, const BoundarySizes& b, double K, size_t probes,
                          uint64_t seed) {
  ExactSizing exact(b, K);
  std::mt19937_64 rng(seed);
  const GridSpec& g = field.grid;
  double worst = 0;
  for (size_t t = 0; t < probes; ++t) {
    const int i = int(rng() % uint64_t(g.n[0])), j = int(rng() % uint64_t(g.n[1])),
              k = int(rng() % uint64_t(g.n[2]));
    double x[3];
    g.position(i, j, k, x);
    const double e = exact.eval(x), f = field.mu[g.index(i, j, k)];
    worst = std::max(worst, std::abs(f - e) / e);
  }
  return worst;
}

}  // namespace

TEST_CASE("fast marching matches the exact field within 1% on four shapes") {
  const double lo_box[3] = {-1, -0.7, -0.5}, hi_box[3] = {1, 0.7, 0.5};
  const double lo_slab[3] = {-1, -1, -0.05}, hi_slab[3] = {1, 1, 0.05};
  std::vector<Case> cases = {
      {"sphere", make_sphere(1.0, 4), [](const double*) { return 1.0; },
       [](const double* x) { return x[0] * x[0] + x[1] * x[1] + x[2] * x[2] < 1; }},
      {"torus", make_torus(1.0, 0.4, 96, 48),
       [](const double* x) { return 0.3 + 0.1 * std::sin(3 * std::atan2(x[1], x[0])); },
       [](const double* x) {
         const double q = std::sqrt(x[0] * x[0] + x[1] * x[1]) - 1.0;
         return q * q + x[2] * x[2] < 0.16;
       }},
      {"thin slab", make_box(lo_slab, hi_slab, 24), [](const double*) { return 0.05; },
       [](const double* x) {
         return std::abs(x[0]) < 1 && std::abs(x[1]) < 1 && std::abs(x[2]) < 0.05;
       }},
      {"box with creases", make_box(lo_box, hi_box, 16),
       // Small near the edges, like the lfs of a shape with sharp features.
       [](const double* x) {
         const double a = 1 - std::abs(x[0]), b = 0.7 - std::abs(x[1]), c = 0.5 - std::abs(x[2]);
         const double s[3] = {a, b, c};
         double m1 = 1e9, m2 = 1e9;  // the two smallest distances to the faces
         for (double v : s) {
           if (v < m1) {
             m2 = m1;
             m1 = v;
           } else if (v < m2) {
             m2 = v;
           }
         }
         return 0.02 + 0.5 * m2;
       },
       [](const double* x) {
         return std::abs(x[0]) < 1 && std::abs(x[1]) < 0.7 && std::abs(x[2]) < 0.5;
       }},
  };
  for (const Case& c : cases) {
    for (double K : {0.0, 0.5, 1.0, 2.0}) {
      BoundarySizes b = samples_of(c.surface, c.lfs);
      double lo[3], hi[3];
      bbox(c.surface, lo, hi);
      GridSpec g = make_grid(lo, hi, 40 * 40 * 40, 1u << 22);
      SizingGrid field = sizing_by_fast_marching(g, b, K, inside_flags(g, c.inside));
      // The samples' neighbours found on several threads: the same field.
      CHECK(sizing_by_fast_marching(g, b, K, inside_flags(g, c.inside), nullptr, 3).mu == field.mu);
      const double err = max_relative_error(field, b, K, 4000, 11);
      MESSAGE(std::string(c.name) << " K=" << K << ": max relative error " << err * 100 << "% on "
                                  << g.n[0] << "x" << g.n[1] << "x" << g.n[2] << " nodes");
      CHECK(err <= 0.01);

      // K-Lipschitz between grid neighbours (float storage tolerance).
      double worst_excess = 0;
      for (int k = 0; k + 1 < g.n[2]; ++k)
        for (int j = 0; j + 1 < g.n[1]; ++j)
          for (int i = 0; i + 1 < g.n[0]; ++i) {
            const float m = field.mu[g.index(i, j, k)];
            for (size_t nb : {g.index(i + 1, j, k), g.index(i, j + 1, k), g.index(i, j, k + 1)})
              worst_excess = std::max(worst_excess, std::abs(double(field.mu[nb]) - m) - K * g.h);
          }
      CHECK(worst_excess <= 1e-5 * (1 + K));

      // mu = lfs on the boundary when K >= 1 (these lfs are 1-Lipschitz): the
      // exact field equals lfs at the samples, and the grid's interpolation is
      // within the field's variation over one cell.
      if (K >= 1) {
        ExactSizing exact(b, K);
        double worst_exact = 0, worst_grid = 0;
        for (size_t s = 0; s < b.size(); s += 7) {
          worst_exact = std::max(worst_exact, std::abs(exact.eval(&b.xyz[3 * s]) - b.lfs[s]));
          worst_grid = std::max(worst_grid, std::abs(field.eval(&b.xyz[3 * s]) - b.lfs[s]));
        }
        MESSAGE(std::string(c.name)
                << " K=" << K << ": on the boundary |mu - lfs| <= " << worst_grid << " (grid), "
                << worst_exact << " (exact); cell " << g.h);
        CHECK(worst_exact <= 1e-12);
        CHECK(worst_grid <= K * g.h * std::sqrt(3.0));
      }
    }
  }
}

TEST_CASE("error-diffusion sampling: exactly N points, inside, density 1/mu^3, deterministic") {
  Surface sphere = make_sphere(1.0, 4);
  auto in_sphere = [](const double* x) { return x[0] * x[0] + x[1] * x[1] + x[2] * x[2] < 1; };
  // lfs small on the x > 0 half: the density there must be higher.
  BoundarySizes b = samples_of(sphere, [](const double* x) { return x[0] > 0 ? 0.1 : 0.2; });
  double lo[3], hi[3];
  bbox(sphere, lo, hi);
  GridSpec g = make_grid(lo, hi, 48 * 48 * 48, 1u << 22);
  SizingGrid field = sizing_by_fast_marching(g, b, 0.5, inside_flags(g, in_sphere));
  for (size_t n : {1000, 5000}) {
    std::vector<double> p = initial_sampling(field, n, 7, in_sphere);
    REQUIRE(p.size() == 3 * n);
    for (size_t i = 0; i < n; ++i) CHECK(in_sphere(&p[3 * i]));
    // Counts per octant of the grid (split between node layers, so each
    // node's cell is in one octant) against the octant's share of the mass.
    const int mid[3] = {g.n[0] / 2, g.n[1] / 2, g.n[2] / 2};
    double mass[8] = {0}, total = 0;
    for (int k = 0; k < g.n[2]; ++k)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i) {
          const size_t node = g.index(i, j, k);
          if (!field.inside[node]) continue;
          const double mu = field.mu[node];
          const int o = (i >= mid[0]) + 2 * (j >= mid[1]) + 4 * (k >= mid[2]);
          mass[o] += 1 / (mu * mu * mu);
          total += 1 / (mu * mu * mu);
        }
    size_t count[8] = {0};
    for (size_t t = 0; t < n; ++t) {
      int c[3];
      for (int a = 0; a < 3; ++a) c[a] = int(std::floor((p[3 * t + a] - g.origin[a]) / g.h + 0.5));
      ++count[(c[0] >= mid[0]) + 2 * (c[1] >= mid[1]) + 4 * (c[2] >= mid[2])];
    }
    double worst = 0;
    for (int o = 0; o < 8; ++o) {
      const double expected = n * mass[o] / total;
      worst = std::max(worst, std::abs(double(count[o]) - expected) / std::sqrt(expected));
      CHECK(std::abs(double(count[o]) - expected) <= 3 * std::sqrt(expected));
    }
    MESSAGE("n=" << n << ": worst octant deviation " << worst << " Poisson sigmas");
    // The denser half (x > 0, smaller lfs) holds more points.
    size_t right = 0;
    for (size_t t = 0; t < n; ++t) right += p[3 * t] > 0;
    CHECK(right > n / 2 + n / 10);
    CHECK(initial_sampling(field, n, 7, in_sphere) == p);
    CHECK(initial_sampling(field, n, 8, in_sphere) != p);
  }
}
