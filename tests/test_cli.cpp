// The command-line program: dispatch, exit codes, `vtm delaunay` input and
// output, and the promise never to leave a partial output file.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <sstream>
#include <vector>

#include "cli_run.h"
#include "delaunay/predicates.h"

using vtm_test::run_vtm;

TEST_CASE("help, version and usage errors") {
  auto help = run_vtm("--help");
  CHECK(help.exit_code == 0);
  CHECK(help.out.find("delaunay") != std::string::npos);
  auto version = run_vtm("--version");
  CHECK(version.exit_code == 0);
  CHECK(version.out.rfind("vtm ", 0) == 0);
  CHECK(run_vtm("").exit_code == 64);
  CHECK(run_vtm("frobnicate").exit_code == 64);
  CHECK(run_vtm("delaunay").exit_code == 64);
  CHECK(run_vtm("delaunay --no-such-option x.xyz").exit_code == 64);
  CHECK(run_vtm("delaunay a.xyz b.xyz").exit_code == 64);
  CHECK(run_vtm("delaunay a.xyz --seed banana").exit_code == 64);
}

namespace {

struct Medit {
  std::vector<double> xyz;
  std::vector<int> tets;  // 1-based as in the file
};

Medit parse_medit(const std::string& text) {
  Medit m;
  std::istringstream in(text);
  std::string word;
  while (in >> word) {
    if (word == "Vertices") {
      size_t n;
      in >> n;
      m.xyz.resize(3 * n);
      for (size_t i = 0; i < n; ++i) {
        int ref;
        in >> m.xyz[3 * i] >> m.xyz[3 * i + 1] >> m.xyz[3 * i + 2] >> ref;
      }
    } else if (word == "Tetrahedra") {
      size_t n;
      in >> n;
      m.tets.resize(4 * n);
      for (size_t i = 0; i < n; ++i) {
        int ref;
        in >> m.tets[4 * i] >> m.tets[4 * i + 1] >> m.tets[4 * i + 2] >> m.tets[4 * i + 3] >> ref;
      }
    }
  }
  return m;
}

}  // namespace

TEST_CASE("vtm delaunay writes a Medit mesh in input order, duplicates kept, tets positive") {
  const std::string dir = vtm_test::temp_dir("cli");
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> pts;
  std::ostringstream text;
  text.precision(17);
  text << "# a comment line\n";
  for (int i = 0; i < 500; ++i) {
    double p[3] = {u(rng), u(rng), u(rng)};
    pts.insert(pts.end(), p, p + 3);
    text << p[0] << " " << p[1] << " " << p[2] << "\n";
    if (i % 50 == 0) {  // a duplicate of this point, later in the file
      pts.insert(pts.end(), p, p + 3);
      text << "\n" << p[0] << "\t" << p[1] << " " << p[2] << "  # twin\n";
    }
  }
  vtm_test::write_file(dir + "/p.xyz", text.str());
  auto r = run_vtm(dir + "/p.xyz -o " + dir + "/p.mesh");
  CHECK(r.exit_code == 64);  // the sub-command is missing: "p.xyz" is no command
  r = run_vtm("delaunay " + dir + "/p.xyz -o " + dir + "/p.mesh");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("10 duplicates") != std::string::npos);
  Medit m = parse_medit(vtm_test::read_file(dir + "/p.mesh"));
  REQUIRE(m.xyz.size() == pts.size());
  for (size_t i = 0; i < pts.size(); ++i) CHECK(m.xyz[i] == pts[i]);  // %.17g round-trips
  REQUIRE(!m.tets.empty());
  std::vector<int> used(pts.size() / 3, 0);
  for (size_t t = 0; t < m.tets.size(); t += 4) {
    const double* q[4];
    for (int k = 0; k < 4; ++k) {
      REQUIRE(m.tets[t + k] >= 1);
      REQUIRE(size_t(m.tets[t + k]) <= pts.size() / 3);
      q[k] = &m.xyz[3 * (m.tets[t + k] - 1)];
      used[m.tets[t + k] - 1] = 1;
    }
    CHECK(vtm_delaunay::orient3d(q[0], q[1], q[2], q[3]) > 0);
  }
  // The duplicates (the second copy of each twin) are the unused vertices.
  size_t unused = 0;
  for (int x : used) unused += !x;
  CHECK(unused == 10);
  // Without -o: counts and time.
  r = run_vtm("delaunay " + dir + "/p.xyz");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("tetrahedra") != std::string::npos);
}

TEST_CASE("vtm delaunay reads TetGen .node files") {
  const std::string dir = vtm_test::temp_dir("node");
  vtm_test::write_file(dir + "/c.node",
                       "# cube corners\n8 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 1 1 0\n"
                       "5 0 0 1\n6 1 0 1\n7 0 1 1\n8 1 1 1\n");
  auto r = run_vtm("delaunay " + dir + "/c.node -o " + dir + "/c.mesh");
  REQUIRE(r.exit_code == 0);
  Medit m = parse_medit(vtm_test::read_file(dir + "/c.mesh"));
  CHECK(m.xyz.size() == 24);
  // The cube's corners are cospherical: the perturbation still gives a
  // valid tetrahedralization of total volume 1.
  double volume = 0;
  for (size_t t = 0; t < m.tets.size(); t += 4) {
    const double* a = &m.xyz[3 * (m.tets[t] - 1)];
    double e[3][3];
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) e[k][c] = m.xyz[3 * (m.tets[t + k + 1] - 1) + c] - a[c];
    volume += (e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
               e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
               e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0])) /
              6;
  }
  CHECK(volume == doctest::Approx(1.0));
  vtm_test::write_file(dir + "/bad.node", "3 3 0 0\n1 0 0 0\n2 1 0 0\n");
  r = run_vtm("delaunay " + dir + "/bad.node");
  CHECK(r.exit_code == 65);
  CHECK(r.out.find("ends after 2 of 3 points") != std::string::npos);
  vtm_test::write_file(dir + "/huge.node", "99999999 3 0 0\n1 0 0 0\n");
  r = run_vtm("delaunay " + dir + "/huge.node");
  CHECK(r.exit_code == 65);
}

TEST_CASE("bad input: file and line, exit 65; missing file 66; unwritable output 73") {
  const std::string dir = vtm_test::temp_dir("bad");
  vtm_test::write_file(dir + "/a.xyz", "0 0 0\n1 0 0\n0 1 zero\n");
  auto r = run_vtm("delaunay " + dir + "/a.xyz");
  CHECK(r.exit_code == 65);
  CHECK(r.out.find("a.xyz:3:") != std::string::npos);
  vtm_test::write_file(dir + "/b.xyz", "0 0 0\n1 0\n");
  r = run_vtm("delaunay " + dir + "/b.xyz");
  CHECK(r.exit_code == 65);
  CHECK(r.out.find("b.xyz:2:") != std::string::npos);
  vtm_test::write_file(dir + "/c.xyz", "0 0 0\n1 0 0\n0 1 0\nnan 0 1\n");
  r = run_vtm("delaunay " + dir + "/c.xyz");
  CHECK(r.exit_code == 65);
  CHECK(r.out.find("c.xyz:4:") != std::string::npos);
  vtm_test::write_file(dir + "/flat.xyz", "0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 3 0\n");
  r = run_vtm("delaunay " + dir + "/flat.xyz");
  CHECK(r.exit_code == 65);
  CHECK(r.out.find("coplanar") != std::string::npos);
  vtm_test::write_file(dir + "/few.xyz", "0 0 0\n1 0 0\n0 0 0\n");
  r = run_vtm("delaunay " + dir + "/few.xyz");
  CHECK(r.exit_code == 65);
  CHECK(r.out.find("fewer than 4 distinct") != std::string::npos);
  vtm_test::write_file(dir + "/empty.xyz", "");
  CHECK(run_vtm("delaunay " + dir + "/empty.xyz").exit_code == 65);
  CHECK(run_vtm("delaunay " + dir + "/does-not-exist.xyz").exit_code == 66);

  vtm_test::write_file(dir + "/ok.xyz", "0 0 0\n1 0 0\n0 1 0\n0 0 1\n");
  r = run_vtm("delaunay " + dir + "/ok.xyz -o " + dir + "/no-such-dir/x.mesh");
  CHECK(r.exit_code == 73);

  // A failing run never replaces a good output file.
  REQUIRE(run_vtm("delaunay " + dir + "/ok.xyz -o " + dir + "/good.mesh").exit_code == 0);
  const std::string good = vtm_test::read_file(dir + "/good.mesh");
  CHECK(run_vtm("delaunay " + dir + "/a.xyz -o " + dir + "/good.mesh").exit_code == 65);
  CHECK(vtm_test::read_file(dir + "/good.mesh") == good);
}
