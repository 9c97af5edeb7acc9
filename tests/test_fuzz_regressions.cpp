// The inputs on which the fuzz targets (tests/fuzz/) found a problem, read
// from tests/fuzz/regressions/TARGET/ and checked as their target checks
// them, so that the fix stays.
#include <doctest/doctest.h>

#include <string>

#include "../vtm.h"
#include "fuzz/pipeline_input.h"
#include "cli_run.h"

namespace {

// A reproducer's bytes, next to this file whatever the working directory.
std::string reproducer(const std::string& target, const std::string& name) {
  std::string dir = __FILE__;
  dir = dir.substr(0, dir.find_last_of('/') + 1);
  return vtm_test::read_file(dir + "fuzz/regressions/" + target + "/" + name);
}

// The surface a pipeline reproducer encodes, and its options in o.
vtm::Surface pipeline_input(const std::string& name, vtm::Options& o) {
  const std::string bytes = reproducer("pipeline", name);
  REQUIRE(!bytes.empty());
  vtm::Surface s;
  REQUIRE(vtm_fuzz::decode_pipeline_input(reinterpret_cast<const uint8_t*>(bytes.data()),
                                          bytes.size(), s, o));
  return s;
}

// The mesh of s with o must be valid and not empty, as the target wants it.
void expect_valid_mesh(const vtm::Surface& s, const vtm::Options& o,
                       vtm::MeshInfo* info = nullptr) {
  vtm::TetMesh m;
  REQUIRE_NOTHROW(m = vtm::mesh(s, o, info));
  CHECK(m.num_tets() > 0);
  CHECK(vtm::check_mesh(m) == std::vector<std::string>{});
}

}  // namespace

TEST_CASE(
    "pipeline: a needle-like tetrahedron, graded, with features, 50 vertices: a valid mesh (the "
    "fuzzer's 10 s timeout: 48 s under the sanitizers, 2.4 s at -O2, its budget retried twice; "
    "not a hang)") {
  vtm::Options o;
  const vtm::Surface s = pipeline_input("timeout-7385d917392a9ac917c10981f256b3db0eda3a82", o);
  REQUIRE(s.num_triangles() == 4);
  vtm::MeshInfo info;
  expect_valid_mesh(s, o, &info);
  CHECK(info.budget_retries <= 2);  // the retries are bounded: what made it slow
}

TEST_CASE(
    "pipeline: a needle-like tetrahedron, uniform and without features, meshes (a refill round "
    "that lost every tet ended in an internal error)") {
  vtm::Options o;
  const vtm::Surface s = pipeline_input("crash-f3143b41f81b9e828ee78c7739ff8086eed3d1a7", o);
  REQUIRE(s.num_triangles() == 4);
  CHECK(o.gradation == 0);
  CHECK(o.feature_angle == 0);
  // The fuzzer's options, then the CLI's (`vtm mesh -n 50 -k 0
  // --no-features`) with two seeds: all failed the same way.
  vtm::Options cli;
  cli.vertices = 50;
  cli.gradation = 0;
  cli.feature_angle = 0;
  vtm::Options cli63 = cli;
  cli63.seed = 63;
  for (const vtm::Options& options : {o, cli, cli63}) {
    CAPTURE(options.seed);
    CAPTURE(options.iterations);
    expect_valid_mesh(s, options);
  }
}
