// `vtm mesh` and `vtm demo` through the command line: outputs, the report,
// determinism, exit codes, and never a partial file over a good one.
#include <doctest/doctest.h>

#include <cstdio>
#include <sstream>
#include <string>

#include "cli_run.h"
#include "surface_text.h"
#include "vtm.h"

using vtm_test::off_text;
using vtm_test::read_file;
using vtm_test::run_vtm;

namespace {

// The count after a Medit section keyword ("Vertices", "Tetrahedra").
long medit_count(const std::string& text, const std::string& keyword) {
  std::istringstream in(text);
  std::string word;
  while (in >> word)
    if (word == keyword) {
      long n = -1;
      in >> n;
      return n;
    }
  return -1;
}

bool exists(const std::string& path) {
  if (FILE* f = std::fopen(path.c_str(), "rb")) {
    std::fclose(f);
    return true;
  }
  return false;
}

}  // namespace

TEST_CASE("vtm mesh: a torus to every format, with the report") {
  const std::string dir = vtm_test::temp_dir("mesh");
  vtm_test::write_file(dir + "/torus.off", off_text(vtm::make_torus(1.0, 0.4, 64, 24)));
  const std::string common = dir + "/torus.off -n 400 -k 0 --iterations 12";

  const auto r = run_vtm("mesh " + common + " -o " + dir + "/a.mesh");
  CHECK(r.exit_code == 0);
  // The summary a meshing user expects.
  for (const char* key : {"vertices", "tetrahedra", "radius ratio", "dihedral", "histogram",
                          "Distance between the mesh boundary and the input surface", "Time"})
    CHECK_MESSAGE(r.out.find(key) != std::string::npos, key);
  const std::string a = read_file(dir + "/a.mesh");
  CHECK(a.rfind("MeshVersionFormatted 2", 0) == 0);
  const long n = medit_count(a, "Vertices");
  CHECK(n >= 396);
  CHECK(n <= 404);
  CHECK(medit_count(a, "Tetrahedra") > n);
  CHECK(medit_count(a, "Triangles") > 0);

  // Same input, options and seed: the same file, byte for byte.
  CHECK(run_vtm("mesh " + common + " -q -o " + dir + "/b.mesh").exit_code == 0);
  CHECK(read_file(dir + "/b.mesh") == a);
  CHECK(run_vtm("mesh " + common + " --seed 7 -q -o " + dir + "/c.mesh").exit_code == 0);
  CHECK(read_file(dir + "/c.mesh") != a);

  // The other formats by extension.
  for (const char* ext : {".vtk", ".vtu", ".msh", ".ele"}) {
    CAPTURE(ext);
    CHECK(run_vtm("mesh " + common + " -q -o " + dir + "/out" + ext).exit_code == 0);
    CHECK(exists(dir + "/out" + ext));
  }
  CHECK(exists(dir + "/out.node"));
  CHECK(exists(dir + "/out.face"));
  // TetGen users name either file of the set: -o t.node writes the same three.
  CHECK(run_vtm("mesh " + common + " -q -o " + dir + "/t.node").exit_code == 0);
  for (const char* ext : {".node", ".ele", ".face"}) {
    CAPTURE(ext);
    CHECK(read_file(dir + "/t" + ext) == read_file(dir + "/out" + ext));
  }

  // JSON report.
  const auto j = run_vtm("mesh " + common + " -q --json - -o " + dir + "/d.mesh");
  CHECK(j.exit_code == 0);
  CHECK(j.out.find("\"radius_ratio\"") != std::string::npos);
  CHECK(j.out.find("\"vertices\"") != std::string::npos);
  CHECK(
      run_vtm("mesh " + common + " -q --json " + dir + "/r.json -o " + dir + "/e.mesh").exit_code ==
      0);
  CHECK(read_file(dir + "/r.json").find("\"tets\"") != std::string::npos);
}

TEST_CASE("vtm mesh: exit codes, and a failed run leaves the old output alone") {
  const std::string dir = vtm_test::temp_dir("mesh_err");
  vtm_test::write_file(dir + "/torus.off", off_text(vtm::make_torus(1.0, 0.4, 32, 12)));
  const std::string torus = dir + "/torus.off";
  CHECK(run_vtm("mesh").exit_code == 64);
  CHECK(run_vtm("mesh " + torus).exit_code == 64);  // no output
  CHECK(run_vtm("mesh " + torus + " -o x.mesh --frobnicate").exit_code == 64);
  CHECK(run_vtm("mesh " + torus + " -o x.stl").exit_code == 64);  // not a mesh format
  CHECK(run_vtm("mesh " + torus + " -o x.mesh -n 2").exit_code == 64);
  CHECK(run_vtm("mesh " + torus + " -o x.mesh -k -1").exit_code == 64);
  CHECK(run_vtm("mesh " + torus + " -o x.mesh -n many").exit_code == 64);
  CHECK(run_vtm("mesh " + dir + "/missing.off -o x.mesh").exit_code == 66);
  CHECK(run_vtm("mesh " + torus + " -o x.mesh --teleport-every -1").exit_code == 64);
  CHECK(run_vtm("mesh " + torus + " -o x.mesh --selective -0.1").exit_code == 64);
  CHECK(run_vtm("mesh " + torus + " -o x.mesh --capture-area -1").exit_code == 64);
  CHECK(run_vtm("mesh " + torus + " -o x.mesh --over-relaxation 2").exit_code == 64);
  CHECK(run_vtm("mesh " + torus + " -o x.mesh --over-relaxation 0").exit_code == 64);
  CHECK(run_vtm("mesh " + torus + " -o x.mesh --threads many").exit_code == 64);
  // The tricks' switches are taken (and reported).
  const auto tricks =
      run_vtm("mesh " + torus +
              " -n 300 -k 0 --no-refinement --selective 0.5 --teleport-every 2"
              " --capture-area 0 --no-sliver-removal --over-relaxation 1 --threads 1 -o " +
              dir + "/tricks.mesh");
  CHECK(tricks.exit_code == 0);
  CHECK(tricks.out.find("over-relaxed") == std::string::npos);  // 1: the paper's update
  CHECK(tricks.out.find("selective        from iteration") != std::string::npos);
  CHECK(tricks.out.find("sliver removal") == std::string::npos);
  CHECK(tricks.out.find("improvement      ") != std::string::npos);  // on by default, reported
  const auto plain = run_vtm(
      "mesh " + torus + " -n 300 -k 0 --no-improvement --sliver-removal -o " + dir + "/plain.mesh");
  CHECK(plain.exit_code == 0);
  CHECK(plain.out.find("over-relaxed 1.2") != std::string::npos);  // the default, reported
  CHECK(plain.out.find("improvement      ") == std::string::npos);
  CHECK(plain.out.find("sliver removal   ") != std::string::npos);

  // Malformed and invalid surfaces: 65, with the file named.
  vtm_test::write_file(dir + "/bad.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 zero\n0 0 1\n3 0 1 2\n");
  const auto bad = run_vtm("mesh " + dir + "/bad.off -o " + dir + "/x.mesh");
  CHECK(bad.exit_code == 65);
  CHECK(bad.out.find("bad.off:5") != std::string::npos);
  vtm::Surface open = vtm::make_torus(1.0, 0.4, 32, 12);
  open.triangles.resize(open.triangles.size() - 3);
  vtm_test::write_file(dir + "/open.off", off_text(open));
  vtm_test::write_file(dir + "/good.mesh", "a good file\n");
  const auto o = run_vtm("mesh " + dir + "/open.off -o " + dir + "/good.mesh");
  CHECK(o.exit_code == 65);
  CHECK(o.out.find("open") != std::string::npos);
  CHECK(read_file(dir + "/good.mesh") == "a good file\n");

  // An output that cannot be created: 73.
  CHECK(run_vtm("mesh " + torus + " -n 100 --iterations 2 -q -o " + dir + "/no/such/dir/x.mesh")
            .exit_code == 73);
}

TEST_CASE("vtm demo meshes the built-in torus and reports") {
  const std::string dir = vtm_test::temp_dir("demo");
  const auto r = run_vtm("demo -o " + dir + "/demo.mesh");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("radius ratio") != std::string::npos);
  CHECK(r.out.find("Validity: ok") != std::string::npos);
  const long n = medit_count(read_file(dir + "/demo.mesh"), "Vertices");
  CHECK(n >= 990);
  CHECK(n <= 1010);
}
