// Sharp features (vtm/domain/features.h): crease edges, polylines, corners.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "vtm.h"
#include "mesh_fixtures.h"
#include "vtm/domain/features.h"
#include "vtm/mesher.h"
#include "vtm/domain/surface_check.h"

namespace {

// Checks the polyline arrays against the crease edges: every crease edge is
// on exactly one polyline, consecutive vertices are joined by the named
// edge, open polylines run corner to corner and inner vertices are not
// corners.
void check_polylines(const vtm::Features& f) {
  std::set<uint32_t> corners(f.corners.begin(), f.corners.end());
  std::vector<int> seen(f.num_edges(), 0);
  REQUIRE(f.polyline_offsets.size() == f.num_polylines() + 1);
  REQUIRE(f.polyline_offsets.back() == f.polyline_vertices.size());
  REQUIRE(f.polyline_edges.size() == f.polyline_vertices.size() - f.num_polylines());
  for (size_t p = 0; p < f.num_polylines(); ++p) {
    const size_t vb = f.polyline_offsets[p], ve = f.polyline_offsets[p + 1];
    REQUIRE(ve - vb >= 2);
    REQUIRE(f.polyline_edge_end(p) - f.polyline_edge_begin(p) == ve - vb - 1);
    for (size_t i = f.polyline_edge_begin(p); i < f.polyline_edge_end(p); ++i) {
      const uint32_t e = f.polyline_edges[i];
      REQUIRE(e < f.num_edges());
      ++seen[e];
      const size_t k = vb + (i - f.polyline_edge_begin(p));
      const uint32_t a = f.polyline_vertices[k], b = f.polyline_vertices[k + 1];
      CHECK(std::min(a, b) == f.edges[2 * e]);
      CHECK(std::max(a, b) == f.edges[2 * e + 1]);
    }
    for (size_t k = vb + 1; k + 1 < ve; ++k) CHECK(corners.count(f.polyline_vertices[k]) == 0);
    if (!f.polyline_closed(p)) {
      CHECK(corners.count(f.polyline_vertices[vb]) == 1);
      CHECK(corners.count(f.polyline_vertices[ve - 1]) == 1);
    }
  }
  for (int n : seen) CHECK(n == 1);
}

}  // namespace

TEST_CASE("edge adjacency of a closed surface") {
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  const vtm::Surface cube = vtm::make_box(lo, hi, 1);
  const vtm::EdgeAdjacency adj = vtm::edge_adjacency(cube);
  CHECK(adj.num_edges() == 18);  // 12 cube edges + 6 face diagonals
  CHECK(adj.face_edges.size() == 3 * cube.num_triangles());
  for (size_t e = 0; e < adj.num_edges(); ++e) {
    CHECK(adj.manifold[e] == 1);
    CHECK(adj.edges[2 * e] < adj.edges[2 * e + 1]);
    if (e > 0)
      CHECK(std::make_pair(adj.edges[2 * e - 2], adj.edges[2 * e - 1]) <
            std::make_pair(adj.edges[2 * e], adj.edges[2 * e + 1]));
  }
  // face_edges names the edge between corners k and k+1.
  for (size_t f = 0; f < cube.num_triangles(); ++f)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = cube.triangles[3 * f + k], b = cube.triangles[3 * f + (k + 1) % 3];
      const uint32_t e = adj.face_edges[3 * f + k];
      CHECK(adj.edges[2 * e] == std::min(a, b));
      CHECK(adj.edges[2 * e + 1] == std::max(a, b));
      CHECK((adj.edge_faces[2 * e] == f || adj.edge_faces[2 * e + 1] == f));
    }
}

TEST_CASE("a cube has 12 crease polylines meeting at 8 corners") {
  const double lo[3] = {-1, 0, 2}, hi[3] = {1, 2, 4};
  for (int n : {1, 4}) {
    CAPTURE(n);
    const vtm::Surface cube = vtm::make_box(lo, hi, n);
    const vtm::Features f = vtm::detect_features(cube);
    CHECK(f.num_edges() == size_t(12 * n));
    CHECK(f.num_polylines() == 12);
    CHECK(f.corners.size() == 8);
    check_polylines(f);
    // Corners are the box's corners; every polyline is open, n edges long,
    // and joins two corners that differ in exactly one coordinate.
    for (uint32_t c : f.corners)
      for (int k = 0; k < 3; ++k) {
        const double x = cube.points[3 * c + k];
        CHECK((x == lo[k] || x == hi[k]));
      }
    std::map<uint32_t, int> ends;
    for (size_t p = 0; p < f.num_polylines(); ++p) {
      CHECK_FALSE(f.polyline_closed(p));
      CHECK(f.polyline_edge_end(p) - f.polyline_edge_begin(p) == size_t(n));
      const uint32_t a = f.polyline_vertices[f.polyline_offsets[p]];
      const uint32_t b = f.polyline_vertices[f.polyline_offsets[p + 1] - 1];
      ++ends[a];
      ++ends[b];
      int differ = 0;
      for (int k = 0; k < 3; ++k) differ += cube.points[3 * a + k] != cube.points[3 * b + k];
      CHECK(differ == 1);
    }
    CHECK(ends.size() == 8);
    for (const auto& [v, count] : ends) CHECK(count == 3);
  }
}

TEST_CASE("the feature angle option") {
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  const vtm::Surface cube = vtm::make_box(lo, hi, 2);
  CHECK(vtm::detect_features(cube, 89.0).num_edges() == 24);
  const vtm::Features none = vtm::detect_features(cube, 91.0);
  CHECK(none.num_edges() == 0);
  CHECK(none.num_polylines() == 0);
  CHECK(none.corners.empty());
  CHECK(vtm::detect_features(cube, 0.0).num_edges() == 0);  // 0 turns detection off
  CHECK(vtm::detect_features(cube, -5.0).num_edges() == 0);
}

TEST_CASE("smooth surfaces have no features") {
  const vtm::Features sphere = vtm::detect_features(vtm::make_sphere(1.0, 3));
  CHECK(sphere.num_edges() == 0);
  CHECK(sphere.num_polylines() == 0);
  CHECK(sphere.corners.empty());
  CHECK(vtm::detect_features(vtm::make_torus(1.0, 0.3, 64, 32)).num_edges() == 0);
}

TEST_CASE("closed crease loops without corners") {
  // 6 segments around the tube: 60 degrees between neighbouring rings of
  // faces (creases), 15 degrees around the axis (smooth): 6 closed loops of
  // 24 edges, no corner.
  const vtm::Surface torus = vtm::make_torus(1.0, 0.3, 24, 6);
  const vtm::Features f = vtm::detect_features(torus);
  CHECK(f.num_edges() == 6 * 24);
  CHECK(f.num_polylines() == 6);
  CHECK(f.corners.empty());
  check_polylines(f);
  for (size_t p = 0; p < f.num_polylines(); ++p) {
    CHECK(f.polyline_closed(p));
    CHECK(f.polyline_edge_end(p) - f.polyline_edge_begin(p) == 24);
    // A loop starts at its smallest vertex.
    const uint32_t* v = &f.polyline_vertices[f.polyline_offsets[p]];
    CHECK(*std::min_element(v, v + 24) == v[0]);
  }
  // Deterministic.
  const vtm::Features g = vtm::detect_features(torus);
  CHECK(g.polyline_vertices == f.polyline_vertices);
  CHECK(g.polyline_edges == f.polyline_edges);
}

TEST_CASE("corners are the vertices on one crease edge or on three or more") {
  // A box whose top-face centre is lifted: folds of several angles meet
  // there, so different thresholds give crease graphs of every degree.
  const double lo[3] = {0, 0, 0}, hi[3] = {2, 2, 2};
  for (double lift : {0.1, 0.5, 1.0})
    // (not 45: with lift 1 that is exactly a fold angle, a tie)
    for (double angle : {2.0, 10.0, 20.0, 50.0, 70.0}) {
      CAPTURE(lift);
      CAPTURE(angle);
      vtm::Surface box = vtm::make_box(lo, hi, 2);
      for (uint32_t v = 0; v < box.num_vertices(); ++v)
        if (box.points[3 * v] == 1 && box.points[3 * v + 1] == 1 && box.points[3 * v + 2] == 2)
          box.points[3 * v + 2] += lift;
      const vtm::Features f = vtm::detect_features(box, angle);
      check_polylines(f);
      std::vector<int> degree(box.num_vertices(), 0);
      for (uint32_t v : f.edges) ++degree[v];
      std::vector<uint32_t> expected;
      for (uint32_t v = 0; v < box.num_vertices(); ++v)
        if (degree[v] == 1 || degree[v] >= 3) expected.push_back(v);
      CHECK(f.corners == expected);
      // The box corners stay, except where the top faces are tilted 45
      // degrees (lift 1) and the threshold lies between 45 and 60: then a top
      // corner sees exactly two creases (the vertical edge and the 60-degree
      // fold to the lifted centre) and is no corner by the definition.
      if (!(lift == 1.0 && angle > 45 && angle < 60)) CHECK(f.corners.size() >= 8);
    }
}

TEST_CASE("short isolated creases (scan noise) are dropped, real ones kept") {
  // The cube's creases meet at corners: none is isolated, the filter keeps all.
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  const vtm::Surface cube = vtm::make_box(lo, hi, 2);
  CHECK(vtm::detect_features(cube, 20.0, 0.05).num_edges() == 24);
  CHECK(vtm::detect_features(cube, 20.0, 10.0).num_edges() == 24);
  // The scanned bunny of CGAL's data (when installed: libcgal-demo) has
  // hundreds of one- or two-edge creases at 20 degrees, all isolated and
  // short; fandisk's creases form a network and stay.
  for (const char* name : {"bunny00.off", "fandisk.off"}) {
    const std::string path = std::string("/tmp/models/") + name;
    if (FILE* f = std::fopen(path.c_str(), "rb")) {
      std::fclose(f);
    } else {
      MESSAGE("skipped: " << path << " not found");
      continue;
    }
    const vtm::Surface s = vtm::read_surface(path);
    const size_t raw = vtm::detect_features(s, 20.0, 0.0).num_edges();
    const size_t filtered = vtm::detect_features(s, 20.0).num_edges();
    CAPTURE(name);
    if (std::string(name) == "bunny00.off") {
      CHECK(raw > 200);
      CHECK(filtered == 0);
    } else {
      CHECK(raw == 876);
      CHECK(filtered == raw);
    }
  }
}

namespace {

// The unit cube (25 x 25 squares a face) with its edges bevelled: the
// vertices on the cube's edges pulled 0.01 inwards, so that each edge
// becomes a fold of about 62 degrees between two strips tilted 14 degrees.
vtm::Surface bevelled_box() {
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  vtm::Surface b = vtm::make_box(lo, hi, 25);
  for (size_t v = 0; v < b.num_vertices(); ++v) {
    double* p = &b.points[3 * v];
    int extreme = 0;
    for (int k = 0; k < 3; ++k) extreme += p[k] == 0 || p[k] == 1;
    if (extreme >= 2)
      for (int k = 0; k < 3; ++k) p[k] = p[k] == 0 ? 0.01 : p[k] == 1 ? 0.99 : p[k];
  }
  return b;
}

vtm::FeatureOptions at_scale(const vtm::Surface& s, size_t vertices) {
  vtm::Surface copy = s;
  const vtm::SurfaceReport r = vtm::check_surface(copy);
  vtm::Options o;
  o.vertices = vertices;
  vtm::FeatureOptions f;
  f.scale = vtm::feature_scale(r, o);
  return f;
}

}  // namespace

TEST_CASE("features at the mesh's scale: scan noise is no crease") {
  const vtm::Surface s = vtm_test::jittered_sphere(12345);
  const vtm::Features raw = vtm::detect_features(s, 20.0, 0.0);
  CHECK(raw.num_edges() > 100);
  for (size_t n : {500, 5000, 50000}) {
    CAPTURE(n);
    const vtm::Features f = vtm::detect_features(s, at_scale(s, n));
    CHECK(f.candidate_edges == raw.num_edges());
    CHECK(f.num_edges() == 0);
    CHECK(f.corners.empty());
  }
  // The mesher judges at its own budget's scale.
  vtm::Options o;
  o.vertices = 600;
  o.iterations = 2;
  o.improvement = false;
  vtm::MeshInfo info;
  vtm::mesh(s, o, &info);
  CHECK(info.crease_edges == 0);
  CHECK(info.crease_candidates == raw.num_edges());
  CHECK(info.feature_scale > 0);
}

TEST_CASE("features at the mesh's scale: a coarse icosphere is smooth") {
  for (int levels : {0, 1}) {
    CAPTURE(levels);
    const vtm::Surface s = vtm::make_sphere(1.0, levels);
    CHECK(vtm::detect_features(s, 20.0, 0.0).num_edges() > 0);  // 42 and 23 degrees between faces
    for (size_t n : {200, 5000}) {
      CAPTURE(n);
      CHECK(vtm::detect_features(s, at_scale(s, n)).num_edges() == 0);
    }
  }
}

TEST_CASE("features at the mesh's scale: machined creases stay") {
  // A cube's edges, at any budget.
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  for (int n : {1, 8}) {
    const vtm::Surface cube = vtm::make_box(lo, hi, n);
    for (size_t budget : {100, 5000, 100000}) {
      CAPTURE(n);
      CAPTURE(budget);
      const vtm::Features f = vtm::detect_features(cube, at_scale(cube, budget));
      CHECK(f.num_edges() == size_t(12 * n));
      CHECK(f.corners.size() == 8);
    }
  }
  // A bevelled cube keeps the folds of its edges (the 14-degree strips
  // beside them are no candidates). Known limit: the first fold edge at a
  // corner may be lost, its patch taking in the third face's bevel.
  const vtm::Surface b = bevelled_box();
  const vtm::Features raw = vtm::detect_features(b, 45.0, 0.0);
  REQUIRE(raw.num_edges() >= 12 * 23);
  for (size_t budget : {1000, 5000, 20000}) {
    CAPTURE(budget);
    const vtm::Features f = vtm::detect_features(b, at_scale(b, budget));
    std::set<std::pair<uint32_t, uint32_t>> kept;
    for (size_t i = 0; i < f.num_edges(); ++i) kept.insert({f.edges[2 * i], f.edges[2 * i + 1]});
    size_t missing = 0, missing_inner = 0;
    for (size_t i = 0; i < raw.num_edges(); ++i) {
      if (kept.count({raw.edges[2 * i], raw.edges[2 * i + 1]})) continue;
      ++missing;
      // Away from the corners: both ends more than 0.05 from every corner.
      bool inner = true;
      for (uint32_t v : {raw.edges[2 * i], raw.edges[2 * i + 1]}) {
        const double* p = &b.points[3 * size_t(v)];
        int near = 0;
        for (int k = 0; k < 3; ++k) near += p[k] < 0.05 || p[k] > 0.95;
        if (near == 3) inner = false;
      }
      missing_inner += inner;
    }
    CHECK(missing_inner == 0);
    CHECK(missing <= 24);  // at most the first edge at each end of each of the 12 folds
    check_polylines(f);
  }
}

namespace {

// The unit cube (25 x 25 squares a face) with its edge along x at y = z = 0
// chamfered: the vertices on that edge (but its ends) moved to y = z =
// 0.02, so that the strips next to it form one 45-degree chamfer 0.057
// wide between two creases, at y = 0.04 on the face z = 0 and at z = 0.04
// on the face y = 0.
vtm::Surface chamfered_box() {
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  vtm::Surface b = vtm::make_box(lo, hi, 25);
  for (size_t v = 0; v < b.num_vertices(); ++v) {
    double* p = &b.points[3 * v];
    if (p[1] == 0 && p[2] == 0 && p[0] > 0 && p[0] < 1) p[1] = p[2] = 0.02;
  }
  return b;
}

// The crease edges of f inside the box lo..hi (both ends).
size_t creases_within(const vtm::Surface& s, const vtm::Features& f, const double lo[3],
                      const double hi[3]) {
  size_t count = 0;
  for (uint32_t e = 0; e < f.num_edges(); ++e) {
    bool inside = true;
    for (int end = 0; end < 2; ++end)
      for (int k = 0; k < 3; ++k) {
        const double x = s.points[3 * size_t(f.edges[2 * e + uint32_t(end)]) + size_t(k)];
        inside = inside && x >= lo[k] && x <= hi[k];
      }
    count += inside;
  }
  return count;
}

}  // namespace

TEST_CASE("features at the mesh's scale: creases closer than the tets can follow are dropped") {
  const vtm::Surface b = chamfered_box();
  // The chamfer's two creases, away from the cube's corners; and the
  // opposite edge (y = z = 1) of the cube, a plain crease.
  const double chamfer_lo[3] = {0.1, -0.01, -0.01}, chamfer_hi[3] = {0.9, 0.05, 0.05};
  const double edge_lo[3] = {0.1, 0.99, 0.99}, edge_hi[3] = {0.9, 1.01, 1.01};
  const vtm::Features raw = vtm::detect_features(b, 20.0, 0.0);
  REQUIRE(creases_within(b, raw, chamfer_lo, chamfer_hi) == 2 * 19);
  REQUIRE(creases_within(b, raw, edge_lo, edge_hi) == 19);
  // 20000 vertices: edges of 0.04, the chamfer is 1.4 edges wide: kept.
  const vtm::Features fine = vtm::detect_features(b, at_scale(b, 20000));
  CHECK(fine.crowded_dropped == 0);
  CHECK(creases_within(b, fine, chamfer_lo, chamfer_hi) == 2 * 19);
  // 100 vertices: edges of 0.24, the chamfer is a quarter of one: its two
  // creases are one fold at that scale, and one of them stays for it; the
  // cube's edges stay.
  const vtm::Features coarse = vtm::detect_features(b, at_scale(b, 100));
  CHECK(coarse.crowded_dropped >= 19);
  CHECK(creases_within(b, coarse, chamfer_lo, chamfer_hi) == 19);
  const double side_lo[3] = {0.1, 0.03, -0.01}, side_hi[3] = {0.9, 0.05, 0.01};
  const size_t on_face_z0 = creases_within(b, coarse, side_lo, side_hi);
  CHECK((on_face_z0 == 0 || on_face_z0 == 19));
  CHECK(creases_within(b, coarse, edge_lo, edge_hi) == 19);
  // Both creases stay below the scale at which the 0.057 between them is
  // kCrowdedDistance edges.
  const double keep = 0.04 * std::sqrt(2.0) / vtm::features_detail::kCrowdedDistance;
  CHECK(coarse.crowded_keep_scale == doctest::Approx(keep).epsilon(0.05));
  vtm::FeatureOptions finer;
  finer.scale = 0.95 * coarse.crowded_keep_scale;
  CHECK(creases_within(b, vtm::detect_features(b, finer), chamfer_lo, chamfer_hi) == 2 * 19);
}
