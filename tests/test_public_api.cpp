// The public API through vtm.h alone, as a user who includes nothing else
// sees it: mesh, write_mesh, read_mesh, check_mesh and quality_report
// together, and their errors.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "cli_run.h"  // temp_dir, write_file (no engine header)
#include "vtm.h"

namespace {

vtm::TetMesh small_torus_mesh() {
  vtm::Options o;
  o.vertices = 300;
  o.gradation = 0;
  return vtm::mesh(vtm::make_torus(1.0, 0.4, 24, 12), o);
}

}  // namespace

TEST_CASE("write_mesh, read_mesh, check_mesh and quality_report round trip") {
  const vtm::TetMesh m = small_torus_mesh();
  REQUIRE(vtm::check_mesh(m).empty());
  const vtm::QualityReport original = vtm::quality_report(m);
  CHECK(original.problems.empty());
  CHECK(original.tets == m.num_tets());
  CHECK(original.radius_ratio_min > 0.25);
  const std::string dir = vtm_test::temp_dir("public_api");
  for (const char* name : {"t.mesh", "t.vtk", "t.msh", "t.ele"}) {
    CAPTURE(name);
    const std::string path = dir + "/" + name;
    vtm::write_mesh(path, m);
    const vtm::TetMesh back = vtm::read_mesh(path);
    // %.17g coordinates read back bitwise, the tets in the same order.
    CHECK(back.points == m.points);
    CHECK(back.tets == m.tets);
    CHECK(vtm::check_mesh(back).empty());
    const vtm::QualityReport r = vtm::quality_report(back);
    CHECK(r.radius_ratio_mean == original.radius_ratio_mean);
    CHECK(r.radius_ratio_histogram == original.radius_ratio_histogram);
    CHECK(r.dihedral_min == original.dihedral_min);
  }
}

TEST_CASE("check_mesh and quality_report find a flipped tet; the surface distance is measured") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 24, 12);
  vtm::TetMesh m = small_torus_mesh();
  const vtm::QualityReport with_input = vtm::quality_report(m, &torus);
  CHECK(with_input.has_surface_distance);
  CHECK(with_input.distance_mean_percent > 0);
  CHECK(with_input.distance_mean_percent < 1);
  std::swap(m.tets[0], m.tets[1]);
  const std::vector<std::string> problems = vtm::check_mesh(m);
  CHECK_FALSE(problems.empty());
  const vtm::QualityReport r = vtm::quality_report(m);
  CHECK(r.inverted == 1);
  CHECK(r.problems == problems);
}

TEST_CASE("read_mesh errors carry their code") {
  const std::string dir = vtm_test::temp_dir("public_api_errors");
  auto code_of = [](const std::string& path) {
    try {
      vtm::read_mesh(path);
    } catch (const vtm::Error& e) {
      return int(e.code());
    }
    return 0;
  };
  CHECK(code_of(dir + "/missing.mesh") == int(vtm::Error::Code::CannotOpen));
  CHECK(code_of(dir + "/mesh.xyz") == int(vtm::Error::Code::Usage));
  vtm_test::write_file(dir + "/bad.mesh",
                       "MeshVersionFormatted 2\nDimension 3\nVertices\n2\n0 0 0 0\n");
  CHECK(code_of(dir + "/bad.mesh") == int(vtm::Error::Code::BadInput));
}
