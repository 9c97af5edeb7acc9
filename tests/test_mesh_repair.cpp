// vtm::mesh with Options::repair (issue 17) on the imperfect surfaces of the
// issue: each gives a valid mesh on budget with no sliver, of the volume of
// {w >= 1/2}; deterministic on any thread count; a valid input meshed bit
// for bit as without the option; refusals say what and hint at the option;
// and the CLI's --repair.
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "mesh_fixtures.h"
#include "vtm.h"
#include "vtm/report/quality.h"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr size_t kVertices = 1500;

vtm::Surface translated(vtm::Surface s, double dx) {
  for (size_t i = 0; i < s.num_vertices(); ++i) s.points[3 * i] += dx;
  return s;
}

vtm::Options repair_options(size_t n = kVertices) {
  vtm::Options o;
  o.vertices = n;
  o.repair = true;
  return o;
}

// Meshes s with --repair and checks the guarantees that hold for every
// input: valid, within 1% of the budget, no tet below radius ratio 0.25;
// and its volume within `tolerance` of `volume`.
vtm::TetMesh check_repaired(const vtm::Surface& s, double volume, double tolerance,
                            vtm::MeshInfo* info_out = nullptr) {
  vtm::MeshInfo info;
  const vtm::TetMesh m = vtm::mesh(s, repair_options(), &info);
  const vtm::QualityReport q = vtm::quality_report(m);
  for (const std::string& p : q.problems) MESSAGE(p);
  CHECK(q.problems.empty());
  CHECK(std::abs(double(m.num_vertices()) - double(kVertices)) <= 0.01 * kVertices);
  CHECK(q.radius_ratio_min >= 0.25);
  CHECK(q.volume == doctest::Approx(volume).epsilon(tolerance));
  MESSAGE("vertices " << m.num_vertices() << ", rr min " << q.radius_ratio_min << " mean "
                      << q.radius_ratio_mean << ", volume " << q.volume << " for " << volume);
  // The report says the surface was refused as it is, then repaired.
  REQUIRE(info.repairs.size() >= 2);
  CHECK(info.repairs[0].find("refused as it is") == 0);
  if (info_out) *info_out = info;
  return m;
}

// The signed volume a closed, outward surface encloses.
double enclosed_volume(const vtm::Surface& s) {
  double v = 0;
  for (size_t t = 0; t < s.num_triangles(); ++t) {
    const double* a = &s.points[3 * s.triangles[3 * t]];
    const double* b = &s.points[3 * s.triangles[3 * t + 1]];
    const double* c = &s.points[3 * s.triangles[3 * t + 2]];
    v += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
          a[2] * (b[0] * c[1] - b[1] * c[0])) /
         6;
  }
  return v;
}

}  // namespace

TEST_CASE("repair: two overlapping spheres mesh as their union") {
  const vtm::Surface a = vtm::make_sphere(1.0, 4);
  const double d = 1.2;
  // The union of two unit balls d apart, less the lens they share.
  const double lens = kPi * (4 + d) * (2 - d) * (2 - d) / 12;
  const double exact = 2 * 4 * kPi / 3 - lens;
  check_repaired(vtm::merge_surfaces({a, translated(a, d)}), exact, 0.02);
}

TEST_CASE("repair: a cube with one face missing is closed over") {
  vtm::MeshInfo info;
  const vtm::TetMesh m = check_repaired(vtm_test::cube_without_face_x1(8), 1.0, 0.02, &info);
  CHECK(info.repairs[1].find("1 holes capped") != std::string::npos);
  // The open side is spanned flat: no vertex beyond x = 1 by more than the
  // volume fit moves one (a cap 8.8% out, before a fix, failed here).
  double xmax = 0;
  for (size_t v = 0; v < m.num_vertices(); ++v) xmax = std::max(xmax, m.points[3 * v]);
  CHECK(xmax <= 1.01);
}

TEST_CASE("repair: a sphere with a repeated inward patch, two tets sharing a vertex") {
  vtm::Surface sphere = vtm::make_sphere(1.0, 4);
  const size_t n = sphere.num_triangles();
  for (size_t t = 0; t < n / 10; ++t) {
    const uint32_t* v = &sphere.triangles[3 * t];
    sphere.triangles.insert(sphere.triangles.end(), {v[0], v[2], v[1]});
  }
  // The volume of the closed polyhedron, which the mesh fits.
  check_repaired(sphere, enclosed_volume(vtm::make_sphere(1.0, 4)), 0.02);

  vtm::Surface bowtie;  // the non-manifold vertex (0, 0, 0)
  bowtie.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1};
  bowtie.triangles = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3, 0, 4, 5, 0, 6, 4, 0, 5, 6, 4, 6, 5};
  check_repaired(bowtie, 2.0 / 6.0, 0.02);
}

TEST_CASE("repair: a torus whose tube passes through itself") {
  const double R = 0.3, r = 0.5;
  check_repaired(vtm_test::any_torus(R, r, 96, 48), vtm_test::spindle_torus_solid(R, r), 0.03);
}

TEST_CASE("repair: deterministic on any thread count") {
  const vtm::Surface a = vtm::make_sphere(1.0, 3);
  const vtm::Surface s = vtm::merge_surfaces({a, translated(a, 1.2)});
  vtm::Options o = repair_options(600);
  o.threads = 1;
  const vtm::TetMesh one = vtm::mesh(s, o);
  for (int threads : {2, 3}) {
    o.threads = threads;
    const vtm::TetMesh other = vtm::mesh(s, o);
    CHECK(other.points == one.points);
    CHECK(other.tets == one.tets);
  }
}

TEST_CASE("repair: a valid surface is meshed as without the option, bit for bit") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 64, 24);
  vtm::Options plain;
  plain.vertices = 800;
  vtm::Options with = plain;
  with.repair = true;
  const vtm::TetMesh a = vtm::mesh(torus, plain), b = vtm::mesh(torus, with);
  CHECK(a.points == b.points);
  CHECK(a.tets == b.tets);
  CHECK(a.triangles == b.triangles);
}

TEST_CASE("repair: refusals name the problem; without the option they hint at it") {
  const vtm::Surface open = vtm_test::cube_without_face_x1(4);
  try {
    vtm::mesh(open, [] {
      vtm::Options o;
      o.vertices = 300;
      return o;
    }());
    FAIL("an open surface was meshed without --repair");
  } catch (const vtm::Error& e) {
    CHECK(e.code() == vtm::Error::Code::BadInput);
    const std::string what = e.what();
    CHECK(what.find("open boundary") != std::string::npos);
    CHECK(what.find("--repair") != std::string::npos);
  }
  // An open sheet (one square) has no inside: w < 1/2 everywhere.
  vtm::Surface sheet;
  sheet.points = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  sheet.triangles = {0, 1, 2, 0, 2, 3};
  try {
    vtm::mesh(sheet, repair_options(300));
    FAIL("an open sheet was meshed");
  } catch (const vtm::Error& e) {
    CHECK(e.code() == vtm::Error::Code::BadInput);
    const std::string what = e.what();
    CHECK(what.find("no inside") != std::string::npos);
  }
  // A bad index is refused as before, with or without the option.
  vtm::Surface bad = vtm::make_sphere(1.0, 1);
  bad.triangles[5] = 1000;
  CHECK_THROWS_AS(vtm::mesh(bad, repair_options(300)), vtm::Error);
}

TEST_CASE("repair: vtm mesh --repair") {
  const std::string dir = vtm_test::temp_dir("mesh_repair");
  const std::string open = dir + "/open.off", out = dir + "/open.mesh";
  const vtm::Surface s = vtm_test::cube_without_face_x1(4);
  std::string text =
      "OFF\n" + std::to_string(s.num_vertices()) + " " + std::to_string(s.num_triangles()) + " 0\n";
  for (size_t v = 0; v < s.num_vertices(); ++v)
    text += std::to_string(s.points[3 * v]) + " " + std::to_string(s.points[3 * v + 1]) + " " +
            std::to_string(s.points[3 * v + 2]) + "\n";
  for (size_t t = 0; t < s.num_triangles(); ++t)
    text += "3 " + std::to_string(s.triangles[3 * t]) + " " +
            std::to_string(s.triangles[3 * t + 1]) + " " + std::to_string(s.triangles[3 * t + 2]) +
            "\n";
  vtm_test::write_file(open, text);
  vtm_test::RunResult r = vtm_test::run_vtm("mesh " + open + " -n 400 -o " + out);
  CHECK(r.exit_code == 65);
  CHECK_MESSAGE(r.out.find("--repair") != std::string::npos, r.out);
  CHECK(vtm_test::list_dir(dir) == std::vector<std::string>{"open.off"});
  r = vtm_test::run_vtm("mesh " + open + " --repair -n 400 -o " + out);
  CHECK_MESSAGE(r.exit_code == 0, r.out);
  CHECK(r.out.find("input repair: refused as it is (open boundary") != std::string::npos);
  CHECK(r.out.find("Validity: ok") != std::string::npos);
  // An open sheet: exit 65, no output.
  const std::string sheet = dir + "/sheet.off", sheet_out = dir + "/sheet.mesh";
  vtm_test::write_file(sheet, "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
  r = vtm_test::run_vtm("mesh " + sheet + " --repair -n 400 -o " + sheet_out);
  CHECK(r.exit_code == 65);
  CHECK_MESSAGE(r.out.find("no inside") != std::string::npos, r.out);
  CHECK(vtm_test::read_file(sheet_out).empty());
}
