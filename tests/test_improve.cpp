// Mesh improvement after the extraction (vtm/optimise/improve.h): edge removal on
// hand-made configurations, and flips plus smoothing on a torus mesh.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <tuple>
#include <vector>

#include "test_util.h"
#include "vtm.h"
#include "vtm/domain/aabb_tree.h"
#include "vtm/optimise/improve.h"
#include "vtm/report/quality.h"

namespace {

using vtm::VertexFreedom;

using vtm_test::mesh_volume;

// The radius ratio's minimum and mean, as the quality report gives them.
std::pair<double, double> min_mean(const vtm::TetMesh& m) {
  const vtm::QualityReport r = vtm::quality_report(m);
  return {r.radius_ratio_min, r.radius_ratio_mean};
}

// Boundary triangles as a set of sorted vertex triples.
std::set<std::array<uint32_t, 3>> triangle_set(const std::vector<uint32_t>& tri) {
  std::set<std::array<uint32_t, 3>> s;
  for (size_t i = 0; i < tri.size(); i += 3) {
    std::array<uint32_t, 3> f = {tri[i], tri[i + 1], tri[i + 2]};
    std::sort(f.begin(), f.end());
    s.insert(f);
  }
  return s;
}

void check_valid(const vtm::TetMesh& m) {
  const std::vector<std::string> problems = vtm::check_mesh(m);
  for (const std::string& p : problems) MESSAGE(p);
  CHECK(problems.empty());
}

// k tets around the edge from a = (0, 0, h) to b = (0, 0, -h), the ring
// around it a regular k-gon of side 1 in z = 0: for h near the regular
// height the tets that cone a and b over the ring's triangles are much
// rounder than the k long ones around ab.
vtm::TetMesh tets_around_an_edge(int k, double h) {
  vtm::TetMesh m;
  const double r = 0.5 / std::sin(M_PI / k);
  m.points = {0, 0, h, 0, 0, -h};
  for (int i = 0; i < k; ++i) {
    const double angle = 2 * M_PI * i / k;
    m.points.insert(m.points.end(), {r * std::cos(angle), r * std::sin(angle), 0.0});
  }
  for (uint32_t i = 0; i < uint32_t(k); ++i) {
    uint32_t q[4] = {0, 1, 2 + i, 2 + (i + 1) % uint32_t(k)};
    if (vtm::tet_volume(&m.points[3 * q[0]], &m.points[3 * q[1]], &m.points[3 * q[2]],
                        &m.points[3 * q[3]]) < 0)
      std::swap(q[2], q[3]);
    m.tets.insert(m.tets.end(), q, q + 4);
  }
  m.triangles = vtm::boundary_triangles(m);
  m.tet_refs.assign(size_t(k), 7);
  return m;
}

}  // namespace

TEST_CASE("edge removal: the 3-2 flip and larger rings where they raise quality, and only there") {
  // The 3-2 flip (three thin tets become two round ones), and a ring of
  // four: the square's two triangles coned to a and b (a 4-4 flip).
  // (No structured binding: clang cannot capture one in CAPTURE's lambda.)
  for (const auto& c : {std::tuple<int, double, size_t>{3, 0.8, 2}, {4, 1.0, 4}}) {
    const int k = std::get<0>(c);
    const double h = std::get<1>(c);
    const size_t tets_after = std::get<2>(c);
    CAPTURE(k);
    vtm::TetMesh m = tets_around_an_edge(k, h);
    const auto before = min_mean(m);
    const double v0 = mesh_volume(m);
    const auto boundary = triangle_set(m.triangles);
    const std::vector<VertexFreedom> fixed(m.num_vertices(), VertexFreedom::fixed);
    const vtm::ImproveStats s = vtm::improve_mesh(m, fixed, nullptr);
    CHECK(s.flips == 1);
    CHECK(s.moves == 0);
    REQUIRE(m.num_tets() == tets_after);
    check_valid(m);
    CHECK(std::abs(mesh_volume(m) - v0) < 1e-12);
    CHECK(triangle_set(vtm::boundary_triangles(m)) == boundary);  // the boundary is untouched
    CHECK(m.tet_refs == std::vector<int>(tets_after, 7));         // refs follow the tets
    for (size_t t = 0; t < m.num_tets(); ++t) {  // ab is gone: no tet has both a (0) and b (1)
      const uint32_t* q = &m.tets[4 * t];
      CHECK_FALSE((std::count(q, q + 4, 0u) == 1 && std::count(q, q + 4, 1u) == 1));
    }
    const auto after = min_mean(m);
    CHECK(after.first > before.first);
    CHECK(after.second > before.second);
    CHECK(s.mean_after == doctest::Approx(after.second));
  }
  SUBCASE("a flat bipyramid: two tets would be worse, nothing changes") {
    // With a, b close to the ring's plane, r0 r1 r2 a is flatter than the
    // three tets around ab: the flip would lower the worst tet.
    vtm::TetMesh m = tets_around_an_edge(3, 0.05);
    const vtm::TetMesh before = m;
    const std::vector<VertexFreedom> fixed(m.num_vertices(), VertexFreedom::fixed);
    const vtm::ImproveStats s = vtm::improve_mesh(m, fixed, nullptr);
    CHECK(s.flips == 0);
    CHECK(m.tets == before.tets);
  }
  SUBCASE("an edge on the boundary is never removed") {
    // Three of the four tets: edge ab, with three tets as a flip needs, now
    // lies on the boundary (its ring is open).
    vtm::TetMesh m = tets_around_an_edge(4, 1.0);
    m.tets.resize(12);
    m.tet_refs.resize(3);
    m.triangles = vtm::boundary_triangles(m);
    const vtm::TetMesh before = m;
    const std::vector<VertexFreedom> fixed(m.num_vertices(), VertexFreedom::fixed);
    CHECK(vtm::improve_mesh(m, fixed, nullptr).flips == 0);
    CHECK(m.tets == before.tets);
  }
  SUBCASE("tets of different regions are not merged") {
    vtm::TetMesh m = tets_around_an_edge(3, 0.8);
    m.tet_refs = {1, 1, 2};
    const std::vector<VertexFreedom> fixed(m.num_vertices(), VertexFreedom::fixed);
    CHECK(vtm::improve_mesh(m, fixed, nullptr).flips == 0);
    CHECK(m.num_tets() == 3);
  }
}

TEST_CASE(
    "improvement of a torus mesh: higher mean, no lower minimum, same boundary, surface kept") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 128, 48);
  vtm::Options o;
  o.vertices = 1000;
  o.gradation = 0;
  o.improvement = false;
  const vtm::TetMesh delaunay = vtm::mesh(torus, o);
  const vtm::AabbTree tree(torus);

  // Interior vertices free, boundary vertices on the surface, every 7th
  // boundary vertex fixed (as crease and corner vertices are).
  std::vector<char> on_boundary(delaunay.num_vertices(), 0);
  for (uint32_t v : delaunay.triangles) on_boundary[v] = 1;
  std::vector<VertexFreedom> freedom(delaunay.num_vertices());
  for (size_t v = 0; v < freedom.size(); ++v)
    freedom[v] = !on_boundary[v] ? VertexFreedom::free
                 : v % 7 == 0    ? VertexFreedom::fixed
                                 : VertexFreedom::on_surface;

  vtm::TetMesh m = delaunay;
  const vtm::ImproveStats s = vtm::improve_mesh(m, freedom, &tree);
  check_valid(m);
  const auto before = min_mean(delaunay), after = min_mean(m);
  MESSAGE("radius ratio min / mean: " << before.first << " / " << before.second << " -> "
                                      << after.first << " / " << after.second << "; " << s.flips
                                      << " flips, " << s.moves << " moves");
  CHECK(s.flips > 0);
  CHECK(s.moves > 0);
  CHECK(after.second > before.second + 0.005);
  CHECK(after.first >= before.first);
  CHECK(s.mean_before == doctest::Approx(before.second));
  CHECK(s.mean_after == doctest::Approx(after.second));
  // Same vertices and boundary; the volume barely changes (surface moves).
  CHECK(m.num_vertices() == delaunay.num_vertices());
  CHECK(m.triangles == delaunay.triangles);
  CHECK(triangle_set(vtm::boundary_triangles(m)) == triangle_set(delaunay.triangles));
  CHECK(std::abs(mesh_volume(m) - mesh_volume(delaunay)) < 1e-3 * mesh_volume(delaunay));
  size_t moved_on_surface = 0;
  for (size_t v = 0; v < freedom.size(); ++v) {
    const double* p = &m.points[3 * v];
    const double* q = &delaunay.points[3 * v];
    const bool moved = p[0] != q[0] || p[1] != q[1] || p[2] != q[2];
    if (freedom[v] == VertexFreedom::fixed) CHECK_FALSE(moved);
    if (freedom[v] == VertexFreedom::on_surface && moved) {
      ++moved_on_surface;
      CHECK(tree.distance(p) < 1e-12);  // put back on the input surface
    }
  }
  CHECK(moved_on_surface > 0);

  // Deterministic: the same input gives the same output, bit for bit, on
  // any thread count (the smoothing moves the vertices of one colour at a
  // time, each colour on all threads).
  for (int threads : {1, 2, 3}) {
    CAPTURE(threads);
    vtm::TetMesh again = delaunay;
    vtm::ImproveOptions io;
    io.threads = threads;
    vtm::improve_mesh(again, freedom, &tree, io);
    CHECK(again.tets == m.tets);
    CHECK(again.points == m.points);
  }

  // Through vtm::mesh: on by default, reported, and the same as improving
  // the Delaunay mesh (up to the crease / corner kinds the torus lacks).
  o.improvement = true;
  vtm::MeshInfo info;
  const vtm::TetMesh improved = vtm::mesh(torus, o, &info);
  check_valid(improved);
  CHECK(info.improve_flips > 0);
  CHECK(info.improve_moves > 0);
  CHECK(min_mean(improved).second > before.second + 0.005);
  CHECK(min_mean(improved).first >= before.first);
}

TEST_CASE("improve_mesh: a freedom per vertex is required") {
  vtm::TetMesh m = tets_around_an_edge(3, 0.8);
  CHECK_THROWS_AS(vtm::improve_mesh(m, {}, nullptr), vtm::Error);
}
