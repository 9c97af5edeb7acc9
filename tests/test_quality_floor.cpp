// The quality floor and the guarantees of issue "every closed surface
// meshes well": peeling and worst-tet smoothing on hand-made meshes
// (vtm/worst_tets.h), and the mesher on small synthetic surfaces that used
// to fail (a thin plate, separate boxes, a noisy sphere).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "mesh_fixtures.h"
#include "vtm.h"
#include "vtm/aabb_tree.h"
#include "vtm/quality.h"
#include "vtm/worst_tets.h"

namespace {

using vtm::VertexFreedom;

// A regular-ish tet with a flat cap glued on its face (1, 2, 3): the cap's
// apex 4 sits 0.01 above that face's centroid, so the cap is a sliver with
// three boundary faces.
vtm::TetMesh capped_tet() {
  vtm::TetMesh m;
  m.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  const double c[3] = {1.0 / 3, 1.0 / 3, 1.0 / 3};
  const double n = 0.01 / std::sqrt(3.0);  // along the face normal (1, 1, 1) / sqrt 3
  m.points.insert(m.points.end(), {c[0] + n, c[1] + n, c[2] + n});
  m.tets = {0, 1, 2, 3};
  uint32_t cap[4] = {1, 2, 3, 4};
  const double* P = m.points.data();
  if (vtm::tet_volume(P + 3 * cap[0], P + 3 * cap[1], P + 3 * cap[2], P + 3 * cap[3]) < 0)
    std::swap(cap[0], cap[1]);
  m.tets.insert(m.tets.end(), cap, cap + 4);
  m.triangles = vtm::boundary_triangles(m);
  return m;
}

// The mesh's quality report against the input, with the run's figures.
struct Meshed {
  vtm::TetMesh mesh;
  vtm::MeshInfo info;
  vtm::QualityReport report;
};

Meshed run(const vtm::Surface& s, size_t n, double k) {
  vtm::Options o;
  o.vertices = n;
  o.gradation = k;
  Meshed out;
  out.mesh = vtm::mesh(s, o, &out.info);
  out.report = vtm::quality_report(out.mesh, &s);
  return out;
}

}  // namespace

TEST_CASE("a boundary sliver with three boundary faces is peeled, its apex dropped") {
  vtm::TetMesh m = capped_tet();
  REQUIRE(vtm::check_mesh(m).empty());
  REQUIRE(vtm::quality_report(m).slivers == 1);
  std::vector<VertexFreedom> freedom(m.num_vertices(), VertexFreedom::fixed);
  const vtm::WorstTetStats s = vtm::repair_worst_tets(m, freedom, nullptr);
  CHECK(s.bad_before == 1);
  CHECK(s.peeled == 1);
  CHECK(s.dropped_vertices == 1);
  CHECK(s.bad_after == 0);
  CHECK(m.num_tets() == 1);
  CHECK(m.num_vertices() == 4);
  CHECK(freedom.size() == 4);
  CHECK(m.triangles.size() == 12);
  CHECK(vtm::check_mesh(m).empty());
}

TEST_CASE("a mesh without bad tets is left as it is") {
  vtm::TetMesh m = capped_tet();
  m.tets.resize(4);
  m.points.resize(12);
  m.triangles = vtm::boundary_triangles(m);
  const vtm::TetMesh before = m;
  std::vector<VertexFreedom> freedom(m.num_vertices(), VertexFreedom::free);
  const vtm::WorstTetStats s = vtm::repair_worst_tets(m, freedom, nullptr);
  CHECK(s.bad_before == 0);
  CHECK(m.points == before.points);
  CHECK(m.tets == before.tets);
  CHECK(m.triangles == before.triangles);
}

TEST_CASE("worst-tet smoothing lifts an interior sliver vertex") {
  // Four tets around an interior vertex 4 that lies almost on the face
  // (0, 1, 2) of the tet (0, 1, 2, 3): the tet (0, 1, 2, 4) is a sliver;
  // moving 4 towards 3 rounds it.
  vtm::TetMesh m;
  m.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0.3, 0.3, 1, 0.3, 0.3, 0.02};
  const uint32_t t[4][4] = {{0, 1, 2, 4}, {0, 1, 4, 3}, {1, 2, 4, 3}, {2, 0, 4, 3}};
  for (const auto& q : t) {
    uint32_t v[4] = {q[0], q[1], q[2], q[3]};
    const double* P = m.points.data();
    if (vtm::tet_volume(P + 3 * v[0], P + 3 * v[1], P + 3 * v[2], P + 3 * v[3]) < 0)
      std::swap(v[0], v[1]);
    m.tets.insert(m.tets.end(), v, v + 4);
  }
  m.triangles = vtm::boundary_triangles(m);
  REQUIRE(vtm::check_mesh(m).empty());
  const double before = vtm::quality_report(m).radius_ratio_min;
  REQUIRE(before < 0.25);
  std::vector<VertexFreedom> freedom(5, VertexFreedom::fixed);
  freedom[4] = VertexFreedom::free;
  const vtm::WorstTetStats s = vtm::repair_worst_tets(m, freedom, nullptr);
  CHECK(s.moves > 0);
  CHECK(s.peeled == 0);
  CHECK(vtm::check_mesh(m).empty());
  CHECK(vtm::quality_report(m).radius_ratio_min > before + 0.1);
}

TEST_CASE("a thin plate: no slivers, and a warning with the budget that would resolve it") {
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 0.02};
  const Meshed m = run(vtm::make_box(lo, hi, 10), 1500, 1.0);
  CHECK(m.report.problems.empty());
  CHECK(m.report.slivers == 0);
  CHECK(m.report.dihedral_min >= 12.0);
  REQUIRE(!m.info.warnings.empty());
  CHECK(m.info.warnings[0].find("vertices would resolve them") != std::string::npos);
  // (The budget is not kept here: vertices in a plate thinner than the
  // tets are dropped again after every refill.)
}

TEST_CASE("separate boxes: every one meshed, the budget kept") {
  std::vector<vtm::Surface> parts;
  for (int i = 0; i < 15; ++i) {
    const double lo[3] = {3.0 * (i % 5), 3.0 * (i / 5), 0},
                 hi[3] = {lo[0] + 1 + 0.1 * i, lo[1] + 1, 1};
    parts.push_back(vtm::make_box(lo, hi, 4));
  }
  const vtm::Surface s = vtm::merge_surfaces(parts);
  const Meshed m = run(s, 1500, 1.0);
  CHECK(m.report.problems.empty());
  CHECK(vtm::connected_pieces(m.mesh) == 15);
  CHECK(std::fabs(double(m.report.vertices) - 1500) <= 15);
  CHECK(m.report.slivers == 0);
  double volume = 0;
  for (int i = 0; i < 15; ++i) volume += 1 + 0.1 * i;
  CHECK(std::fabs(m.report.volume - volume) < 0.02 * volume);
  CHECK(m.info.warnings.empty());
}

TEST_CASE("a noisy sphere meshes with no creases and no bad tets") {
  const vtm::Surface s = vtm_test::jittered_sphere(777);
  const Meshed m = run(s, 2000, 1.0);
  CHECK(m.info.crease_edges == 0);
  CHECK(m.info.crease_candidates > 100);
  CHECK(m.report.slivers == 0);
  CHECK(m.report.dihedral_min >= 12.0);
  CHECK(m.report.radius_ratio_mean > 0.85);
  CHECK(m.info.warnings.empty());
}
