// Meshes of several materials in every file format (vtm.h, "Several
// materials in one mesh"): three unit cubes in a row, of labels 2, 1 and 3,
// written by write_mesh in every format and read back
//
//  - by read_mesh: the same tets with their labels, the same boundary and
//    interface triangles with their refs (1, 2, 3, 1002, 1003), a valid mesh
//    of three materials;
//  - by meshio (/usr/bin/python3; skipped with a message without meshio):
//    medit:ref, gmsh:physical (and the physical names boundary_<i>,
//    interface_<i>_<j>, material_<label>), the .vtu's cell data region and
//    TetGen's tetgen:ref give the labels.
// Meshes without refs are written as before: no names, no triangles in the
// .vtu.
#include <doctest/doctest.h>

#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "tests/cli_run.h"
#include "tests/mesh_fixtures.h"
#include "tests/meshio_read.h"
#include "vtm.h"
#include "vtm/report/quality.h"

using vtm_test::element_set;

namespace {

// Cubes [c, c + 1] x [0, 1]^2 for c = 0, 1, 2, each cut into the 6 tets of
// cube_mesh (around its diagonal from (c, 0, 0) to (c + 1, 1, 1): the
// shared faces are cut along the same diagonal on both sides), of labels
// 2, 1, 3; the triangles and their refs from region_triangles. Vertices on
// a 4 x 2 x 2 grid, index i + 4 (j + 2 k).
vtm::TetMesh three_cubes() {
  const vtm::TetMesh cube = vtm_test::cube_mesh();
  vtm::TetMesh m;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 4; ++i)
        m.points.insert(m.points.end(), {double(i), double(j), double(k)});
  const int labels[3] = {2, 1, 3};
  for (int c = 0; c < 3; ++c)
    for (size_t t = 0; t < cube.num_tets(); ++t) {
      for (int v = 0; v < 4; ++v) {
        const double* p = &cube.points[3 * size_t(cube.tets[4 * t + size_t(v)])];
        m.tets.push_back(uint32_t(int(p[0]) + c + 4 * (int(p[1]) + 2 * int(p[2]))));
      }
      m.tet_refs.push_back(labels[c]);
    }
  m.triangles = vtm::region_triangles(m, &m.triangle_refs);
  return m;
}

struct Format {
  std::string file;
  bool msh22, triangles;  // triangles: the format keeps them (not .vtk)
};

std::vector<Format> formats() {
  return {{"m.mesh", false, true}, {"m.vtk", false, false}, {"m.vtu", false, true},
          {"m.msh", false, true},  {"m22.msh", true, true}, {"m.ele", false, true}};
}

void write_all(const std::string& dir, const vtm::TetMesh& m) {
  for (const Format& f : formats()) {
    vtm::WriteOptions o;
    o.msh22 = f.msh22;
    vtm::write_mesh(dir + "/" + f.file, m, o);
  }
}

}  // namespace

TEST_CASE("three materials: a valid mesh with boundary and interface refs") {
  const vtm::TetMesh m = three_cubes();
  CHECK(vtm::check_mesh(m) == std::vector<std::string>{});
  CHECK(m.num_vertices() == 16);
  CHECK(m.num_tets() == 18);
  // The box's 28 boundary triangles (2 x 2 at the ends, 4 x 6 along) and
  // the 2 x 2 interface triangles.
  REQUIRE(m.triangles.size() == 3 * 32);
  std::map<int, int> count;
  for (int r : m.triangle_refs) ++count[r];
  CHECK(count == std::map<int, int>{{1, 8}, {2, 10}, {3, 10}, {1002, 2}, {1003, 2}});
  const vtm::QualityReport q = vtm::quality_report(m);
  REQUIRE(q.regions.size() == 3);
  for (const auto& r : q.regions) {
    CHECK(r.tets == 6);
    CHECK(r.volume == doctest::Approx(1.0));
  }
}

TEST_CASE("three materials: every format reads back with the refs") {
  const std::string dir = vtm_test::temp_dir("materials_io");
  const vtm::TetMesh m = three_cubes();
  write_all(dir, m);
  for (const Format& f : formats()) {
    CAPTURE(f.file);
    const vtm::TetMesh r = vtm::read_mesh(dir + "/" + f.file);
    CHECK(r.points == m.points);
    CHECK(element_set<4>(r.tets, r.tet_refs) == element_set<4>(m.tets, m.tet_refs));
    if (f.triangles) {
      CHECK(element_set<3>(r.triangles, r.triangle_refs) ==
            element_set<3>(m.triangles, m.triangle_refs));
      CHECK(vtm::check_mesh(r) == std::vector<std::string>{});
    } else {
      CHECK(r.triangles.empty());
    }
    // What vtm quality says of the file: valid, three materials, no notes.
    const vtm::QualityReport q = vtm::quality_report(r, nullptr, vtm::QualityOptions{false});
    CHECK(q.problems.empty());
    CHECK(q.notes.empty());
    CHECK(q.regions.size() == 3);
  }
  // TetGen: .ele's region attribute and .face's markers, line by line.
  const std::string face = vtm_test::read_file(dir + "/m.face");
  CHECK(face.find("\n32 1\n") != std::string::npos);
  CHECK(face.find(" 1002\n") != std::string::npos);
  CHECK(vtm_test::read_file(dir + "/m.ele").find("\n18 4 1\n") != std::string::npos);
}

TEST_CASE("three materials in Gmsh files: physical names, in 4.1 and 2.2") {
  const std::string dir = vtm_test::temp_dir("materials_gmsh");
  write_all(dir, three_cubes());
  const std::string names =
      "$PhysicalNames\n8\n2 1 \"boundary_1\"\n2 2 \"boundary_2\"\n2 3 \"boundary_3\"\n"
      "2 1002 \"interface_1_2\"\n2 1003 \"interface_1_3\"\n3 1 \"material_1\"\n"
      "3 2 \"material_2\"\n3 3 \"material_3\"\n$EndPhysicalNames\n";
  for (const std::string v : {"4.1", "2.2"}) {
    CAPTURE(v);
    const std::string text = vtm_test::read_file(dir + (v == "4.1" ? "/m.msh" : "/m22.msh"));
    CHECK(text.rfind("$MeshFormat\n" + v + " 0 8\n$EndMeshFormat\n" + names, 0) == 0);
  }
  // gmsh itself reads them.
  const vtm_test::CommandResult r =
      vtm_test::run_command("gmsh '" + dir + "/m.msh' -save -format msh22 -o '" + dir +
                            "/out.msh' 2>&1 && grep -c interface_1_3 '" + dir + "/out.msh'");
  INFO(r.out);
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("Error") == std::string::npos);

  // Without refs > 0: no names, as before.
  vtm::TetMesh plain = vtm_test::cube_mesh();
  plain.triangles = vtm::boundary_triangles(plain);
  vtm::write_mesh(dir + "/plain.msh", plain);
  CHECK(vtm_test::read_file(dir + "/plain.msh").find("$PhysicalNames") == std::string::npos);
}

TEST_CASE("three materials in the .vtu: the triangles with their refs; none without refs") {
  const std::string dir = vtm_test::temp_dir("materials_vtu");
  const vtm::TetMesh m = three_cubes();
  vtm::write_mesh(dir + "/m.vtu", m);
  const std::string text = vtm_test::read_file(dir + "/m.vtu");
  CHECK(text.find("NumberOfCells=\"50\"") != std::string::npos);  // 18 tets, 32 triangles
  const vtm::TetMesh r = vtm::read_mesh(dir + "/m.vtu");
  CHECK(r.tets == m.tets);  // in order, then the triangles
  CHECK(r.triangles == m.triangles);
  CHECK(r.tet_refs == m.tet_refs);
  CHECK(r.triangle_refs == m.triangle_refs);

  // The triangles of a mesh without triangle refs are not written: the file
  // is the tets' alone.
  vtm::TetMesh no_refs = m;
  no_refs.triangle_refs.clear();
  vtm::write_mesh(dir + "/t.vtu", no_refs);
  vtm::TetMesh tets_only = m;
  tets_only.triangles.clear();
  tets_only.triangle_refs.clear();
  vtm::write_mesh(dir + "/u.vtu", tets_only);
  CHECK(vtm_test::read_file(dir + "/t.vtu") == vtm_test::read_file(dir + "/u.vtu"));
  CHECK(vtm_test::read_file(dir + "/t.vtu").find("NumberOfCells=\"18\"") != std::string::npos);
}

TEST_CASE("three materials: meshio reads the labels in every format") {
  if (!vtm_test::have_meshio()) {
    MESSAGE("skipped: /usr/bin/python3 has no meshio");
    return;
  }
  const std::string dir = vtm_test::temp_dir("materials_meshio");
  const vtm::TetMesh m = three_cubes();
  write_all(dir, m);
  std::vector<std::string> files;
  for (const Format& f : formats()) files.push_back(dir + "/" + f.file);
  const auto read = vtm_test::meshio_read(files, dir);
  // The radius ratio of each tet, and of each triangle its tet's.
  std::vector<double> rr;
  for (size_t t = 0; t < m.num_tets(); ++t) {
    const double* p[4];
    for (int k = 0; k < 4; ++k) p[k] = &m.points[3 * size_t(m.tets[4 * t + size_t(k)])];
    rr.push_back(vtm::tet_radius_ratio(p[0], p[1], p[2], p[3]));
  }
  for (const Format& f : formats()) {
    const std::string path = dir + "/" + f.file;
    CAPTURE(path);
    REQUIRE(read.count(path));
    const vtm_test::MeshioMesh& r = read.at(path);
    CHECK(r.points == m.points);
    std::vector<int> tet_refs, tri_refs;
    const std::vector<uint32_t> tets = r.cells("tetra", &tet_refs),
                                tris = r.cells("triangle", &tri_refs);
    if (f.file == "m.vtk" || f.file == "m.vtu") {
      // VTK: the labels in the cell data region.
      const std::vector<double> region = r.data("tetra", "region");
      CHECK(tets == m.tets);
      CHECK(std::vector<int>(region.begin(), region.end()) == m.tet_refs);
      if (f.file == "m.vtu") {
        const std::vector<double> tri_region = r.data("triangle", "region");
        CHECK(tris == m.triangles);
        CHECK(std::vector<int>(tri_region.begin(), tri_region.end()) == m.triangle_refs);
        const std::vector<double> tri_rr = r.data("triangle", "radius_ratio");
        REQUIRE(tri_rr.size() == 32);
        for (double x : tri_rr) CHECK(x == rr[0]);  // all 18 tets are congruent
      } else {
        CHECK(tris.empty());
      }
      continue;
    }
    // medit:ref, gmsh:physical, tetgen:ref.
    CHECK(element_set<4>(tets, tet_refs) == element_set<4>(m.tets, m.tet_refs));
    if (f.file == "m.ele") {
      CHECK(tris.empty());  // meshio reads no .face
    } else {
      CHECK(element_set<3>(tris, tri_refs) == element_set<3>(m.triangles, m.triangle_refs));
    }
    if (f.file.find(".msh") != std::string::npos) {
      const std::map<std::string, std::pair<int, int>> names = {
          {"boundary_1", {1, 2}},       {"boundary_2", {2, 2}},       {"boundary_3", {3, 2}},
          {"interface_1_2", {1002, 2}}, {"interface_1_3", {1003, 2}}, {"material_1", {1, 3}},
          {"material_2", {2, 3}},       {"material_3", {3, 3}}};
      CHECK(r.names == names);
    }
  }
}
