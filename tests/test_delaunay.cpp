// Tests of the 3D Delaunay kernel (delaunay/delaunay.h).
//
//  - General position: the finite tets equal CGAL's Delaunay_triangulation_3
//    (Epick) as sets of sorted index tuples, after build(), rebuild() and
//    insert().
//  - Degenerate inputs (grids, lattice spheres, coplanar layers, coplanar hull
//    points, duplicates): the exact validity checker of delaunay_check.h, in
//    several insertion orders and seeds; the tets as coordinate tuples do not
//    depend on the order.
//  - Debug mode, errors, and the small API.
//
// On failure the point set is written to /tmp/vtm_delaunay_fail_<name>.xyz.
// A watchdog (VTM_TEST_TIMEOUT seconds, default 300) ends a hanging run.
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/convex_hull_3.h>
#include <doctest/doctest.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "delaunay/delaunay.h"
#include "delaunay/predicates.h"
#include "tests/delaunay_check.h"

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

namespace {

#if defined(__unix__) || defined(__APPLE__)
// Watchdog: a kernel that loops forever makes the binary die by SIGALRM
// instead of hanging the test run. VTM_TEST_TIMEOUT=seconds (0 = none);
// default 300 s, five times the expected run time.
const bool watchdog_armed = [] {
  const char* env = std::getenv("VTM_TEST_TIMEOUT");
  unsigned seconds = env ? unsigned(std::strtoul(env, nullptr, 10)) : 300u;
  if (seconds > 0) alarm(seconds);
  return true;
}();
#endif

using dcheck::npoints;
using dcheck::Points;
using vtm_delaunay::Delaunay;
using vtm_delaunay::Error;
using vtm_delaunay::kInfinite;
using vtm_delaunay::kNone;
using vtm_delaunay::Options;

// Each vertex's neighbours along the edges of the finite tets: the vertex
// graph computed the slow, obvious way.
std::vector<std::set<uint32_t>> edges_of_finite_tets(const Delaunay& D) {
  std::vector<std::set<uint32_t>> edges(D.num_vertices());
  const std::vector<uint32_t> tets = D.finite_tets();
  for (size_t t = 0; t < tets.size(); t += 4)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        if (i != j) edges[tets[t + i]].insert(tets[t + j]);
  return edges;
}

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using CPoint = K::Point_3;
using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::size_t, K>;
using Cb = CGAL::Delaunay_triangulation_cell_base_3<K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using CgalDT = CGAL::Delaunay_triangulation_3<K, Tds>;

CPoint cp(const double* p) { return CPoint(p[0], p[1], p[2]); }

// CGAL's exact predicates as an independent oracle for the checker.
int cgal_orient(const double* a, const double* b, const double* c, const double* d) {
  return int(CGAL::orientation(cp(a), cp(b), cp(c), cp(d)));
}
int cgal_insphere(const double* a, const double* b, const double* c, const double* d,
                  const double* e) {
  return int(CGAL::side_of_oriented_sphere(cp(a), cp(b), cp(c), cp(d), cp(e)));
}

// Index of the first point equal to each point.
std::vector<uint32_t> first_occurrence(const Points& p) {
  size_t n = npoints(p);
  std::vector<uint32_t> idx(n), first(n);
  for (uint32_t i = 0; i < n; ++i) idx[i] = i;
  auto key = [&](uint32_t i) { return std::make_tuple(p[3 * i], p[3 * i + 1], p[3 * i + 2]); };
  std::sort(idx.begin(), idx.end(),
            [&](uint32_t a, uint32_t b) { return key(a) < key(b) || (key(a) == key(b) && a < b); });
  for (size_t i = 0; i < n; ++i)
    first[idx[i]] = (i > 0 && key(idx[i]) == key(idx[i - 1])) ? first[idx[i - 1]] : idx[i];
  return first;
}

// CGAL's finite cells as sorted tuples of (first-occurrence) input indices.
std::vector<std::array<uint32_t, 4>> cgal_tets(const Points& p) {
  size_t n = npoints(p);
  std::vector<std::pair<CPoint, std::size_t>> in(n);
  for (size_t i = 0; i < n; ++i) in[i] = {cp(&p[3 * i]), i};
  CgalDT T(in.begin(), in.end());
  std::vector<uint32_t> first = first_occurrence(p);
  std::vector<std::array<uint32_t, 4>> out;
  out.reserve(T.number_of_finite_cells());
  for (auto c = T.finite_cells_begin(); c != T.finite_cells_end(); ++c) {
    std::array<uint32_t, 4> t;
    for (int k = 0; k < 4; ++k) t[k] = first[c->vertex(k)->info()];
    std::sort(t.begin(), t.end());
    out.push_back(t);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// 6 * volume of the convex hull of p (CGAL::convex_hull_3), exactly, in units
// of 2^(3E) with E = dcheck::min_exponent(p).
mpz_class hull_six_volume(const Points& p) {
  size_t n = npoints(p);
  std::vector<CPoint> pts(n);
  for (size_t i = 0; i < n; ++i) pts[i] = cp(&p[3 * i]);
  CGAL::Surface_mesh<CPoint> sm;
  CGAL::convex_hull_3(pts.begin(), pts.end(), sm);
  int E = dcheck::min_exponent(p.data(), n);
  mpz_class zero[3] = {0, 0, 0};
  mpz_class sum = 0;
  for (auto f : sm.faces()) {
    std::vector<std::array<mpz_class, 3>> q;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      const CPoint& P = sm.point(v);
      q.push_back({dcheck::scaled(P.x(), E), dcheck::scaled(P.y(), E), dcheck::scaled(P.z(), E)});
    }
    for (size_t k = 1; k + 1 < q.size(); ++k)
      sum += dcheck::six_volume(zero, q[0].data(), q[k].data(), q[k + 1].data());
  }
  return abs(sum);
}

std::string fail_path(const std::string& name) {
  std::string s = "/tmp/vtm_delaunay_fail_";
  for (char c : name) s += (std::isalnum((unsigned char)c) || c == '.' || c == '-') ? c : '_';
  return s + ".xyz";
}

void dump(const std::string& name, const Points& p) {
  dcheck::write_points(fail_path(name), p.data(), npoints(p));
  MESSAGE("point set written to " << fail_path(name));
}

// Builds, catching exceptions into a test failure. Returns false if it threw.
bool build_ok(Delaunay& D, const Points& p, const std::string& name, const Options& o = {}) {
  try {
    D.build(p.data(), npoints(p), o);
    return true;
  } catch (const std::exception& e) {
    FAIL_CHECK(name << ": build threw: " << e.what());
    dump(name, p);
    return false;
  }
}

// Validates D (built from p) with the exact checker and the CGAL oracle.
bool valid(const Delaunay& D, const Points& p, const std::string& name,
           const mpz_class* six_volume = nullptr, dcheck::CheckStats* st = nullptr) {
  dcheck::CheckOptions o;
  o.expected_six_volume = six_volume;
  o.orient2 = cgal_orient;
  o.insphere2 = cgal_insphere;
  std::string err = dcheck::validate(D, p.data(), npoints(p), o, st);
  if (!err.empty()) {
    FAIL_CHECK(name << ": " << err);
    dump(name, p);
    return false;
  }
  return true;
}

// Compares D's finite tets with CGAL's on p (general position only).
bool same_as_cgal(const Delaunay& D, const Points& p, const std::string& name) {
  auto mine = dcheck::index_tets(D);
  auto ref = cgal_tets(p);
  if (mine == ref) return true;
  std::vector<std::array<uint32_t, 4>> only_mine, only_cgal;
  std::set_difference(mine.begin(), mine.end(), ref.begin(), ref.end(),
                      std::back_inserter(only_mine));
  std::set_difference(ref.begin(), ref.end(), mine.begin(), mine.end(),
                      std::back_inserter(only_cgal));
  std::string ex;
  if (!only_mine.empty())
    ex = " e.g. vtm has (" + std::to_string(only_mine[0][0]) + "," +
         std::to_string(only_mine[0][1]) + "," + std::to_string(only_mine[0][2]) + "," +
         std::to_string(only_mine[0][3]) + ")";
  FAIL_CHECK(name << ": tets differ from CGAL: vtm " << mine.size() << ", CGAL " << ref.size()
                  << ", only in vtm " << only_mine.size() << ", only in CGAL " << only_cgal.size()
                  << ex);
  dump(name, p);
  return false;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Points moved(const Points& p, double amplitude, uint64_t seed) {
  dcheck::Rng rng(seed);
  Points q = p;
  for (double& x : q) x += rng.uniform(-amplitude, amplitude);
  return q;
}

// 6 (n-1)^3: the exact six-volume of the integer grid {0..n-1}^3 (E = 0).
mpz_class grid_six_volume(int n) { return mpz_class(6) * (n - 1) * (n - 1) * (n - 1); }

}  // namespace

// ===========================================================================
// 1. General position: same tets as CGAL.
TEST_CASE("general position: build equals CGAL") {
  struct Dist {
    const char* name;
    Points (*gen)(size_t, uint64_t);
  };
  Dist dists[] = {
      {"cube", [](size_t n, uint64_t s) { return dcheck::gen_cube(n, s); }},
      {"ball", [](size_t n, uint64_t s) { return dcheck::gen_ball(n, s); }},
      {"clusters", [](size_t n, uint64_t s) { return dcheck::gen_clusters(n, s); }},
      {"near_sphere", [](size_t n, uint64_t s) { return dcheck::gen_near_sphere(n, s); }},
  };
  for (const Dist& d : dists) {
    for (size_t n : {size_t(10), size_t(100), size_t(1000), size_t(10000), size_t(100000)}) {
      if (n == 100000 && std::string(d.name) != "cube" && std::string(d.name) != "ball") continue;
      std::string name = std::string(d.name) + "_" + std::to_string(n);
      CAPTURE(name);
      Points p = d.gen(n, 1000 + n);
      Delaunay D;
      if (!build_ok(D, p, name)) continue;
      dcheck::CheckStats st;
      if (n <= 10000) {
        valid(D, p, name, nullptr, &st);
        CHECK(st.cospherical_facets == 0);
      } else {
        CHECK_MESSAGE(D.check().empty(), name << ": " << D.check());
      }
      same_as_cgal(D, p, name);
    }
  }
}

TEST_CASE("general position: scales, offsets and near-degenerate jitter equal CGAL") {
  Points base = dcheck::gen_cube(3000, 77);
  struct Variant {
    const char* name;
    double scale, offset;
  };
  for (Variant v : {Variant{"tiny_1e-20", 1e-20, 0.0}, Variant{"huge_1e20", 1e20, 0.0},
                    Variant{"offset_1e6", 1.0, 1e6}, Variant{"offset_-1e4", 1.0, -1e4}}) {
    CAPTURE(v.name);
    Points p = base;
    for (double& x : p) x = x * v.scale + v.offset;
    Delaunay D;
    if (!build_ok(D, p, v.name)) continue;
    dcheck::CheckStats st;
    valid(D, p, v.name, nullptr, &st);
    if (st.cospherical_facets == 0) same_as_cgal(D, p, v.name);
  }
  // A 10^3 grid jittered by ~1e-12: nearly cospherical everywhere, stresses
  // the exact stages of the predicates.
  Points g = dcheck::gen_grid(10);
  dcheck::Rng rng(5);
  for (double& x : g) x += rng.uniform(-1e-12, 1e-12);
  g = dcheck::shuffled(g, 3);
  Delaunay D;
  if (build_ok(D, g, "grid10_jitter1e-12")) {
    dcheck::CheckStats st;
    if (valid(D, g, "grid10_jitter1e-12", nullptr, &st)) {
      MESSAGE("jittered grid: cospherical interior facets " << st.cospherical_facets);
      if (st.cospherical_facets == 0) same_as_cgal(D, g, "grid10_jitter1e-12");
    }
  }
}

TEST_CASE("general position: Options::seed does not change the tets") {
  Points p = dcheck::gen_ball(5000, 11);
  Delaunay A;
  REQUIRE(build_ok(A, p, "ball5000"));
  auto ref = dcheck::index_tets(A);
  for (uint64_t seed : {1ull, 2ull, 12345678901ull}) {
    Options o;
    o.seed = seed;
    Delaunay B;
    REQUIRE(build_ok(B, p, "ball5000_seed", o));
    CHECK(dcheck::index_tets(B) == ref);
    CHECK(B.check().empty());
  }
}

TEST_CASE("general position: rebuild equals CGAL") {
  const size_t n = 10000;
  Points p = dcheck::gen_cube(n, 21);
  Delaunay D;
  REQUIRE(build_ok(D, p, "rebuild_base"));
  REQUIRE(same_as_cgal(D, p, "rebuild_base"));
  double spacing = std::cbrt(1.0 / n);
  // Small moves (1% of the spacing), several times in a row.
  Points q = p;
  for (int round = 0; round < 3; ++round) {
    q = moved(q, 0.01 * spacing, 100 + round);
    std::string name = "rebuild_small_" + std::to_string(round);
    D.rebuild(q.data());
    valid(D, q, name);
    same_as_cgal(D, q, name);
  }
  // Large moves: a completely different point set of the same size.
  Points r = dcheck::gen_ball(n, 22);
  D.rebuild(r.data());
  valid(D, r, "rebuild_to_ball");
  same_as_cgal(D, r, "rebuild_to_ball");
  // Same points again.
  D.rebuild(r.data());
  valid(D, r, "rebuild_same");
  same_as_cgal(D, r, "rebuild_same");
  // Clusters: many more or fewer tets per point.
  Points c = dcheck::gen_clusters(n, 23, 3, 0.001);
  D.rebuild(c.data());
  valid(D, c, "rebuild_to_clusters");
  same_as_cgal(D, c, "rebuild_to_clusters");
  // Degenerate after general: a 10x10x100 grid has n = 10^4 points.
  Points g;
  for (int k = 0; k < 100; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 10; ++i) g.insert(g.end(), {double(i), double(j), double(k)});
  g = dcheck::shuffled(g, 5);
  D.rebuild(g.data());
  mpz_class vol = mpz_class(6) * 9 * 9 * 99;
  valid(D, g, "rebuild_to_grid", &vol);
  // And back.
  D.rebuild(p.data());
  valid(D, p, "rebuild_back");
  same_as_cgal(D, p, "rebuild_back");
}

TEST_CASE("general position: rebuild with duplicates appearing and vanishing") {
  Points p = dcheck::gen_cube(500, 31);
  Delaunay D;
  REQUIRE(build_ok(D, p, "rebuild_dup_base"));
  Points q = p;
  for (size_t i = 1; i < 500; i += 7)  // point i moves onto point i-1
    for (int k = 0; k < 3; ++k) q[3 * i + k] = q[3 * (i - 1) + k];
  D.rebuild(q.data());
  valid(D, q, "rebuild_dup");
  same_as_cgal(D, q, "rebuild_dup");
  D.rebuild(p.data());
  valid(D, p, "rebuild_dup_back");
  same_as_cgal(D, p, "rebuild_dup_back");
}

TEST_CASE("general position: build, insert and rebuild reuse one object") {
  Delaunay D;
  Points a = dcheck::gen_cube(5000, 51);
  REQUIRE(build_ok(D, a, "reuse_a"));
  Points b = dcheck::gen_ball(200, 52);
  REQUIRE(build_ok(D, b, "reuse_b"));  // smaller after larger
  valid(D, b, "reuse_b");
  same_as_cgal(D, b, "reuse_b");
  // insert, then rebuild with n + inserted points.
  dcheck::Rng rng(53);
  for (int i = 0; i < 50; ++i) {
    double q[3] = {rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5)};
    D.insert(q);
    b.insert(b.end(), q, q + 3);
  }
  valid(D, b, "reuse_b_insert");
  same_as_cgal(D, b, "reuse_b_insert");
  Points c = moved(b, 0.05, 54);
  D.rebuild(c.data());
  valid(D, c, "reuse_rebuild_after_insert");
  same_as_cgal(D, c, "reuse_rebuild_after_insert");
  // insert after rebuild.
  for (int i = 0; i < 50; ++i) {
    double q[3] = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    D.insert(q);
    c.insert(c.end(), q, q + 3);
  }
  valid(D, c, "reuse_insert_after_rebuild");
  same_as_cgal(D, c, "reuse_insert_after_rebuild");
  // A degenerate set in the same object, then larger again.
  Points g = dcheck::gen_grid(6);
  REQUIRE(build_ok(D, g, "reuse_grid"));
  mpz_class vol = grid_six_volume(6);
  valid(D, g, "reuse_grid", &vol);
  REQUIRE(build_ok(D, a, "reuse_a_again"));
  valid(D, a, "reuse_a_again");
  same_as_cgal(D, a, "reuse_a_again");
}

TEST_CASE("general position: insert equals CGAL") {
  Points p = dcheck::gen_cube(1000, 41);
  Delaunay D;
  REQUIRE(build_ok(D, p, "insert_base"));
  dcheck::Rng rng(42);
  // Inside and outside the current hull.
  for (int i = 0; i < 600; ++i) {
    double q[3] = {rng.uniform(-0.5, 1.5), rng.uniform(-0.5, 1.5), rng.uniform(-0.5, 1.5)};
    if (i % 3 == 0)
      for (double& x : q) x = rng.uniform();
    uint32_t expect = uint32_t(npoints(p));
    uint32_t got = D.insert(q);
    CHECK(got == expect);
    p.insert(p.end(), q, q + 3);
    if (i % 150 == 149) {
      std::string name = "insert_" + std::to_string(i);
      valid(D, p, name);
      same_as_cgal(D, p, name);
    }
  }
  // Duplicates of existing points, including of inserted ones.
  for (uint32_t v : {0u, 17u, 999u, 1000u, 1599u}) {
    double q[3] = {p[3 * v], p[3 * v + 1], p[3 * v + 2]};
    uint32_t got = D.insert(q);
    CHECK(got == npoints(p));
    p.insert(p.end(), q, q + 3);
    CHECK(D.duplicate_of(got) == v);
    CHECK(D.vertex_tet(got) == kNone);
  }
  CHECK(D.num_duplicates() == 5);
  valid(D, p, "insert_dups");
  same_as_cgal(D, p, "insert_dups");
  // A far point makes most hull facets visible.
  double far[3] = {1e3, -2e3, 5e2};
  D.insert(far);
  p.insert(p.end(), far, far + 3);
  valid(D, p, "insert_far");
  same_as_cgal(D, p, "insert_far");
}

// ===========================================================================
// 2. Degenerate sets.
namespace {

struct DegenerateSet {
  std::string name;
  Points points;
  mpz_class six_volume;  // exact, units 2^(3E)
  int orders;            // number of insertion orders to try
};

TEST_CASE("general position: a cavity with thousands of vertices equals CGAL") {
  // 3000 points near a sphere, then its centre: every circumsphere holds
  // the centre, so the cavity has all 3000 vertices, more than the kernel's
  // edge table takes (it pairs such cavities by sorting instead).
  Points p;
  dcheck::Rng rng(77);
  while (npoints(p) < 3000) {
    double q[3] = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const double r = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    if (r < 0.1 || r > 1) continue;
    for (double& x : q) x /= r;
    p.insert(p.end(), q, q + 3);
  }
  Delaunay D;
  REQUIRE(build_ok(D, p, "big_cavity_base"));
  const double centre[3] = {1e-3, -2e-3, 3e-3};
  D.insert(centre);
  p.insert(p.end(), centre, centre + 3);
  CHECK(valid(D, p, "big_cavity"));
  CHECK(same_as_cgal(D, p, "big_cavity"));
  std::vector<uint32_t> ring;
  D.tets_around_vertex(3000, ring);
  CHECK(ring.size() > 5000);  // the centre is joined to the whole hull
}

std::vector<DegenerateSet> degenerate_sets() {
  std::vector<DegenerateSet> s;
  auto add = [&](std::string name, Points p, int orders) {
    mpz_class v = hull_six_volume(p);
    s.push_back({std::move(name), std::move(p), v, orders});
  };
  for (int n : {2, 3, 5, 10, 30}) {
    Points g = dcheck::gen_grid(n);
    REQUIRE(dcheck::min_exponent(g.data(), npoints(g)) == 0);
    s.push_back({"grid" + std::to_string(n), g, grid_six_volume(n), n == 30 ? 2 : 4});
  }
  for (int r : {5, 25, 50, 65})
    add("lattice_sphere" + std::to_string(r), dcheck::gen_lattice_sphere(r), 4);
  {
    Points p = dcheck::gen_lattice_sphere(25), q = dcheck::gen_lattice_sphere(5);
    p.insert(p.end(), q.begin(), q.end());
    p.insert(p.end(), {0.0, 0.0, 0.0});
    add("concentric_spheres", p, 4);
  }
  {
    // Grid with a random half of the points removed.
    Points g = dcheck::gen_grid(10), h;
    dcheck::Rng rng(7);
    for (size_t i = 0; i < npoints(g); ++i)
      if (rng.below(2)) h.insert(h.end(), &g[3 * i], &g[3 * i] + 3);
    add("grid10_half", h, 4);
  }
  add("octahedron", Points{1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1}, 4);
  add("cube_corners_center",
      Points{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1, 1, 1, 1, 0.5, 0.5, 0.5},
      4);
  {
    // Lattice circle x^2 + y^2 = 25 (12 cocircular, coplanar points) and two
    // apexes: a bipyramid whose every tet is degenerate in some way.
    Points p;
    for (int x = -5; x <= 5; ++x)
      for (int y = -5; y <= 5; ++y)
        if (x * x + y * y == 25) p.insert(p.end(), {double(x), double(y), 0.0});
    p.insert(p.end(), {0.0, 0.0, 3.0, 0.0, 0.0, -3.0});
    add("bipyramid_circle", p, 4);
  }
  {
    // A big coplanar base and one apex: every tet uses the apex.
    Points p = dcheck::gen_layers(1, 2000, 17, false);
    p.insert(p.end(), {0.3, 0.6, 1.0});
    add("plane_plus_apex", p, 3);
  }
  {
    // Two skew lines, 30 points each.
    Points p;
    for (int i = 0; i < 30; ++i) p.insert(p.end(), {double(i), 0.0, 0.0});
    for (int i = 0; i < 30; ++i) p.insert(p.end(), {0.0, double(i) - 15.0, 7.0});
    add("skew_lines", p, 4);
  }
  {
    // 50 collinear points and two points off the line.
    Points p;
    for (int i = 0; i < 50; ++i) p.insert(p.end(), {double(i), double(2 * i), double(3 * i)});
    p.insert(p.end(), {10.0, 0.0, 0.0, 0.0, 10.0, -5.0});
    add("line_plus_two", p, 4);
  }
  add("single_tet", Points{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1}, 2);
  add("single_tet_negative_order", Points{0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1}, 2);
  add("four_coplanar_plus_apex", Points{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0.25, 0.5, 1}, 4);
  {
    const double q[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    Points p;
    for (int i = 0; i < 40; ++i) p.insert(p.end(), q[i % 4], q[i % 4] + 3);
    add("four_points_many_duplicates", p, 4);
  }
  add("layers_real", dcheck::gen_layers(5, 200, 8, false), 4);
  add("layers_int", dcheck::gen_layers(6, 150, 9, true), 4);
  add("tilted_layers", dcheck::gen_tilted_layers(4, 200, 10), 4);
  add("cube_surface", dcheck::gen_cube_surface(10, 50, 11), 4);
  add("pyramid", dcheck::gen_pyramid(300, 12), 4);
  add("dup_cube", dcheck::with_duplicates(dcheck::gen_cube(300, 13), 14), 4);
  add("dup_grid5", dcheck::with_duplicates(dcheck::gen_grid(5), 15), 4);
  add("dup_sphere25", dcheck::with_duplicates(dcheck::gen_lattice_sphere(25), 16), 4);
  return s;
}

}  // namespace

TEST_CASE("degenerate sets: valid in every insertion order") {
  auto t0 = std::chrono::steady_clock::now();
  for (const DegenerateSet& set : degenerate_sets()) {
    for (int order = 0; order < set.orders; ++order) {
      Points p = order == 0 ? set.points : dcheck::shuffled(set.points, 1000 + order);
      Options o;
      o.seed = uint64_t(order) * 7919u;
      std::string name = set.name + "_order" + std::to_string(order);
      CAPTURE(name);
      Delaunay D;
      if (!build_ok(D, p, name, o)) continue;
      dcheck::CheckStats st;
      valid(D, p, name, &set.six_volume, &st);
      if (order == 0)
        MESSAGE(set.name << ": n=" << npoints(p) << " tets=" << st.finite << " hull facets="
                         << st.hull_facets << " cospherical facets=" << st.cospherical_facets
                         << " duplicates=" << st.duplicates);
    }
  }
  MESSAGE("degenerate sets: " << seconds_since(t0) << " s");
}

TEST_CASE("degenerate sets: the tets do not depend on the input order or seed") {
  std::vector<std::pair<std::string, Points>> sets = {
      {"grid5", dcheck::gen_grid(5)},
      {"lattice_sphere25", dcheck::gen_lattice_sphere(25)},
      {"layers_int", dcheck::gen_layers(4, 100, 3, true)},
      {"cube_surface", dcheck::gen_cube_surface(6, 0, 0)},
      {"dup_grid4", dcheck::with_duplicates(dcheck::gen_grid(4), 4)},
  };
  for (auto& set : sets) {
    const auto& name = set.first;
    auto& base = set.second;
    CAPTURE(name);
    Delaunay A;
    REQUIRE(build_ok(A, base, name));
    auto ref = dcheck::coordinate_tets(A);
    for (int order = 1; order <= 4; ++order) {
      Points p = dcheck::shuffled(base, 50 + order);
      Options o;
      o.seed = 1000003ull * order;
      Delaunay B;
      if (!build_ok(B, p, name, o)) continue;
      bool same = dcheck::coordinate_tets(B) == ref;
      CHECK_MESSAGE(same, name << ": order " << order << " gives different tets");
      if (!same) dump(name + "_order_dependence", p);
    }
    // Only the seed changed.
    for (uint64_t seed : {3ull, 99ull}) {
      Options o;
      o.seed = seed;
      Delaunay B;
      if (!build_ok(B, base, name, o)) continue;
      CHECK_MESSAGE(dcheck::coordinate_tets(B) == ref,
                    name << ": seed " << seed << " gives different tets");
    }
  }
}

TEST_CASE("degenerate sets: insert() into grids and onto hull planes") {
  // Build a 4^3 grid and insert the rest of the 5^3 grid in random order.
  Points g4 = dcheck::gen_grid(4), g5 = dcheck::gen_grid(5), extra;
  for (size_t i = 0; i < npoints(g5); ++i) {
    const double* q = &g5[3 * i];
    if (q[0] == 4 || q[1] == 4 || q[2] == 4) extra.insert(extra.end(), q, q + 3);
  }
  extra = dcheck::shuffled(extra, 9);
  Delaunay D;
  REQUIRE(build_ok(D, g4, "insert_grid_base"));
  Points all = g4;
  for (size_t i = 0; i < npoints(extra); ++i) {
    D.insert(&extra[3 * i]);
    all.insert(all.end(), &extra[3 * i], &extra[3 * i] + 3);
    if (i % 20 == 0 && !valid(D, all, "insert_grid_" + std::to_string(i))) break;
  }
  mpz_class vol = grid_six_volume(5);
  valid(D, all, "insert_grid_final", &vol);
  {
    Delaunay B;
    if (build_ok(B, all, "insert_grid_fresh"))
      CHECK_MESSAGE(dcheck::coordinate_tets(D) == dcheck::coordinate_tets(B),
                    "insert() result differs from build() of the same points");
  }

  // Points on the planes of the hull facets of a 3^3 grid, outside the hull,
  // on hull edges' lines, and duplicates of hull points.
  Points p = dcheck::gen_grid(3);
  Delaunay H;
  REQUIRE(build_ok(H, p, "hull_plane_base"));
  dcheck::Rng rng(10);
  std::vector<std::array<double, 3>> cand;
  for (int a = -2; a <= 4; ++a)
    for (int b = -2; b <= 4; ++b) {
      cand.push_back({double(a), double(b), 2.0});  // top plane
      cand.push_back({double(a), 0.0, double(b)});  // front plane
      cand.push_back({0.5 * a, 0.5 * b, 0.0});      // bottom plane, half-integers
    }
  cand.push_back({5.0, 0.0, 0.0});  // on the line of a hull edge
  cand.push_back({-3.0, 2.0, 2.0});
  dcheck::shuffle_vec(cand, rng);
  for (size_t i = 0; i < cand.size(); ++i) {
    uint32_t v = H.insert(cand[i].data());
    CHECK(v == npoints(p));
    p.insert(p.end(), cand[i].begin(), cand[i].end());
    if (i % 25 == 0 && !valid(H, p, "hull_plane_" + std::to_string(i))) break;
  }
  mpz_class hv = hull_six_volume(p);
  valid(H, p, "hull_plane_final", &hv);
  {
    Delaunay B;
    if (build_ok(B, p, "hull_plane_fresh")) {
      bool same = dcheck::coordinate_tets(H) == dcheck::coordinate_tets(B);
      CHECK_MESSAGE(same, "insert() onto hull planes differs from build() of the same points");
      if (!same) dump("hull_plane_insert_vs_build", p);
    }
  }
}

TEST_CASE("degenerate sets: random small subsets of a grid (fuzz)") {
  // Random subsets of the 4^3 grid, some points repeated: highly degenerate
  // small inputs. build() must throw exactly when the distinct points do not
  // span 3D (CGAL's dimension < 3), else give a valid result that is the same
  // for two input orders, and the same when the last points are insert()ed.
  // Sources: the 4^3 grid, its bottom layers, the lattice sphere r = 5 plus
  // its center, and the integer points of a 3x3x3 cube's surface.
  Points grid = dcheck::gen_grid(4);
  Points sphere = dcheck::gen_lattice_sphere(5);
  sphere.insert(sphere.end(), {0.0, 0.0, 0.0});
  Points surface = dcheck::gen_cube_surface(3, 0, 0);
  dcheck::Rng rng(2024);
  int built = 0, rejected = 0, failures = 0;
  for (int iter = 0; iter < 1500 && failures < 3; ++iter) {
    const Points& src = iter % 4 == 2 ? sphere : iter % 4 == 3 ? surface : grid;
    size_t limit = iter % 4 == 1 ? 32 : npoints(src);  // 2 grid layers
    size_t m = 4 + rng.below(30);
    Points p;
    for (size_t i = 0; i < m; ++i) {
      size_t v = rng.below(limit);
      p.insert(p.end(), &src[3 * v], &src[3 * v] + 3);
    }
    std::string name = "fuzz_" + std::to_string(iter);
    std::vector<CPoint> cps;
    for (size_t i = 0; i < npoints(p); ++i) cps.push_back(cp(&p[3 * i]));
    CgalDT T(cps.begin(), cps.end());
    Delaunay D;
    bool threw = false;
    try {
      D.build(p.data(), npoints(p));
    } catch (const Error&) {
      threw = true;
    }
    if (T.dimension() < 3) {
      ++rejected;
      if (!threw) {
        FAIL_CHECK(name << ": build() did not throw for a set of dimension " << T.dimension());
        dump(name, p), ++failures;
      }
      continue;
    }
    if (threw) {
      FAIL_CHECK(name << ": build() threw for a 3D set");
      dump(name, p), ++failures;
      continue;
    }
    ++built;
    mpz_class vol = hull_six_volume(p);
    if (!valid(D, p, name, &vol)) {
      ++failures;
      continue;
    }
    auto ref = dcheck::coordinate_tets(D);
    Points q = dcheck::shuffled(p, iter);
    Options o;
    o.seed = uint64_t(iter) + 1;
    Delaunay B;
    if (!build_ok(B, q, name + "_shuffled", o)) {
      ++failures;
      continue;
    }
    if (!valid(B, q, name + "_shuffled", &vol)) {
      ++failures;
      continue;
    }
    if (dcheck::coordinate_tets(B) != ref) {
      FAIL_CHECK(name << ": the tets depend on the input order");
      dump(name + "_order", p), ++failures;
      continue;
    }
    // Build from a spanning prefix, then insert() the rest.
    size_t k = 4;
    while (k < npoints(q)) {
      std::vector<CPoint> pre;
      for (size_t i = 0; i < k; ++i) pre.push_back(cp(&q[3 * i]));
      CgalDT Tk(pre.begin(), pre.end());
      if (Tk.dimension() == 3) break;
      ++k;
    }
    Delaunay I;
    Points prefix(q.begin(), q.begin() + 3 * k);
    if (!build_ok(I, prefix, name + "_prefix")) {
      ++failures;
      continue;
    }
    for (size_t i = k; i < npoints(q); ++i) I.insert(&q[3 * i]);
    if (!valid(I, q, name + "_inserted", &vol)) {
      ++failures;
      continue;
    }
    if (dcheck::coordinate_tets(I) != ref) {
      FAIL_CHECK(name << ": insert() gives other tets than build()");
      dump(name + "_insert", q), ++failures;
    }
  }
  MESSAGE("fuzz: " << built << " built, " << rejected << " rejected as not 3D");
  CHECK(built > 800);
}

TEST_CASE("degenerate sets: signed zeros are the same coordinate") {
  // -0.0 == 0.0: a point differing only in the sign of a zero is a duplicate.
  Points p = dcheck::gen_grid(3);
  p.insert(p.end(), {-0.0, 0.0, 0.0, 0.0, -0.0, 1.0, -0.0, -0.0, -0.0, 2.0, -0.0, 2.0});
  Delaunay D;
  if (build_ok(D, p, "signed_zeros")) {
    mpz_class vol = grid_six_volume(3);
    valid(D, p, "signed_zeros", &vol);
    CHECK(D.num_duplicates() == 4);
  }
}

// ===========================================================================
// 3. Debug mode.
TEST_CASE("check_each_insertion on small sets does not throw") {
  Options o;
  o.check_each_insertion = true;
  std::vector<std::pair<std::string, Points>> sets = {
      {"random200", dcheck::gen_cube(200, 3)},
      {"grid4", dcheck::shuffled(dcheck::gen_grid(4), 4)},
      {"lattice_sphere5", dcheck::gen_lattice_sphere(5)},
      {"lattice_sphere25", dcheck::shuffled(dcheck::gen_lattice_sphere(25), 5)},
      {"dup_grid3", dcheck::with_duplicates(dcheck::gen_grid(3), 6)},
      {"layers_int", dcheck::gen_layers(3, 40, 7, true)},
  };
  for (auto& set : sets) {
    const auto& name = set.first;
    auto& p = set.second;
    CAPTURE(name);
    Delaunay D;
    try {
      D.build(p.data(), npoints(p), o);
    } catch (const std::exception& e) {
      FAIL_CHECK(name << ": check_each_insertion threw: " << e.what());
      dump(name + "_debug", p);
      continue;
    }
    valid(D, p, name + "_debug");
    // Inserts in debug mode too.
    dcheck::Rng rng(8);
    for (int i = 0; i < 10; ++i) {
      double q[3] = {rng.uniform(-1, 2), rng.uniform(-1, 2), rng.uniform(-1, 2)};
      CHECK_NOTHROW(D.insert(q));
      p.insert(p.end(), q, q + 3);
    }
    valid(D, p, name + "_debug_insert");
  }
}

// ===========================================================================
// 4. Errors.
namespace {

// build() must throw vtm_delaunay::Error; returns its message.
std::string build_error(const Points& p) {
  Delaunay D;
  try {
    D.build(p.empty() ? nullptr : p.data(), npoints(p));
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("WRONG EXCEPTION TYPE: ") + e.what();
  }
  return "NO EXCEPTION";
}

void check_throws(const std::string& name, const Points& p) {
  std::string msg = build_error(p);
  CAPTURE(name);
  CAPTURE(msg);
  CHECK(msg != "NO EXCEPTION");
  CHECK(msg.rfind("WRONG EXCEPTION TYPE", 0) != 0);
  CHECK(!msg.empty());
}

}  // namespace

TEST_CASE("errors: too few distinct points") {
  check_throws("n=0", {});
  check_throws("n=1", {0, 0, 0});
  check_throws("n=2", {0, 0, 0, 1, 0, 0});
  check_throws("n=3", {0, 0, 0, 1, 0, 0, 0, 1, 0});
  Points same;
  for (int i = 0; i < 10; ++i) same.insert(same.end(), {0.5, 0.25, 1.0});
  check_throws("10 equal points", same);
  Points three;
  for (int i = 0; i < 10; ++i) three.insert(three.end(), {double(i % 3), double(i % 3 == 1), 0.0});
  check_throws("3 distinct points repeated", three);
}

TEST_CASE("errors: coplanar and collinear inputs") {
  check_throws("4 coplanar", {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0});
  {
    Points p = dcheck::gen_layers(1, 100, 1, false);
    check_throws("100 random on z=0", p);
    for (size_t i = 0; i < npoints(p); ++i) p[3 * i + 2] = 0.7;
    check_throws("100 random on z=0.7", p);
  }
  check_throws("tilted plane", dcheck::gen_tilted_layers(1, 200, 2));
  check_throws("2D grid with duplicates",
               dcheck::with_duplicates(dcheck::gen_layers(1, 30, 3, true), 4));
  {
    Points p;
    for (int t = -20; t <= 20; ++t) p.insert(p.end(), {double(t), 2.0 * t, 3.0 * t});
    check_throws("collinear", p);
  }
  check_throws("4 collinear", {0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3});
  // An error does not poison the object: a valid build afterwards works.
  Delaunay D;
  CHECK_THROWS_AS(D.build(dcheck::gen_layers(1, 50, 1, false).data(), 50), Error);
  Points ok = dcheck::gen_cube(100, 5);
  if (build_ok(D, ok, "after_error")) {
    valid(D, ok, "after_error");
    same_as_cgal(D, ok, "after_error");
  }
}

TEST_CASE("errors: non-finite coordinates name the index") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Bad {
    size_t index;
    int coord;
    double value;
  };
  for (Bad b :
       {Bad{37, 0, nan}, Bad{41, 1, inf}, Bad{3, 2, -inf}, Bad{0, 1, nan}, Bad{49, 2, nan}}) {
    Points p = dcheck::gen_cube(50, 6);
    p[3 * b.index + b.coord] = b.value;
    std::string msg = build_error(p);
    CAPTURE(b.index);
    CAPTURE(msg);
    CHECK(msg != "NO EXCEPTION");
    CHECK(msg.rfind("WRONG EXCEPTION TYPE", 0) != 0);
    CHECK(msg.find(std::to_string(b.index)) != std::string::npos);
  }
  // insert() and rebuild() reject non-finite points too.
  Points p = dcheck::gen_cube(50, 7);
  Delaunay D;
  REQUIRE(build_ok(D, p, "nonfinite_base"));
  double q[3] = {0.5, nan, 0.5};
  CHECK_THROWS_AS(D.insert(q), Error);
  double r[3] = {inf, 0.5, 0.5};
  CHECK_THROWS_AS(D.insert(r), Error);
  Points bad = p;
  bad[3 * 20 + 2] = nan;
  CHECK_THROWS_AS(D.rebuild(bad.data()), Error);
}

// ===========================================================================
// 5. API.
TEST_CASE("API: tets_around_vertex, vertex_tet, circumcenter, counts") {
  std::vector<std::pair<std::string, Points>> sets = {
      {"cube1000", dcheck::gen_cube(1000, 8)},
      {"grid5", dcheck::gen_grid(5)},
      {"dup_sphere5", dcheck::with_duplicates(dcheck::gen_lattice_sphere(5), 9)},
  };
  for (auto& set : sets) {
    const auto& name = set.first;
    auto& p = set.second;
    CAPTURE(name);
    Delaunay D;
    if (!build_ok(D, p, name)) continue;
    const size_t n = npoints(p);
    std::vector<std::vector<uint32_t>> scan(n);
    size_t finite = 0;
    for (uint32_t t = 0; t < D.num_tet_slots(); ++t) {
      if (D.is_free(t)) continue;
      if (D.is_finite(t)) ++finite;
      for (int i = 0; i < 4; ++i) {
        uint32_t v = D.tet_vertex(t, i);
        if (v != kInfinite) scan[v].push_back(t);
      }
    }
    CHECK(D.num_finite_tets() == finite);
    CHECK(D.num_finite_tets() == D.finite_tets().size() / 4);
    CHECK(D.finite_tets().size() % 4 == 0);
    size_t bad_ring = 0, bad_each = 0, bad_vt = 0;
    std::vector<uint32_t> ring = {123456u, 7u};  // must be cleared
    for (uint32_t v = 0; v < n; ++v) {
      D.tets_around_vertex(v, ring);
      std::vector<uint32_t> sorted = ring;
      std::sort(sorted.begin(), sorted.end());
      if (sorted != scan[v]) ++bad_ring;  // scan[v] is sorted by construction
      std::vector<uint32_t> each;
      D.for_each_tet_around_vertex(v, [&](uint32_t t) { each.push_back(t); });
      std::sort(each.begin(), each.end());
      if (each != scan[v]) ++bad_each;
      uint32_t t = D.vertex_tet(v);
      if (D.duplicate_of(v) != v) {
        if (t != kNone) ++bad_vt;
      } else if (t == kNone || !std::binary_search(scan[v].begin(), scan[v].end(), t)) {
        ++bad_vt;
      }
    }
    CHECK(bad_ring == 0);
    CHECK(bad_each == 0);
    CHECK(bad_vt == 0);

    size_t bad_cc = 0;
    double worst = 0;
    for (uint32_t t = 0; t < D.num_tet_slots(); ++t) {
      if (!D.is_finite(t)) continue;
      double c[3];
      D.circumcenter(t, c);
      long double d[4], dmax = 0;
      for (int i = 0; i < 4; ++i) {
        const double* q = D.point(D.tet_vertex(t, i));
        long double s = 0;
        for (int k = 0; k < 3; ++k) s += ((long double)q[k] - c[k]) * ((long double)q[k] - c[k]);
        d[i] = std::sqrt(s);
        dmax = std::max(dmax, d[i]);
      }
      for (int i = 0; i < 4; ++i) {
        double rel = double(std::fabs(d[i] - d[0]) / dmax);
        worst = std::max(worst, rel);
        if (!(rel <= 1e-9)) ++bad_cc;
      }
    }
    CHECK_MESSAGE(bad_cc == 0, "worst relative circumcenter error " << worst);

    // vertex_graph: each vertex's neighbours along the finite tets' edges,
    // sorted, without repeats; duplicates have none. Also after a rebuild
    // with moved points (a new insertion order).
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1) {
        Points moved = p;
        for (size_t i = 0; i < moved.size(); ++i) moved[i] += 1e-3 * std::sin(double(7 * i + 1));
        D.rebuild(moved.data());
      }
      const std::vector<std::set<uint32_t>> edges = edges_of_finite_tets(D);
      std::vector<uint32_t> start, adj;
      D.vertex_graph(start, adj);
      REQUIRE(start.size() == n + 1);
      CHECK(start[n] == adj.size());
      size_t bad_graph = 0;
      for (uint32_t v = 0; v < n; ++v) {
        const std::vector<uint32_t> row(adj.begin() + start[v], adj.begin() + start[v + 1]);
        if (row != std::vector<uint32_t>(edges[v].begin(), edges[v].end())) ++bad_graph;
      }
      CHECK(bad_graph == 0);
    }
  }
}

TEST_CASE("API: free slots are neither ghost nor finite") {
  // Found by the degenerate-set test: with this input and seed, a freed ghost
  // slot kept reporting is_ghost() == true.
  Points p = {
      0.012746279022266549,   0.041815041181766266, 0.059145068922458299, 0.61513980535971147,
      0.094437605220182852,   0.078053562274394084, 0.83817793509930627,  0.033934339557281423,
      0.041749040542064852,   0.50086703920997033,  0.45392076922160074,  0.98948884710054885,
      0.89044393875686301,    0.04598658693237212,  0.19499259420507176,  0.59995002252842278,
      0.00055639426407905201, 0.19239371134392835,  0.83051720198299439,  0.18967264266649142,
      0.011831882764666624,   0.87021540951506315,  0.037493103804704719, 0.20646502335484018,
      0.96489169099193517,    0.012657647538089067, 0.26304486213316181,  0.55039996065609875,
      0.020894023706000464,   0.14773814251205564,  0.73712671394481488,  0.12593443104329782,
      0.14070992799549542};
  Points d = dcheck::with_duplicates(dcheck::gen_cube(60, 70), 71);
  size_t bad = 0, free_seen = 0;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    Options o;
    o.seed = seed == 0 ? 23757 : seed;
    for (const Points* q : {&p, &d}) {
      Delaunay D;
      D.build(q->data(), npoints(*q), o);
      for (uint32_t t = 0; t < D.num_tet_slots(); ++t)
        if (D.is_free(t)) {
          ++free_seen;
          if (D.is_ghost(t) || D.is_finite(t)) ++bad;
        }
    }
  }
  CHECK(bad == 0);
  MESSAGE("free slots seen: " << free_seen);
}

TEST_CASE("API: a default-constructed Delaunay is empty") {
  Delaunay D;
  CHECK(D.num_vertices() == 0);
  CHECK(D.num_finite_tets() == 0);
  CHECK(D.num_tet_slots() == 0);
  CHECK(D.finite_tets().empty());
}

TEST_CASE("vertex_graph: the same graph on 1, 2 and 3 threads, and the right one") {
  // Large enough (>= 4096 vertices) for the parallel path; a grid part makes
  // cospherical ties, so the perturbation decides some edges.
  Points p = dcheck::gen_cube(20000, 5);
  const Points grid = dcheck::gen_grid(12, 1.0 / 11);
  p.insert(p.end(), grid.begin(), grid.end());
  const size_t n = npoints(p);
  Delaunay D;
  D.build(p.data(), n);
  const std::vector<std::set<uint32_t>> edges = edges_of_finite_tets(D);
  std::vector<uint32_t> start1, adj1;
  D.vertex_graph(start1, adj1, 1);
  size_t bad = 0;
  for (uint32_t v = 0; v < n; ++v)
    bad += std::vector<uint32_t>(adj1.begin() + start1[v], adj1.begin() + start1[v + 1]) !=
           std::vector<uint32_t>(edges[v].begin(), edges[v].end());
  CHECK(bad == 0);
  for (unsigned threads : {2u, 3u}) {
    std::vector<uint32_t> start, adj;
    D.vertex_graph(start, adj, threads);
    CHECK(start == start1);
    CHECK(adj == adj1);
  }
  // One scratch and one output kept from call to call, as the optimiser
  // does, over triangulations of other sizes: the same graphs as fresh ones.
  Delaunay::GraphScratch scratch;
  std::vector<uint32_t> start, adj;
  for (int round = 0; round < 4; ++round) {
    const Points q = round % 2 ? dcheck::gen_ball(8000 + 3000 * size_t(round), 6 + round) : p;
    Delaunay E;
    E.build(q.data(), npoints(q));
    std::vector<uint32_t> fresh_start, fresh_adj;
    E.vertex_graph(fresh_start, fresh_adj, 1);
    E.vertex_graph(start, adj, 1 + unsigned(round) % 3, &scratch);
    CHECK(start == fresh_start);
    CHECK(adj == fresh_adj);
  }
}

TEST_CASE("rebuild streamed: points handed over in insertion order give the same tets") {
  Points p = dcheck::gen_ball(30000, 9);
  const size_t n = npoints(p);
  for (bool resort : {false, true}) {
    Delaunay plain, streamed;
    plain.build(p.data(), n);
    streamed.build(p.data(), n);
    if (resort) {
      // An insert() makes the next rebuild sort again; it then needs every
      // point before it starts.
      const double extra[3] = {0.01, 0.02, 0.03};
      plain.insert(extra);
      streamed.insert(extra);
    }
    CHECK(streamed.rebuild_keeps_order() == !resort);
    const size_t m = plain.num_vertices();
    Points moved(3 * m);
    for (size_t i = 0; i < moved.size(); ++i)
      moved[i] = (i < p.size() ? p[i] : 0.02) + 1e-3 * std::sin(double(3 * i + 2));
    plain.rebuild(moved.data());
    // A producer thread writes the points in insertion order into a buffer
    // of NaNs; the kernel must read none before it is handed over.
    const std::vector<uint32_t> order = streamed.insertion_order();
    REQUIRE(order.size() == m);
    Points buffer(3 * m, std::numeric_limits<double>::quiet_NaN());
    std::atomic<size_t> ready{0};
    size_t most_asked = 0;
    std::thread producer([&] {
      for (size_t i = 0; i < m; ++i) {
        std::copy(&moved[3 * size_t(order[i])], &moved[3 * size_t(order[i])] + 3,
                  &buffer[3 * size_t(order[i])]);
        if (i % 97 == 96 || i + 1 == m) ready.store(i + 1, std::memory_order_release);
      }
    });
    streamed.rebuild(buffer.data(), [&](size_t k) {
      most_asked = std::max(most_asked, k);
      while (ready.load(std::memory_order_acquire) < k) std::this_thread::yield();
    });
    producer.join();
    CHECK(most_asked == m);
    CHECK(streamed.check() == "");
    CHECK(streamed.finite_tets() == plain.finite_tets());
  }
  // A non-finite point is reported when it is read, by its index.
  Delaunay D;
  D.build(p.data(), n);
  Points bad = p;
  bad[3 * 1234 + 1] = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH_AS(D.rebuild(bad.data(), [](size_t) {}),
                       "point 1234 has a non-finite coordinate", Error);
  D.rebuild(p.data());  // and it can be built again
  CHECK(D.check() == "");
}

// ===========================================================================
// Rounds in zones: the large insertion rounds (16384 points and more) run
// in zones on several threads, and must give the same tets, in the same
// slots, as on one thread.

namespace {

// Every slot's record (vertices and neighbour references; free slots as
// such) and every vertex's incident tet: the whole structure, numbering
// included.
std::vector<uint32_t> fingerprint(const Delaunay& D) {
  std::vector<uint32_t> f;
  for (uint32_t t = 0; t < uint32_t(D.num_tet_slots()); ++t) {
    if (D.is_free(t)) {
      f.push_back(kNone);
      continue;
    }
    for (int i = 0; i < 4; ++i) f.push_back(D.tet_vertex(t, i));
    for (int i = 0; i < 4; ++i) f.push_back(D.tet_neighbor_ref(t, i));
  }
  for (uint32_t v = 0; v < uint32_t(D.num_vertices()); ++v) f.push_back(D.vertex_tet(v));
  return f;
}

Options on_threads(unsigned threads) {
  Options o;
  o.threads = threads;
  return o;
}

}  // namespace

TEST_CASE("zones: the same tets in the same slots on 1, 2, 3 and 8 threads") {
  struct Input {
    const char* name;
    Points p;
    bool general;  // general position: compared with CGAL too
  };
  Points with_twins = dcheck::gen_cube(30000, 21);
  for (size_t i = 0; i < 600; ++i) {  // exact duplicates, some in the large round
    const size_t from = (i * 7919) % 30000;
    with_twins.insert(with_twins.end(), &with_twins[3 * from], &with_twins[3 * from] + 3);
  }
  std::vector<Input> inputs;
  inputs.push_back({"cube", dcheck::gen_cube(40000, 3), true});
  inputs.push_back({"clusters", dcheck::gen_clusters(40000, 5), true});
  inputs.push_back({"near sphere", dcheck::gen_near_sphere(30000, 7), true});
  inputs.push_back({"grid 32^3", dcheck::gen_grid(32), false});
  inputs.push_back({"integer layers", dcheck::gen_layers(40, 800, 11, true), false});
  inputs.push_back({"with twins", with_twins, false});
  for (const Input& in : inputs) {
    CAPTURE(in.name);
    Delaunay one;
    REQUIRE(build_ok(one, in.p, in.name, on_threads(1)));
    CHECK(one.check() == "");
    if (in.general) {
      CHECK(same_as_cgal(one, in.p, in.name));
    } else {
      CHECK(valid(one, in.p, in.name));
    }
    const std::vector<uint32_t> ref = fingerprint(one);
    const Points q = moved(in.p, 1e-4, 99);
    one.rebuild(q.data());
    const std::vector<uint32_t> ref_moved = fingerprint(one);
    for (unsigned threads : {2u, 3u, 8u}) {
      CAPTURE(threads);
      Delaunay D;
      REQUIRE(build_ok(D, in.p, in.name, on_threads(threads)));
      CHECK(fingerprint(D) == ref);
      D.rebuild(q.data());
      CHECK(fingerprint(D) == ref_moved);
    }
  }
}

TEST_CASE("zones: walks made long in a large round make the next rebuild sort again") {
  // The points of the last round (the second half of the insertion order,
  // all in one round of zones) trade places at random: the small rounds
  // walk as before, only the zones' walks and those of the points they put
  // aside get longer. The rebuild after must sort again, on every thread
  // count alike; before, only the small rounds' walks counted and the
  // stale order stayed.
  const Points p = dcheck::gen_cube(40000, 13);
  const size_t n = npoints(p);
  std::vector<std::vector<uint32_t>> orders;
  for (unsigned threads : {1u, 2u, 3u}) {
    CAPTURE(threads);
    Delaunay D;
    REQUIRE(build_ok(D, p, "cube", on_threads(threads)));
    const std::vector<uint32_t> order = D.insertion_order();
    Points q = moved(p, 1e-4, 5);
    CHECK(D.rebuild_keeps_order());
    D.rebuild(q.data());
    CHECK(D.rebuild_keeps_order());  // small moves: the order still fits
    uint64_t rng = 12345;
    for (size_t i = n - 1; i > n / 2; --i) {  // Fisher-Yates over the last half
      rng = rng * 6364136223846793005ull + 1442695040888963407ull;
      const size_t j = n / 2 + size_t((rng >> 33) % (i - n / 2 + 1));
      for (int k = 0; k < 3; ++k)
        std::swap(q[3 * size_t(order[i]) + size_t(k)], q[3 * size_t(order[j]) + size_t(k)]);
    }
    D.rebuild(q.data());
    CHECK(D.check() == "");
    CHECK(valid(D, q, "shuffled"));
    CHECK_FALSE(D.rebuild_keeps_order());
    D.rebuild(q.data());
    CHECK(D.insertion_order() != order);
    CHECK(D.rebuild_keeps_order());
    orders.push_back(D.insertion_order());
  }
  CHECK(orders[1] == orders[0]);
  CHECK(orders[2] == orders[0]);
}

TEST_CASE("sort_for_rebuild: the order of a fresh build, kept by the rebuild, streamed or not") {
  // A twentieth of the points jump far (they trade places), as the mesher's
  // relocated vertices do. Sorted for the new positions beforehand, the
  // rebuild keeps that order and gives the very tets, in the same slots, of
  // a fresh build of the new positions, on every thread count, and a
  // streamed rebuild reads the points in that order.
  const Points p = dcheck::gen_cube(40000, 17);
  const size_t n = npoints(p);
  Points q = moved(p, 1e-4, 3);
  for (size_t i = 0; i < n; i += 20) {
    const size_t j = (i * 7919 + 11) % n;
    for (int k = 0; k < 3; ++k) std::swap(q[3 * i + size_t(k)], q[3 * j + size_t(k)]);
  }
  for (unsigned threads : {1u, 2u, 3u}) {
    CAPTURE(threads);
    Delaunay fresh, D, streamed;
    REQUIRE(build_ok(fresh, q, "fresh", on_threads(threads)));
    REQUIRE(build_ok(D, p, "cube", on_threads(threads)));
    REQUIRE(build_ok(streamed, p, "cube", on_threads(threads)));
    D.sort_for_rebuild(q.data());
    streamed.sort_for_rebuild(q.data());
    CHECK(D.rebuild_keeps_order());
    const std::vector<uint32_t> order = D.insertion_order();
    D.rebuild(q.data());
    CHECK(D.insertion_order() == fresh.insertion_order());
    CHECK(fingerprint(D) == fingerprint(fresh));
    CHECK(D.rebuild_keeps_order());  // its walks are the new reference
    std::atomic<size_t> ready{0};
    Points buffer(3 * n, std::numeric_limits<double>::quiet_NaN());
    std::thread producer([&] {
      for (size_t i = 0; i < n; ++i) {
        std::copy_n(&q[3 * size_t(order[i])], 3, &buffer[3 * size_t(order[i])]);
        if (i % 64 == 63 || i + 1 == n) ready.store(i + 1, std::memory_order_release);
      }
    });
    streamed.rebuild(buffer.data(), [&](size_t k) {
      while (ready.load(std::memory_order_acquire) < k) std::this_thread::yield();
    });
    producer.join();
    CHECK(fingerprint(streamed) == fingerprint(fresh));
  }
  Delaunay D;
  REQUIRE(build_ok(D, p, "cube"));
  q[3 * 123 + 1] = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH_AS(D.sort_for_rebuild(q.data()), doctest::Contains("123"), Error);
  Delaunay empty;
  CHECK_THROWS_AS(empty.sort_for_rebuild(q.data()), Error);
}

TEST_CASE("zones: a streamed rebuild read by several threads gives the same tets") {
  Points p = dcheck::gen_ball(60000, 13);
  const size_t n = npoints(p);
  const Points q = moved(p, 2e-3, 5);
  Delaunay plain;
  plain.build(p.data(), n, on_threads(1));
  plain.rebuild(q.data());
  for (unsigned threads : {1u, 2u, 3u}) {
    CAPTURE(threads);
    Delaunay streamed;
    streamed.build(p.data(), n, on_threads(threads));
    REQUIRE(streamed.rebuild_keeps_order());
    const std::vector<uint32_t> order = streamed.insertion_order();
    Points buffer(3 * n, std::numeric_limits<double>::quiet_NaN());
    std::atomic<size_t> ready{0};
    std::atomic<size_t> most_asked{0};
    std::thread producer([&] {
      for (size_t i = 0; i < n; ++i) {
        std::copy(&q[3 * size_t(order[i])], &q[3 * size_t(order[i])] + 3,
                  &buffer[3 * size_t(order[i])]);
        if (i % 97 == 96 || i + 1 == n) ready.store(i + 1, std::memory_order_release);
      }
    });
    streamed.rebuild(buffer.data(), [&](size_t k) {  // called by every zone's thread
      size_t seen = most_asked.load();
      while (seen < k && !most_asked.compare_exchange_weak(seen, k)) {
      }
      while (ready.load(std::memory_order_acquire) < k) std::this_thread::yield();
    });
    producer.join();
    CHECK(most_asked.load() == n);
    CHECK(streamed.check() == "");
    CHECK(fingerprint(streamed) == fingerprint(plain));
  }
}

TEST_CASE("zones: a cancel or a bad point in a round leaves a triangulation to build again") {
  Points p = dcheck::gen_cube(50000, 17);
  const size_t n = npoints(p);
  for (unsigned threads : {1u, 2u}) {
    CAPTURE(threads);
    Delaunay D;
    D.build(p.data(), n, on_threads(threads));
    const std::vector<uint32_t> ref = fingerprint(D);
    // The interrupt is called every 4096 insertions, in the rounds in zones
    // too (by the thread of the first zone): here once in the small rounds
    // (6,000 points), then at the first zone's points 0, 4096, ...
    int calls = 0;
    D.set_interrupt([&calls] { ++calls; });
    D.rebuild(p.data());
    CHECK(calls >= 4);
    calls = 0;
    D.set_interrupt([&calls] {
      if (++calls == 3) throw std::runtime_error("cancelled");
    });
    CHECK_THROWS_WITH(D.rebuild(p.data()), "cancelled");
    D.set_interrupt(nullptr);
    D.rebuild(p.data());
    CHECK(D.check() == "");
    CHECK(fingerprint(D) == ref);
    // A non-finite point read by a zone, when streamed, names its index.
    Points bad = p;
    const uint32_t late = D.insertion_order()[n - 10];
    bad[3 * size_t(late) + 2] = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_WITH_AS(D.rebuild(bad.data(), [](size_t) {}),
                         ("point " + std::to_string(late) + " has a non-finite coordinate").c_str(),
                         Error);
    D.rebuild(p.data());
    CHECK(D.check() == "");
  }
}
