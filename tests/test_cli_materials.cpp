// `vtm mesh` with several materials (issue 16) through the command line:
// one file per material (labels in command-line order), --materials (the
// shells of one file), --void, the report per material, and the refusals
// (crossing surfaces: 65 and no file; --repair: 64).
#include <doctest/doctest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>

#include "cli_run.h"
#include "material_fixtures.h"
#include "surface_text.h"
#include "vtm.h"

using vtm_test::off_text;
using vtm_test::read_file;
using vtm_test::run_vtm;
using vtm_test::write_file;

namespace {

// A few options that keep every run short.
const char* kQuick = " -n 400 -k 0 --iterations 12";

// Per label, the number and total volume of the tets of a mesh.
struct LabelFigures {
  size_t tets = 0;
  double volume = 0, x_sum = 0;  // x_sum: sum of the tets' centroid x
};

std::map<int, LabelFigures> per_label(const vtm::TetMesh& m) {
  std::map<int, LabelFigures> out;
  REQUIRE(m.tet_refs.size() == m.num_tets());
  for (size_t t = 0; t < m.num_tets(); ++t) {
    const double* p[4];
    for (int k = 0; k < 4; ++k) p[k] = &m.points[3 * size_t(m.tets[4 * t + k])];
    double e[3][3];
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) e[i][k] = p[i + 1][k] - p[0][k];
    const double det = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                       e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                       e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
    LabelFigures& f = out[m.tet_refs[t]];
    ++f.tets;
    f.volume += det / 6;
    f.x_sum += (p[0][0] + p[1][0] + p[2][0] + p[3][0]) / 4;
  }
  return out;
}

std::set<int> triangle_refs(const vtm::TetMesh& m) {
  return std::set<int>(m.triangle_refs.begin(), m.triangle_refs.end());
}

}  // namespace

TEST_CASE("vtm mesh A.off B.off: two boxes sharing a face, labels in command-line order") {
  const std::string dir = vtm_test::temp_dir("materials_boxes");
  const auto boxes = fixtures::two_boxes();
  const std::string a = dir + "/a.off", b = dir + "/b.off";
  write_file(a, off_text(boxes[0]));  // [0, 1]^3
  write_file(b, off_text(boxes[1]));  // [1, 2] x [0, 1]^2

  const auto r = run_vtm("mesh " + a + " " + b + kQuick + " -o " + dir + "/ab.mesh");
  REQUIRE_MESSAGE(r.exit_code == 0, r.out);
  // The summary per material: label, tets, volume, and the file.
  CHECK(r.out.find("material 1") != std::string::npos);
  CHECK(r.out.find("material 2") != std::string::npos);
  CHECK(r.out.find("a.off") != std::string::npos);
  CHECK(r.out.find("b.off") != std::string::npos);
  CHECK(r.out.find("Validity: ok") != std::string::npos);

  const vtm::TetMesh ab = vtm::read_mesh(dir + "/ab.mesh");
  CHECK(vtm::check_mesh(ab).empty());
  const auto figures = per_label(ab);
  REQUIRE(figures.size() == 2);
  REQUIRE(figures.count(1) == 1);
  REQUIRE(figures.count(2) == 1);
  for (int label : {1, 2}) {
    CAPTURE(label);
    CHECK(figures.at(label).volume == doctest::Approx(1.0).epsilon(0.02));
  }
  // Label 1 is the first file's box (x < 1), label 2 the second's.
  CHECK(figures.at(1).x_sum / double(figures.at(1).tets) < 1.0);
  CHECK(figures.at(2).x_sum / double(figures.at(2).tets) > 1.0);
  CHECK(triangle_refs(ab) ==
        std::set<int>{vtm::boundary_ref(1), vtm::boundary_ref(2), vtm::interface_ref(1, 2)});

  // The same run again: the same file, byte for byte.
  CHECK(run_vtm("mesh " + a + " " + b + kQuick + " -q -o " + dir + "/ab2.mesh").exit_code == 0);
  CHECK(read_file(dir + "/ab2.mesh") == read_file(dir + "/ab.mesh"));

  // The other order swaps the labels.
  REQUIRE(run_vtm("mesh " + b + " " + a + kQuick + " -q -o " + dir + "/ba.mesh").exit_code == 0);
  const auto swapped = per_label(vtm::read_mesh(dir + "/ba.mesh"));
  REQUIRE(swapped.count(1) == 1);
  CHECK(swapped.at(1).x_sum / double(swapped.at(1).tets) > 1.0);

  // The JSON report has the materials, and the other formats keep the refs.
  const auto j = run_vtm("mesh " + a + " " + b + kQuick + " -q --json - -o " + dir + "/ab.vtu");
  CHECK(j.exit_code == 0);
  CHECK(j.out.find("\"materials\": [{\"label\": 1, \"tets\": ") != std::string::npos);
  CHECK(j.out.find("{\"label\": 2, \"tets\": ") != std::string::npos);
  CHECK(per_label(vtm::read_mesh(dir + "/ab.vtu")).size() == 2);
  CHECK(run_vtm("mesh " + a + " " + b + kQuick + " -q --threads 1 --seed 3 -o " + dir + "/ab.msh")
            .exit_code == 0);
  CHECK(per_label(vtm::read_mesh(dir + "/ab.msh")).size() == 2);
}

TEST_CASE("vtm mesh with one input file is the single-surface mesh, byte for byte") {
  const std::string dir = vtm_test::temp_dir("materials_single");
  const vtm::Surface box = fixtures::two_boxes()[0];
  write_file(dir + "/box.off", off_text(box));
  REQUIRE(run_vtm("mesh " + dir + "/box.off" + kQuick + " -q -o " + dir + "/cli.mesh").exit_code ==
          0);
  vtm::Options o;
  o.vertices = 400;
  o.gradation = 0;
  o.iterations = 12;
  vtm::write_mesh(dir + "/lib.mesh", vtm::mesh(vtm::read_surface(dir + "/box.off"), o));
  CHECK(read_file(dir + "/cli.mesh") == read_file(dir + "/lib.mesh"));
  // --materials on a one-shell file: one material, labelled 1, the same
  // vertices and tets.
  REQUIRE(run_vtm("mesh --materials " + dir + "/box.off" + kQuick + " -q -o " + dir + "/one.mesh")
              .exit_code == 0);
  const vtm::TetMesh single = vtm::read_mesh(dir + "/cli.mesh"),
                     one = vtm::read_mesh(dir + "/one.mesh");
  CHECK(one.points == single.points);
  CHECK(one.tets == single.tets);
  CHECK(per_label(one).size() == 1);
  CHECK(per_label(one).count(1) == 1);
}

TEST_CASE("vtm mesh --materials: the shells of one file are the materials, in file order") {
  const std::string dir = vtm_test::temp_dir("materials_shells");
  // Three nested spheres (radii 1, 0.75, 0.5) in one file, outermost first.
  std::vector<vtm::Surface> spheres = fixtures::nested_spheres(3);
  spheres.resize(3);
  write_file(dir + "/nested.off", off_text(vtm::merge_surfaces(spheres)));
  const auto r = run_vtm("mesh --materials " + dir + "/nested.off -n 1500 -k 0 --iterations 12" +
                         " --json " + dir + "/r.json -o " + dir + "/nested.mesh");
  REQUIRE_MESSAGE(r.exit_code == 0, r.out);
  CHECK(r.out.find("material 3") != std::string::npos);
  CHECK(r.out.find("nested.off shell 3") != std::string::npos);
  CHECK(read_file(dir + "/r.json").find("\"materials\": [") != std::string::npos);

  const vtm::TetMesh m = vtm::read_mesh(dir + "/nested.mesh");
  CHECK(vtm::check_mesh(m).empty());
  const auto figures = per_label(m);
  REQUIRE(figures.size() == 3);
  // Label 1 the outer shell (between radii 1 and 0.75), 3 the inner ball.
  const double pi = std::acos(-1.0);
  const double expected[3] = {4 * pi / 3 * (1 - 0.421875), 4 * pi / 3 * (0.421875 - 0.125),
                              4 * pi / 3 * 0.125};
  for (int label = 1; label <= 3; ++label) {
    CAPTURE(label);
    REQUIRE(figures.count(label) == 1);
    // The polyhedra (1280 triangles each) hold about 1% less than the balls.
    CHECK(figures.at(label).volume == doctest::Approx(expected[label - 1]).epsilon(0.05));
  }
  CHECK(triangle_refs(m) ==
        std::set<int>{vtm::boundary_ref(1), vtm::interface_ref(1, 2), vtm::interface_ref(2, 3)});
}

TEST_CASE("vtm mesh --void removes a region from the materials") {
  const std::string dir = vtm_test::temp_dir("materials_void");
  const auto boxes = fixtures::two_boxes();
  write_file(dir + "/a.off", off_text(boxes[0]));
  write_file(dir + "/b.off", off_text(boxes[1]));
  // A ball of radius 0.3 in the middle of the first box.
  vtm::Surface hole = vtm::make_sphere(0.3, 3);
  for (size_t v = 0; v < hole.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) hole.points[3 * v + k] += 0.5;
  write_file(dir + "/hole.off", off_text(hole));
  const auto r = run_vtm("mesh " + dir + "/a.off " + dir + "/b.off --void " + dir +
                         "/hole.off -n 800 -k 0 --iterations 12 -o " + dir + "/void.mesh");
  REQUIRE_MESSAGE(r.exit_code == 0, r.out);
  const vtm::TetMesh m = vtm::read_mesh(dir + "/void.mesh");
  CHECK(vtm::check_mesh(m).empty());
  const auto figures = per_label(m);
  REQUIRE(figures.size() == 2);
  const double ball = 4 * std::acos(-1.0) / 3 * 0.027;
  CHECK(figures.at(1).volume == doctest::Approx(1.0 - ball).epsilon(0.03));
  CHECK(figures.at(2).volume == doctest::Approx(1.0).epsilon(0.02));
  // No tet inside the ball.
  for (size_t t = 0; t < m.num_tets(); ++t) {
    double c[3] = {0, 0, 0};
    for (int k = 0; k < 4; ++k)
      for (int i = 0; i < 3; ++i) c[i] += m.points[3 * size_t(m.tets[4 * t + k]) + i] / 4;
    const double d = std::sqrt((c[0] - 0.5) * (c[0] - 0.5) + (c[1] - 0.5) * (c[1] - 0.5) +
                               (c[2] - 0.5) * (c[2] - 0.5));
    if (d < 0.2) FAIL("tet " << t << " inside the void, centroid at " << d);
  }
  // A void alone with one surface: materials too (one, with a hole).
  const auto one = run_vtm("mesh " + dir + "/a.off --void " + dir + "/hole.off" + kQuick +
                           " -q -o " + dir + "/one.mesh");
  CHECK_MESSAGE(one.exit_code == 0, one.out);
}

TEST_CASE("vtm mesh with materials: refusals, and no output file") {
  const std::string dir = vtm_test::temp_dir("materials_err");
  const vtm::Surface s = vtm::make_sphere(1.0, 3);
  vtm::Surface shifted = s;
  for (size_t v = 0; v < shifted.num_vertices(); ++v) shifted.points[3 * v] += 0.8;
  write_file(dir + "/s.off", off_text(s));
  write_file(dir + "/t.off", off_text(shifted));

  // Crossing spheres: bad input (65), the message naming the files, nothing written.
  const auto crossing =
      run_vtm("mesh " + dir + "/s.off " + dir + "/t.off" + kQuick + " -o " + dir + "/x.mesh");
  CHECK(crossing.exit_code == 65);
  CHECK_MESSAGE(crossing.out.find("s.off") != std::string::npos, crossing.out);
  CHECK_MESSAGE(crossing.out.find("t.off") != std::string::npos, crossing.out);
  CHECK(vtm_test::list_dir(dir) == std::vector<std::string>{"s.off", "t.off"});
  // The same two spheres as the shells of one file.
  write_file(dir + "/st.off", off_text(vtm::merge_surfaces({s, shifted})));
  CHECK(run_vtm("mesh --materials " + dir + "/st.off" + kQuick + " -o " + dir + "/y.mesh")
            .exit_code == 65);
  CHECK(vtm_test::list_dir(dir) == std::vector<std::string>{"s.off", "st.off", "t.off"});

  // Usage errors (64): --repair with materials, --materials with two files,
  // --void without a file.
  const auto repair =
      run_vtm("mesh " + dir + "/s.off " + dir + "/t.off --repair -o " + dir + "/x.mesh");
  CHECK(repair.exit_code == 64);
  CHECK(repair.out.find("--repair") != std::string::npos);
  CHECK(run_vtm("mesh " + dir + "/s.off --void " + dir + "/t.off --repair -o " + dir + "/x.mesh")
            .exit_code == 64);
  CHECK(run_vtm("mesh --materials " + dir + "/s.off " + dir + "/t.off -o " + dir + "/x.mesh")
            .exit_code == 64);
  CHECK(run_vtm("mesh " + dir + "/s.off -o " + dir + "/x.mesh --void").exit_code == 64);
  // A material file that cannot be opened: 66.
  CHECK(run_vtm("mesh " + dir + "/s.off " + dir + "/missing.off -o " + dir + "/x.mesh").exit_code ==
        66);
  CHECK(vtm_test::list_dir(dir) == std::vector<std::string>{"s.off", "st.off", "t.off"});
  // The help tells of them.
  const auto help = run_vtm("mesh --help");
  for (const char* word : {"--materials", "--void", "MATERIAL1 MATERIAL2"})
    CHECK_MESSAGE(help.out.find(word) != std::string::npos, word);
}

TEST_CASE("vtm mesh --size LABEL=H: a target edge length per material") {
  const std::string dir = vtm_test::temp_dir("materials_sizes");
  const auto boxes = fixtures::two_boxes(3);
  const std::string a = dir + "/a.off", b = dir + "/b.off";
  write_file(a, off_text(boxes[0]));
  write_file(b, off_text(boxes[1]));
  // Both sized: the count follows from the sizes (-n is ignored), the
  // second box's tets finer.
  const auto r =
      run_vtm("mesh " + a + " " + b + " -n 100 --iterations 12 --size 1=0.2 --size 2=0.14 -q -o " +
              dir + "/s.mesh");
  REQUIRE_MESSAGE(r.exit_code == 0, r.out);
  const auto f = per_label(vtm::read_mesh(dir + "/s.mesh"));
  REQUIRE(f.size() == 2);
  // Tets per unit volume go as 1 / H^3: (0.2 / 0.14)^3 = 2.9.
  CHECK(double(f.at(2).tets) / double(f.at(1).tets) == doctest::Approx(2.9).epsilon(0.2));
  // One file with a size: its edge length.
  CHECK(
      run_vtm("mesh " + a + " --size 1=0.2 --iterations 12 -q -o " + dir + "/one.mesh").exit_code ==
      0);
  for (const char* bad : {"--size 0=0.1", "--size 1=-2", "--size x", "--size 1=0.1 --size 3=0.1"}) {
    CAPTURE(bad);
    const auto e = run_vtm("mesh " + a + " " + b + " " + bad + " -q -o " + dir + "/bad.mesh");
    CHECK(e.exit_code == 64);
  }
}
