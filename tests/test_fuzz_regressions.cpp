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

}  // namespace

TEST_CASE(
    "pipeline: a needle-like tetrahedron, uniform and without features, meshes (a refill round "
    "that lost every tet ended in an internal error)") {
  const std::string bytes =
      reproducer("pipeline", "crash-f3143b41f81b9e828ee78c7739ff8086eed3d1a7");
  vtm::Surface s;
  vtm::Options o;
  REQUIRE(vtm_fuzz::decode_pipeline_input(reinterpret_cast<const uint8_t*>(bytes.data()),
                                          bytes.size(), s, o));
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
    vtm::TetMesh m;
    REQUIRE_NOTHROW(m = vtm::mesh(s, options));
    CHECK(m.num_tets() > 0);
    CHECK(vtm::check_mesh(m) == std::vector<std::string>{});
  }
}
