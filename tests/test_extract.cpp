// The extraction (vtm/optimise/extract.h) on raw Delaunay tetrahedralizations
// of random points, not of optimised ones: the keep rule then leaves many
// edges and vertices where kept tets meet badly, and the manifold repair
// has to mend them, often one fault making the next.
#include <doctest/doctest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "delaunay/delaunay.h"
#include "vtm.h"
#include "vtm/domain/aabb_tree.h"
#include "vtm/optimise/extract.h"
#include "vtm/util/random.h"

namespace {

// n random points in the box of a torus (R = 1, tube radius r), and a
// little around it.
std::vector<double> points_around_torus(double r, size_t n, uint64_t seed) {
  vtm::SplitMix64 rng(seed);
  std::vector<double> p(3 * n);
  for (size_t i = 0; i < n; ++i) {
    p[3 * i] = 2.8 * rng.uniform() - 1.4;
    p[3 * i + 1] = 2.8 * rng.uniform() - 1.4;
    p[3 * i + 2] = (2 * r + 0.2) * rng.uniform() - (r + 0.1);
  }
  return p;
}

}  // namespace

TEST_CASE("extract_mesh: a closed manifold boundary from the raw Delaunay of random points") {
  // A thin torus under few points, with the paper's keep distance; and a
  // thicker one under more, with a keep distance five times looser, which
  // keeps many tets outside it: the kept set is riddled with faults, and
  // their repair runs past its budget into the phase that only drops tets.
  struct Case {
    double r;
    size_t points;
    double threshold;
    size_t least_flips;  // over the four seeds (measured: 50 and 437,765)
  };
  for (const Case& c : {Case{0.08, 300, vtm::kKeepDistance, 10}, Case{0.3, 3000, 2.0, 10000}}) {
    CAPTURE(c.r);
    const vtm::Surface torus = vtm::make_torus(1, c.r, 48, 16);
    const vtm::AabbTree tree(torus);
    size_t flips = 0;
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      CAPTURE(seed);
      const std::vector<double> points = points_around_torus(c.r, c.points, seed);
      vtm_delaunay::Delaunay dt;
      dt.build(points.data(), points.size() / 3);
      vtm::ExtractStats stats;
      const vtm::TetMesh mesh = vtm::extract_mesh(dt, points, tree, c.threshold, &stats);
      const std::vector<std::string> problems = vtm::check_mesh(mesh);
      CHECK_MESSAGE(problems.empty(), (problems.empty() ? std::string() : problems[0]));
      CHECK(mesh.num_tets() > 100);
      flips += stats.manifold_added + stats.manifold_removed;
    }
    // Only a test of the repair if it had work to do.
    CHECK(flips > c.least_flips);
  }
}

TEST_CASE("extract_mesh: the same mesh for the same points, on any thread count") {
  const vtm::Surface torus = vtm::make_torus(1, 0.3, 48, 16);
  const vtm::AabbTree tree(torus);
  const std::vector<double> points = points_around_torus(0.3, 3000, 7);
  vtm_delaunay::Delaunay dt;
  dt.build(points.data(), points.size() / 3);
  const vtm::TetMesh one =
      vtm::extract_mesh(dt, points, tree, vtm::kKeepDistance, nullptr, nullptr, 1);
  const vtm::TetMesh two =
      vtm::extract_mesh(dt, points, tree, vtm::kKeepDistance, nullptr, nullptr, 3);
  CHECK(one.tets == two.tets);
  CHECK(one.triangles == two.triangles);
  CHECK(one.points == two.points);
}
