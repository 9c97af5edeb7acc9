// The quality floor and the guarantees of issue "every closed surface
// meshes well": peeling, flips, edge collapses and worst-tet smoothing on
// hand-made meshes
// (vtm/optimise/worst_tets.h), and the mesher on small synthetic surfaces that used
// to fail (a thin plate, separate boxes, a noisy sphere).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "mesh_fixtures.h"
#include "test_util.h"
#include "vtm.h"
#include "vtm/domain/aabb_tree.h"
#include "vtm/report/quality.h"
#include "vtm/optimise/worst_tets.h"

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

// The bad tets (radius ratio < 0.25 or dihedral < 12 degrees) of m.
size_t bad_tets(const vtm::TetMesh& m) {
  size_t bad = 0;
  const double* P = m.points.data();
  for (size_t t = 0; t < m.num_tets(); ++t) {
    const uint32_t* q = &m.tets[4 * t];
    const vtm::TetShape s = vtm::tet_shape(P + 3 * q[0], P + 3 * q[1], P + 3 * q[2], P + 3 * q[3]);
    bad += s.radius_ratio < 0.25 || s.min_dihedral < 12;
  }
  return bad;
}

using vtm_test::mesh_volume;

TEST_CASE("flips round the bad tets of vertices that cannot move") {
  // The Delaunay tets of random points are full of slivers; with every
  // vertex fixed, in one pass (the later ones release fixed vertices),
  // only peeling and the 2-3 and 3-2 flips can act, and flips keep the
  // vertices and the volume.
  vtm::TetMesh m = vtm_test::delaunay_mesh(400, 7, true);
  const double volume_before = mesh_volume(m);
  const size_t bad_before = bad_tets(m);
  std::vector<VertexFreedom> freedom(m.num_vertices(), VertexFreedom::fixed);
  vtm::WorstTetOptions one_pass;
  one_pass.passes = 1;
  const vtm::WorstTetStats s = vtm::repair_worst_tets(m, freedom, nullptr, one_pass);
  CHECK(s.bad_before == bad_before);
  CHECK(s.flips > 10);
  CHECK(s.moves == 0);
  CHECK(s.collapses == 0);
  // Two materials: the repair lists the boundary triangles only; with the
  // interfaces (region_triangles) the mesh and each material are valid.
  vtm::TetMesh regions = m;
  regions.triangles = vtm::region_triangles(m, &regions.triangle_refs);
  CHECK(vtm::check_mesh(regions) == std::vector<std::string>{});
  CHECK(m.tet_refs.size() == m.num_tets());
  // Each peel removes one bad tet; the flips removed more.
  CHECK(s.bad_after + s.peeled + s.flips / 2 <= bad_before);
  CHECK(s.bad_after == bad_tets(m));
  CHECK(m.num_vertices() == 400 - s.dropped_vertices);
  // Peeling takes off flat tets: a little volume, never much.
  CHECK(mesh_volume(m) <= volume_before);
  CHECK(mesh_volume(m) > 0.95 * volume_before);
}

TEST_CASE("a short edge the smoothing cannot lengthen is collapsed") {
  // Random points and one more at 1/1000 of the box from an interior one:
  // its tets are bad through their short edge. No vertex can move (on the
  // surface, but no surface to project on), so only a collapse removes it.
  vtm::TetMesh m = vtm_test::delaunay_mesh(300, 3, false);
  // The point nearest the box's centre, and a twin next to it.
  const double centre[3] = {0.3, -1.7, 1e3};
  size_t near = 0;
  double best = INFINITY;
  for (size_t v = 0; v < m.num_vertices(); ++v) {
    double d = 0;
    for (int k = 0; k < 3; ++k) d += std::pow(m.points[3 * v + size_t(k)] - centre[k], 2);
    if (d < best) best = d, near = v;
  }
  std::vector<double> points = m.points;
  points.insert(points.end(), {points[3 * near] + 2e-3, points[3 * near + 1] + 1e-3,
                               points[3 * near + 2] + 0.5e-3});
  vtm_delaunay::Delaunay d;
  d.build(points.data(), points.size() / 3);
  m.points = points;
  m.tets = d.finite_tets();
  m.triangles = vtm::boundary_triangles(m);
  REQUIRE(vtm::check_mesh(m).empty());
  const size_t vertices_before = m.num_vertices();
  const double volume_before = mesh_volume(m);
  std::vector<VertexFreedom> freedom(m.num_vertices(), VertexFreedom::on_surface);
  const vtm::WorstTetStats s = vtm::repair_worst_tets(m, freedom, nullptr);
  CHECK(s.collapses >= 1);
  CHECK(s.moves == 0);
  CHECK(s.dropped_vertices >= s.collapses);
  CHECK(m.num_vertices() == vertices_before - s.dropped_vertices);
  CHECK(freedom.size() == m.num_vertices());
  CHECK(vtm::check_mesh(m).empty());
  // The twin and its neighbour are one vertex now: no edge that short.
  double shortest = INFINITY;
  for (size_t t = 0; t < m.num_tets(); ++t)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        const double* a = &m.points[3 * size_t(m.tets[4 * t + size_t(i)])];
        const double* b = &m.points[3 * size_t(m.tets[4 * t + size_t(j)])];
        shortest =
            std::min(shortest, std::sqrt(std::pow(a[0] - b[0], 2) + std::pow(a[1] - b[1], 2) +
                                         std::pow(a[2] - b[2], 2)));
      }
  CHECK(shortest > 1e-2);
  CHECK(s.bad_after < s.bad_before);
  CHECK(std::fabs(mesh_volume(m) - volume_before) < 0.05 * volume_before);
}

TEST_CASE("a thin plate: no slivers, and a warning with the budget that would resolve it") {
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 0.02};
  const Meshed m = run(vtm::make_box(lo, hi, 10), 1500, 1.0);
  CHECK(m.report.problems.empty());
  CHECK(m.report.slivers == 0);
  CHECK(m.report.dihedral_min >= 12.0);
  REQUIRE(!m.info.warnings.empty());
  CHECK(m.info.warnings[0].find("vertices would resolve them") != std::string::npos);
  // (The budget is not kept here, a known limit: in a plate thinner than
  // the tets the refinement stages find too few sites inside, and vertices
  // are dropped again after every refill and every try.)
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
