// vtm::mesh on several materials (issue 16) on small generated cases: each
// material a valid sub-mesh of its region's volume, the interfaces
// conforming (every interface triangle a face of one tet of each of its two
// materials), refs as vtm.h documents them, junctions fitted as creases,
// voids removed; bad inputs refused naming both surfaces; one material the
// single surface's mesh bit for bit; the same mesh on any thread count.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "material_fixtures.h"
#include "vtm.h"
#include "vtm/domain/materials.h"
#include "vtm/report/quality.h"

namespace {

constexpr size_t kVertices = 1500;

vtm::Options options(size_t n = kVertices) {
  vtm::Options o;
  o.vertices = n;
  return o;
}

// The tets of one label as a mesh of their own (vertices renumbered).
vtm::TetMesh sub_mesh(const vtm::TetMesh& m, int label) {
  vtm::TetMesh sub;
  std::vector<uint32_t> renumber(m.num_vertices(), UINT32_MAX);
  for (size_t t = 0; t < m.num_tets(); ++t) {
    if (m.tet_refs[t] != label) continue;
    for (int k = 0; k < 4; ++k) {
      uint32_t& v = renumber[m.tets[4 * t + size_t(k)]];
      if (v == UINT32_MAX) {
        v = uint32_t(sub.num_vertices());
        const double* p = &m.points[3 * size_t(m.tets[4 * t + size_t(k)])];
        sub.points.insert(sub.points.end(), p, p + 3);
      }
      sub.tets.push_back(v);
    }
  }
  return sub;
}

double label_volume(const vtm::TetMesh& m, int label) {
  double v = 0;
  for (size_t t = 0; t < m.num_tets(); ++t)
    if (m.tet_refs[t] == label) {
      const uint32_t* q = &m.tets[4 * t];
      v += vtm::tet_volume(&m.points[3 * size_t(q[0])], &m.points[3 * size_t(q[1])],
                           &m.points[3 * size_t(q[2])], &m.points[3 * size_t(q[3])]);
    }
  return v;
}

// Every interface triangle (ref a|b) is a face of exactly one tet of a and
// one of b, and every facet between two labels is listed with that ref.
void check_conforming(const vtm::TetMesh& m) {
  std::map<std::array<uint32_t, 3>, std::vector<int>> facet_labels;
  for (size_t t = 0; t < m.num_tets(); ++t)
    for (int k = 0; k < 4; ++k) {
      std::array<uint32_t, 3> f;
      for (int j = 0, i = 0; j < 4; ++j)
        if (j != k) f[size_t(i++)] = m.tets[4 * t + size_t(j)];
      std::sort(f.begin(), f.end());
      facet_labels[f].push_back(m.tet_refs[t]);
    }
  size_t listed_interfaces = 0;
  REQUIRE(m.triangle_refs.size() == m.triangles.size() / 3);
  for (size_t f = 0; f < m.triangles.size() / 3; ++f) {
    std::array<uint32_t, 3> key{m.triangles[3 * f], m.triangles[3 * f + 1], m.triangles[3 * f + 2]};
    std::sort(key.begin(), key.end());
    const std::vector<int>& labels = facet_labels[key];
    int a = 0, b = 0;
    vtm::ref_labels(m.triangle_refs[f], a, b);
    if (b == 0) {
      REQUIRE(labels.size() == 1);
      CHECK(labels[0] == a);
    } else {
      ++listed_interfaces;
      REQUIRE(labels.size() == 2);
      CHECK(std::min(labels[0], labels[1]) == a);
      CHECK(std::max(labels[0], labels[1]) == b);
    }
  }
  size_t interfaces = 0;
  for (const auto& [f, labels] : facet_labels)
    interfaces += labels.size() == 2 && labels[0] != labels[1];
  CHECK(interfaces == listed_interfaces);
}

// The guarantees of every material mesh: valid as a whole and per
// material, conforming, each material's volume within 2% of its region's.
void check_materials(const vtm::TetMesh& m, const vtm::MeshInfo& info,
                     const std::vector<double>& volumes) {
  const std::vector<std::string> problems = vtm::check_mesh(m);
  CHECK_MESSAGE(problems.empty(), (problems.empty() ? "" : problems[0]));
  REQUIRE(m.tet_refs.size() == m.num_tets());
  REQUIRE(info.materials.size() == volumes.size());
  for (size_t i = 0; i < volumes.size(); ++i) {
    const int label = int(i + 1);
    CAPTURE(label);
    const std::vector<std::string> p = vtm::check_mesh(sub_mesh(m, label));
    CHECK_MESSAGE(p.empty(), (p.empty() ? "" : p[0]));
    CHECK(info.materials[i].input_volume == doctest::Approx(volumes[i]).epsilon(1e-9));
    CHECK(label_volume(m, label) == doctest::Approx(volumes[i]).epsilon(0.02));
  }
  check_conforming(m);
  const vtm::QualityReport q = vtm::quality_report(m);
  CHECK(q.radius_ratio_min >= 0.25);
}

double enclosed_volume(vtm::Surface s) { return vtm::check_surface(s).volume; }

}  // namespace

TEST_CASE("two boxes sharing a face: two materials, a flat conforming interface") {
  const std::vector<vtm::Surface> in = fixtures::two_boxes();
  vtm::MeshInfo info;
  const vtm::TetMesh m = vtm::mesh(in, options(), &info);
  check_materials(m, info, {1.0, 1.0});
  std::set<int> refs(m.triangle_refs.begin(), m.triangle_refs.end());
  CHECK(refs == std::set<int>{1, 2, vtm::interface_ref(1, 2)});
  // The interface is the plane x = 1, fitted: its triangles' vertices on it.
  for (size_t f = 0; f < m.triangles.size() / 3; ++f)
    if (m.triangle_refs[f] == vtm::interface_ref(1, 2))
      for (int k = 0; k < 3; ++k)
        CHECK(m.points[3 * size_t(m.triangles[3 * f + size_t(k)])] == doctest::Approx(1.0));
  CHECK(info.crease_edges > 0);  // the box edges, and the interface's rim
}

TEST_CASE("nested spheres: four materials, each the region between two spheres") {
  const std::vector<vtm::Surface> in = fixtures::nested_spheres(3);
  std::vector<double> enclosed, regions;
  for (const vtm::Surface& s : in) enclosed.push_back(enclosed_volume(s));
  for (size_t i = 0; i < in.size(); ++i)
    regions.push_back(enclosed[i] - (i + 1 < in.size() ? enclosed[i + 1] : 0.0));
  vtm::MeshInfo info;
  const vtm::TetMesh m = vtm::mesh(in, options(2500), &info);
  check_materials(m, info, regions);
  CHECK(info.crease_edges == 0);  // smooth interfaces, no junction
}

TEST_CASE("three blocks meeting along a line: the junction is a crease, its ends corners") {
  const std::vector<vtm::Surface> in = fixtures::three_blocks();
  vtm::MeshInfo info;
  const vtm::TetMesh m = vtm::mesh(in, options(), &info);
  check_materials(m, info, {1.0, 1.0, 2.0});
  // The junction line x = y = 1 is an edge path of the mesh: some mesh
  // vertices lie on it, at both ends (the corners) among them.
  bool bottom = false, top = false;
  size_t on_line = 0;
  for (size_t v = 0; v < m.num_vertices(); ++v) {
    const double* p = &m.points[3 * v];
    if (p[0] != doctest::Approx(1.0) || p[1] != doctest::Approx(1.0)) continue;
    ++on_line;
    bottom |= p[2] == doctest::Approx(0.0);
    top |= p[2] == doctest::Approx(1.0);
  }
  CHECK(on_line >= 4);
  CHECK(bottom);
  CHECK(top);
}

TEST_CASE("a void removes its region") {
  const std::vector<vtm::Surface> materials{vtm::make_sphere(1.0, 3)};
  const std::vector<vtm::Surface> voids{vtm::make_sphere(0.5, 3)};
  // With the void, this is one material: the shell.
  vtm::MeshInfo info;
  const vtm::TetMesh m = vtm::mesh(materials, voids, options(), &info);
  const double shell = enclosed_volume(materials[0]) - enclosed_volume(voids[0]);
  check_materials(m, info, {shell});
  for (size_t t = 0; t < m.num_tets(); ++t) {
    const uint32_t* q = &m.tets[4 * t];
    double c[3] = {0, 0, 0};
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 3; ++j) c[j] += m.points[3 * size_t(q[k]) + size_t(j)] / 4;
    CHECK(c[0] * c[0] + c[1] * c[1] + c[2] * c[2] > 0.4 * 0.4);
  }
}

TEST_CASE("an island in a void, materials listed inner first, a surface given twice") {
  // Material 2 inside a void inside material 1: two pieces, the void empty.
  {
    const std::vector<vtm::Surface> materials{vtm::make_sphere(1.0, 3), vtm::make_sphere(0.4, 3)};
    const std::vector<vtm::Surface> voids{vtm::make_sphere(0.7, 3)};
    vtm::MeshInfo info;
    const vtm::TetMesh m = vtm::mesh(materials, voids, options(), &info);
    const double v1 = enclosed_volume(materials[0]) - enclosed_volume(voids[0]);
    check_materials(m, info, {v1, enclosed_volume(materials[1])});
    CHECK(vtm::connected_pieces(m) == 2);
  }
  // The inner surface first: label 1 is the inner ball, label 2 the shell.
  {
    const std::vector<vtm::Surface> in{vtm::make_sphere(0.5, 3), vtm::make_sphere(1.0, 3)};
    vtm::MeshInfo info;
    const vtm::TetMesh m = vtm::mesh(in, options(), &info);
    const double inner = enclosed_volume(in[0]);
    check_materials(m, info, {inner, enclosed_volume(in[1]) - inner});
  }
  // The same surface twice leaves the second material nothing: refused;
  // the same surface as a material and a void leaves no material.
  CHECK_THROWS_WITH_AS(
      vtm::mesh({vtm::make_sphere(1.0, 2), vtm::make_sphere(1.0, 2)}, options(300)),
      doctest::Contains("material 2 has no region of its own"), vtm::Error);
  CHECK_THROWS_WITH_AS(
      vtm::mesh({vtm::make_sphere(1.0, 2)}, {vtm::make_sphere(1.0, 2)}, options(300)),
      doctest::Contains("no material is left"), vtm::Error);
}

TEST_CASE("one material is the single surface's mesh, bit for bit, labelled 1") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 48, 24);
  vtm::Options o = options(800);
  const vtm::TetMesh single = vtm::mesh(torus, o);
  vtm::MeshInfo info;
  const vtm::TetMesh listed = vtm::mesh(std::vector<vtm::Surface>{torus}, o, &info);
  CHECK(listed.points == single.points);
  CHECK(listed.tets == single.tets);
  CHECK(listed.triangles == single.triangles);
  CHECK(listed.tet_refs == std::vector<int>(single.num_tets(), 1));
  CHECK(listed.triangle_refs == std::vector<int>(single.triangles.size() / 3, 1));
  REQUIRE(info.materials.size() == 1);
  CHECK(info.materials[0].input_volume == doctest::Approx(enclosed_volume(torus)));
}

TEST_CASE("materials: the same mesh on 1, 2 and 3 threads") {
  const std::vector<vtm::Surface> in = fixtures::two_boxes(3);
  vtm::Options o = options(600);
  o.threads = 1;
  const vtm::TetMesh one = vtm::mesh(in, o);
  for (int threads : {2, 3}) {
    o.threads = threads;
    const vtm::TetMesh other = vtm::mesh(in, o);
    CAPTURE(threads);
    CHECK(other.points == one.points);
    CHECK(other.tets == one.tets);
    CHECK(other.tet_refs == one.tet_refs);
    CHECK(other.triangle_refs == one.triangle_refs);
  }
}

TEST_CASE("materials that cross, overlap or touch along different triangulations are refused") {
  auto refused = [](const std::vector<vtm::Surface>& in, const char* needle) {
    try {
      vtm::mesh(in, options(300));
      FAIL("accepted");
    } catch (const vtm::Error& e) {
      CHECK(e.code() == vtm::Error::Code::BadInput);
      const std::string what = e.what();
      CAPTURE(what);
      CHECK(what.find(needle) != std::string::npos);
      CHECK(what.find("triangle") != std::string::npos);
    }
  };
  // Two spheres crossing.
  vtm::Surface b = vtm::make_sphere(1.0, 2);
  for (size_t v = 0; v < b.num_vertices(); ++v) b.points[3 * v] += 1.0;
  refused({vtm::make_sphere(1.0, 2), b}, "material 1 and material 2 cross");
  // Boxes overlapping in part.
  refused({fixtures::make_block({0, 0, 0}, {4, 4, 4}, 4),
           fixtures::make_block({2, 0, 0}, {6, 4, 4}, 4)},
          "overlap without one containing the other");
  // Sharing the face x = 1, triangulated differently (4 x 4 and 3 x 3 squares).
  refused({fixtures::make_block({0, 0, 0}, {4, 4, 4}, 4),
           fixtures::make_block({3, 0, 0}, {6, 3, 3}, 3)},
          "cross or overlap");
  // A material that is itself invalid is named.
  vtm::Surface open = vtm::make_sphere(1.0, 2);
  open.triangles.resize(open.triangles.size() - 3);
  try {
    vtm::mesh({fixtures::make_block({0, 0, 0}, {4, 4, 4}, 4), open}, options(300));
    FAIL("accepted");
  } catch (const vtm::Error& e) {
    CHECK(std::string(e.what()).rfind("material 2: ", 0) == 0);
  }
}

// The mean length of the edges of the tets of one label (each tet's six).
double mean_edge(const vtm::TetMesh& m, int label) {
  double sum = 0;
  size_t count = 0;
  for (size_t t = 0; t < m.num_tets(); ++t) {
    if (m.tet_refs[t] != label) continue;
    const uint32_t* q = &m.tets[4 * t];
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) {
        double d = 0;
        for (int k = 0; k < 3; ++k) {
          const double x =
              m.points[3 * size_t(q[a]) + size_t(k)] - m.points[3 * size_t(q[b]) + size_t(k)];
          d += x * x;
        }
        sum += std::sqrt(d);
        ++count;
      }
  }
  return sum / double(count);
}

TEST_CASE("material sizes: a sized material gets its edge length, the others share the budget") {
  const std::vector<vtm::Surface> in = fixtures::two_boxes(3);
  SUBCASE("one material sized: the budget is kept, the sized one finer") {
    vtm::Options o = options(3000);
    o.material_edge_lengths = {0, 0.09};
    vtm::MeshInfo info;
    const vtm::TetMesh m = vtm::mesh(in, o, &info);
    check_materials(m, info, {1.0, 1.0});
    CHECK(double(m.num_vertices()) == doctest::Approx(3000).epsilon(0.01));
    CHECK(mean_edge(m, 2) < 0.85 * mean_edge(m, 1));
  }
  SUBCASE("every material sized: the count follows from the sizes, as -l's does") {
    vtm::Options o = options(100);  // ignored
    o.material_edge_lengths = {0.14, 0.1};
    vtm::MeshInfo info;
    const vtm::TetMesh m = vtm::mesh(in, o, &info);
    check_materials(m, info, {1.0, 1.0});
    const double want = std::sqrt(2.0) * (1 / std::pow(0.14, 3) + 1 / std::pow(0.1, 3));
    CHECK(double(m.num_vertices()) == doctest::Approx(want).epsilon(0.03));
    CHECK(mean_edge(m, 1) / mean_edge(m, 2) == doctest::Approx(1.4).epsilon(0.1));
  }
  SUBCASE("sizes that need more than the budget are refused") {
    vtm::Options o = options(500);
    o.material_edge_lengths = {0, 0.05};
    try {
      vtm::mesh(in, o);
      FAIL("accepted");
    } catch (const vtm::Error& e) {
      CHECK(e.code() == vtm::Error::Code::Usage);
      CHECK(std::string(e.what()).find("more than the budget of 500") != std::string::npos);
    }
    o.material_edge_lengths = {0, 0.1, 0.1};
    CHECK_THROWS_AS(vtm::mesh(in, o), vtm::Error);
    o.material_edge_lengths = {0.1};
    CHECK_THROWS_AS(vtm::mesh(in[0], o), vtm::Error);  // the single-surface call
  }
}

TEST_CASE("split_shells: one surface per shell, in order") {
  const std::vector<vtm::Surface> parts = fixtures::nested_spheres(2);
  const std::vector<vtm::Surface> shells = vtm::split_shells(vtm::merge_surfaces(parts));
  REQUIRE(shells.size() == parts.size());
  // The same triangles, corner by corner (the vertices renumbered in the
  // order the triangles use them).
  for (size_t i = 0; i < parts.size(); ++i) {
    REQUIRE(shells[i].num_triangles() == parts[i].num_triangles());
    CHECK(shells[i].num_vertices() == parts[i].num_vertices());
    for (size_t c = 0; c < parts[i].triangles.size(); ++c)
      for (int k = 0; k < 3; ++k)
        CHECK(shells[i].points[3 * size_t(shells[i].triangles[c]) + size_t(k)] ==
              parts[i].points[3 * size_t(parts[i].triangles[c]) + size_t(k)]);
  }
}

TEST_CASE("the Eigen form gives the labels and the refs") {
  std::vector<std::pair<Eigen::MatrixXd, Eigen::MatrixXi>> in;
  for (const vtm::Surface& s : fixtures::two_boxes(2)) {
    Eigen::MatrixXd V(Eigen::Index(s.num_vertices()), 3);
    Eigen::MatrixXi F(Eigen::Index(s.num_triangles()), 3);
    for (size_t i = 0; i < s.num_vertices(); ++i)
      for (int k = 0; k < 3; ++k) V(Eigen::Index(i), k) = s.points[3 * i + size_t(k)];
    for (size_t i = 0; i < s.num_triangles(); ++i)
      for (int k = 0; k < 3; ++k) F(Eigen::Index(i), k) = int(s.triangles[3 * i + size_t(k)]);
    in.emplace_back(V, F);
  }
  Eigen::MatrixXd TV;
  Eigen::MatrixXi TT, TF;
  Eigen::VectorXi TL, TR;
  vtm::mesh(in, TV, TT, TL, &TF, &TR, options(400));
  const vtm::TetMesh m = vtm::mesh(fixtures::two_boxes(2), options(400));
  REQUIRE(TT.rows() == Eigen::Index(m.num_tets()));
  REQUIRE(TL.size() == TT.rows());
  for (size_t t = 0; t < m.num_tets(); ++t) CHECK(TL(Eigen::Index(t)) == m.tet_refs[t]);
  REQUIRE(TR.size() == TF.rows());
  CHECK(TF.rows() == Eigen::Index(m.triangles.size() / 3));
}
