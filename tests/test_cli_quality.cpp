// `vtm quality MESH [--surface SURFACE] [--json] [-q]` through the binary
// ($VTM_BIN): the report for every readable format, JSON, quiet mode, the
// surface distance, and the exit codes (0 valid, 65 malformed or invalid,
// 66 unreadable, 64 usage).
#include <doctest/doctest.h>

#include <string>

#include "tests/cli_run.h"
#include "tests/mesh_fixtures.h"
#include "vtm.h"
#include "vtm/report/quality.h"

using vtm_test::run_vtm;

namespace {

bool contains(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

// The number at the end of the report line starting with "  label".
std::string figure(const std::string& report, const std::string& label) {
  const size_t at = report.find("  " + label + " ");
  if (at == std::string::npos) return "";
  const std::string line = report.substr(at, report.find('\n', at) - at);
  return line.substr(line.find_last_of(' ') + 1);
}

}  // namespace

TEST_CASE("vtm quality reports a valid mesh in every readable format") {
  const std::string dir = vtm_test::temp_dir("cli_quality");
  const vtm::TetMesh m = vtm_test::delaunay_mesh(300, 23, true);
  const vtm::QualityReport want = vtm::quality_report(m);
  vtm::WriteOptions msh22;
  msh22.msh22 = true;
  vtm::write_mesh(dir + "/m.mesh", m);
  vtm::write_mesh(dir + "/m.vtk", m);
  vtm::write_mesh(dir + "/m.msh", m);
  vtm::write_mesh(dir + "/m22.msh", m, msh22);
  vtm::write_mesh(dir + "/m.ele", m);
  char rr_min[64];
  std::snprintf(rr_min, sizeof rr_min, "min  %12.6f   mean %.6f", want.radius_ratio_min,
                want.radius_ratio_mean);
  for (const std::string f : {"m.mesh", "m.vtk", "m.msh", "m22.msh", "m.ele", "m.node"}) {
    CAPTURE(f);
    const auto r = run_vtm("quality " + dir + "/" + f);
    INFO(r.out);
    CHECK(r.exit_code == 0);
    CHECK(contains(r.out, "Mesh quality: " + dir + "/" + f));
    CHECK(figure(r.out, "vertices") == "300");
    CHECK(figure(r.out, "tetrahedra") == std::to_string(m.num_tets()));
    CHECK(figure(r.out, "boundary triangles") ==
          std::to_string(vtm::boundary_triangles(m).size() / 3));
    CHECK(contains(r.out, rr_min));
    CHECK(contains(r.out, "Radius ratio histogram"));
    CHECK(contains(r.out, "Dihedral angle histogram"));
    CHECK(contains(r.out, "slivers"));
    CHECK(contains(r.out, "Validity: ok"));
    CHECK(!contains(r.out, "Notes"));
  }
}

TEST_CASE("vtm quality --json and -q") {
  const std::string dir = vtm_test::temp_dir("cli_quality_json");
  const vtm::TetMesh m = vtm_test::delaunay_mesh(200, 29, false);
  vtm::write_mesh(dir + "/m.mesh", m);
  const auto j = run_vtm("quality " + dir + "/m.mesh --json");
  CHECK(j.exit_code == 0);
  CHECK(j.out.rfind("{\"vertices\": 200, \"tets\": " + std::to_string(m.num_tets()), 0) == 0);
  vtm_test::write_file(dir + "/r.json", j.out);
  const auto py = vtm_test::run_command(
      "/usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(d[\"valid\"], "
      "d[\"vertices\"], "
      "sorted(d[\"time\"]))' " +
      dir + "/r.json");
  CHECK(py.exit_code == 0);
  CHECK(py.out == "True 200 ['quality', 'read mesh']\n");
  const auto q = run_vtm("quality -q " + dir + "/m.mesh");
  CHECK(q.exit_code == 0);
  CHECK(q.out == "");
  const auto help = run_vtm("quality --help");
  CHECK(help.exit_code == 0);
  CHECK(contains(help.out, "usage: vtm quality MESH"));
}

TEST_CASE("vtm quality --surface: the distance to the input surface") {
  const std::string dir = vtm_test::temp_dir("cli_quality_surface");
  vtm::write_mesh(dir + "/cube.mesh", vtm_test::cube_mesh(0, 1));
  // The box [-0.01, 1.01]^3 as an OFF file: 8 vertices, 12 triangles, outward.
  vtm_test::write_file(
      dir + "/box.off",
      "OFF\n8 12 0\n-0.01 -0.01 -0.01\n1.01 -0.01 -0.01\n1.01 1.01 -0.01\n-0.01 1.01 -0.01\n"
      "-0.01 -0.01 1.01\n1.01 -0.01 1.01\n1.01 1.01 1.01\n-0.01 1.01 1.01\n"
      "3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n3 1 2 6\n3 1 6 5\n"
      "3 2 3 7\n3 2 7 6\n3 3 0 4\n3 3 4 7\n");
  const auto r = run_vtm("quality " + dir + "/cube.mesh --surface " + dir + "/box.off");
  INFO(r.out);
  CHECK(r.exit_code == 0);
  CHECK(contains(r.out, "Distance between the mesh boundary and the input surface"));
  // max = sqrt(3) * 0.01 / (1.02 sqrt(3)) = 0.980392 %
  const size_t at = r.out.find("max (Hausdorff)");
  REQUIRE(at != std::string::npos);
  const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
  CHECK(contains(line, " 0.980392 %"));
  const auto j = run_vtm("quality " + dir + "/cube.mesh --json --surface " + dir + "/box.off");
  CHECK(j.exit_code == 0);
  CHECK(contains(j.out, "\"surface_distance\": {\"mean_percent\": "));
  CHECK(run_vtm("quality " + dir + "/cube.mesh --surface " + dir + "/none.off").exit_code == 66);
  vtm_test::write_file(dir + "/bad.off", "OFF\n8 12 0\n0 0 0\n");
  const auto bad = run_vtm("quality " + dir + "/cube.mesh --surface " + dir + "/bad.off");
  CHECK(bad.exit_code == 65);
  CHECK(contains(bad.out, dir + "/bad.off:"));
}

TEST_CASE("vtm quality: an invalid mesh exits 65 and says why") {
  const std::string dir = vtm_test::temp_dir("cli_quality_invalid");
  vtm::TetMesh inverted = vtm_test::cube_mesh();
  std::swap(inverted.tets[0], inverted.tets[1]);
  vtm::write_mesh(dir + "/inverted.mesh", inverted);
  auto r = run_vtm("quality " + dir + "/inverted.mesh");
  INFO(r.out);
  CHECK(r.exit_code == 65);
  CHECK(contains(r.out, "Validity: INVALID"));
  CHECK(contains(r.out, "tet 0 ("));
  CHECK(contains(r.out, "is inverted"));
  CHECK(contains(r.out, "the mesh is invalid"));
  CHECK(figure(r.out, "inverted or flat tets") == "1");

  // Quiet: no report, the problems on stderr.
  r = run_vtm("quality -q " + dir + "/inverted.mesh");
  CHECK(r.exit_code == 65);
  CHECK(!contains(r.out, "Mesh quality"));
  CHECK(contains(r.out, "is inverted"));

  // Two tets touching at one vertex: a non-manifold boundary vertex.
  vtm_test::write_file(
      dir + "/bowtie.mesh",
      "MeshVersionFormatted 2\nDimension 3\nVertices\n7\n0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n"
      "-1 0 0 0\n0 -1 0 0\n0 0 -1 0\nTetrahedra\n2\n1 2 3 4 1\n1 5 7 6 1\nEnd\n");
  r = run_vtm("quality " + dir + "/bowtie.mesh --json");
  CHECK(r.exit_code == 65);
  CHECK(contains(r.out, "\"valid\": false"));
  CHECK(contains(r.out, "separate fans"));

  // An unused vertex.
  vtm::TetMesh unused = vtm_test::cube_mesh();
  unused.points.insert(unused.points.end(), {3, 3, 3});
  vtm::write_mesh(dir + "/unused.vtk", unused);
  r = run_vtm("quality " + dir + "/unused.vtk");
  CHECK(r.exit_code == 65);
  CHECK(contains(r.out, "vertex 8 is not used by any tet"));

  // Listed triangles that are not the outward boundary: a note, still valid.
  vtm::TetMesh inward = vtm_test::cube_mesh();
  inward.triangles = vtm::boundary_triangles(inward);
  for (size_t i = 0; i < inward.triangles.size(); i += 3)
    std::swap(inward.triangles[i], inward.triangles[i + 1]);
  vtm::write_mesh(dir + "/inward.msh", inward);
  r = run_vtm("quality " + dir + "/inward.msh");
  CHECK(r.exit_code == 0);
  CHECK(contains(r.out, "Notes"));
  CHECK(contains(r.out, "wrong orientation"));
  CHECK(contains(r.out, "Validity: ok"));
}

TEST_CASE("vtm quality: a mesh of two materials, the figures of each") {
  const std::string dir = vtm_test::temp_dir("cli_quality_materials");
  vtm::TetMesh m = vtm_test::cube_mesh();
  m.tet_refs = {1, 1, 1, 2, 2, 2};
  m.triangles = vtm::region_triangles(m, &m.triangle_refs);
  vtm::write_mesh(dir + "/two.mesh", m);
  auto r = run_vtm("quality " + dir + "/two.mesh");
  INFO(r.out);
  CHECK(r.exit_code == 0);
  CHECK(contains(r.out, "Validity: ok"));
  CHECK(!contains(r.out, "Notes"));  // the interfaces are listed as they must be
  CHECK(contains(r.out, "\nMaterials (tet refs)\n"));
  CHECK(contains(r.out, "\n       1             3           0.5"));
  CHECK(contains(r.out, "\n       2             3           0.5"));
  r = run_vtm("quality " + dir + "/two.mesh --json");
  CHECK(r.exit_code == 0);
  CHECK(contains(r.out, "\"materials\": [{\"label\": 1, \"tets\": 3, \"volume\": 0.5"));
  CHECK(contains(r.out, "{\"label\": 2, \"tets\": 3, \"volume\": 0.5"));

  // One material: no table.
  m.tet_refs.assign(6, 1);
  m.triangles = vtm::boundary_triangles(m);
  m.triangle_refs.assign(12, 1);
  vtm::write_mesh(dir + "/one.mesh", m);
  r = run_vtm("quality " + dir + "/one.mesh");
  CHECK(r.exit_code == 0);
  CHECK(!contains(r.out, "Materials"));
  CHECK(!contains(run_vtm("quality " + dir + "/one.mesh --json").out, "materials"));

  // A pinched material: invalid, the material named.
  m.tet_refs = {2, 1, 1, 2, 1, 1};
  m.triangles.clear();
  m.triangle_refs.clear();
  vtm::write_mesh(dir + "/pinched.vtu", m);
  r = run_vtm("quality " + dir + "/pinched.vtu");
  CHECK(r.exit_code == 65);
  CHECK(contains(r.out, "material 2: boundary edge (0, 6) is in 4 boundary triangles"));
}

TEST_CASE("vtm quality: malformed, unreadable, usage") {
  const std::string dir = vtm_test::temp_dir("cli_quality_errors");
  vtm_test::write_file(dir + "/bad.mesh",
                       "MeshVersionFormatted 2\nDimension 3\nVertices\n2\n0 0 0 0\n0 0 zero 0\n");
  auto r = run_vtm("quality " + dir + "/bad.mesh");
  CHECK(r.exit_code == 65);
  CHECK(contains(r.out, dir + "/bad.mesh:6: expected a number for the z coordinate of vertex 2"));
  vtm_test::write_file(dir + "/bad.msh", "$MeshFormat\n4.1 1 8\n$EndMeshFormat\n");
  r = run_vtm("quality " + dir + "/bad.msh");
  CHECK(r.exit_code == 65);
  CHECK(contains(r.out, dir + "/bad.msh:2: binary MSH files cannot be read"));
  vtm_test::write_file(dir + "/empty.vtk", "");
  CHECK(run_vtm("quality " + dir + "/empty.vtk").exit_code == 65);

  r = run_vtm("quality " + dir + "/missing.mesh");
  CHECK(r.exit_code == 66);
  CHECK(contains(r.out, "cannot open " + dir + "/missing.mesh"));
  vtm_test::write_file(dir + "/lonely.node", "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n");
  CHECK(run_vtm("quality " + dir + "/lonely.node").exit_code == 66);  // no .ele

  CHECK(run_vtm("quality").exit_code == 64);
  CHECK(run_vtm("quality " + dir + "/x.stl").exit_code == 64);
  CHECK(run_vtm("quality " + dir + "/a.mesh " + dir + "/b.mesh").exit_code == 64);
  CHECK(run_vtm("quality --frobnicate " + dir + "/a.mesh").exit_code == 64);
  CHECK(run_vtm("quality " + dir + "/a.mesh --surface").exit_code == 64);
}
