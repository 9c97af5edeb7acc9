// vtm::mesh end to end: validity, vertex budget, determinism, quality on the
// torus, features, voids and components, user sizing, cancellation, errors.
#include <doctest/doctest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <vector>

#include "vtm.h"
#include "vtm/report/quality.h"

namespace {

void check_valid(const vtm::TetMesh& m) {
  const std::vector<std::string> problems = vtm::check_mesh(m);
  for (const std::string& p : problems) MESSAGE(p);
  CHECK(problems.empty());
}

// As the quality report gives them.
double mean_radius_ratio(const vtm::TetMesh& m) { return vtm::quality_report(m).radius_ratio_mean; }
double total_volume(const vtm::TetMesh& m) { return vtm::quality_report(m).volume; }

vtm::Options uniform(size_t n) {
  vtm::Options o;
  o.vertices = n;
  o.gradation = 0;
  return o;
}

// The paper's update and iteration count, under which the tricks of §3.6
// were measured (README): the over-relaxation changes how far the vertices
// move per iteration, which is what selective optimisation, teleportation
// and the capture threshold react to.
vtm::Options paper_update(vtm::Options o) {
  o.over_relaxation = 1.0;
  o.iterations = 50;
  return o;
}

}  // namespace

TEST_CASE("torus, 1000 vertices, uniform: valid, on budget, the paper's mean quality") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 128, 48);
  vtm::MeshInfo info;
  const vtm::TetMesh m = vtm::mesh(torus, uniform(1000), &info);
  check_valid(m);
  // The budget: within 1%.
  CHECK(std::abs(double(m.num_vertices()) - 1000) <= 10);
  // The paper's figure for this shape (Fig. 10/12): mean radius ratio 0.88.
  const double mean = mean_radius_ratio(m);
  MESSAGE("torus mean radius ratio " << mean);
  CHECK(mean >= 0.88);
  // The volume is 2 pi^2 R r^2 less what the boundary triangles cut off as
  // chords: with edges h ~ 0.2 on a tube of radius 0.4 the chords lie about
  // h^2 / (24 r) ~ 0.004 inside on average, 2% of the volume.
  const double exact = 2 * M_PI * M_PI * 1.0 * 0.4 * 0.4;
  CHECK(total_volume(m) < exact);
  CHECK(total_volume(m) > 0.95 * exact);
  // The quality report agrees and measures a close boundary.
  const vtm::QualityReport q = vtm::quality_report(m, &torus);
  CHECK(q.problems.empty());
  CHECK(q.inverted == 0);
  CHECK(q.distance_mean_percent < 0.3);
  CHECK(info.iterations > 0);
  CHECK(info.surface_samples > 0);
  // The sizing grid's memory cap holds.
  vtm::Options capped = uniform(300);
  capped.iterations = 3;
  capped.max_grid_nodes = 20000;
  vtm::MeshInfo ci;
  check_valid(vtm::mesh(torus, capped, &ci));
  CHECK(size_t(ci.grid[0]) * size_t(ci.grid[1]) * size_t(ci.grid[2]) <= 20000);
}

TEST_CASE("the same input, options and seed give the same mesh, bit for bit") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 64, 24);
  vtm::Options o = uniform(400);
  o.iterations = 15;
  const vtm::TetMesh a = vtm::mesh(torus, o), b = vtm::mesh(torus, o);
  CHECK(a.points == b.points);
  CHECK(a.tets == b.tets);
  CHECK(a.triangles == b.triangles);
  // On any thread count.
  for (int threads : {1, 2, 3}) {
    vtm::Options t = o;
    t.threads = threads;
    const vtm::TetMesh d = vtm::mesh(torus, t);
    CAPTURE(threads);
    CHECK(d.points == a.points);
    CHECK(d.tets == a.tets);
  }
  o.seed = 2;
  const vtm::TetMesh c = vtm::mesh(torus, o);
  CHECK(c.points != a.points);
  check_valid(c);
}

TEST_CASE("bit for bit on 1, 2 and 3 threads where every pass is split") {
  // 20000 vertices: above the sizes where the per-vertex sums (2 x 4096
  // vertices), the vertex graph (4096) and the per-tet passes split between
  // threads, and where the Delaunay's last insertion round (7/8 of the
  // points) runs in zones; the 10 iterations include the boundary balancing
  // rounds of iterations 5 and 10, whose moves the streamed Delaunay must see.
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 128, 48);
  vtm::Options o = uniform(20000);
  o.iterations = 10;
  o.threads = 1;
  const vtm::TetMesh a = vtm::mesh(torus, o);
  for (int threads : {2, 3}) {
    o.threads = threads;
    const vtm::TetMesh b = vtm::mesh(torus, o);
    CAPTURE(threads);
    CHECK(b.points == a.points);
    CHECK(b.tets == a.tets);
    CHECK(b.triangles == a.triangles);
  }
}

TEST_CASE("a cube keeps its corners and edges") {
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  const vtm::Surface cube = vtm::make_box(lo, hi, 4);
  vtm::MeshInfo info;
  const vtm::TetMesh m = vtm::mesh(cube, uniform(600), &info);
  check_valid(m);
  CHECK(info.corners == 8);
  CHECK(info.crease_edges == 12 * 4);
  CHECK(info.refinement);  // automatic: on for a surface with sharp features
  // Every corner of the cube is a mesh vertex, exactly.
  for (int c = 0; c < 8; ++c) {
    const double p[3] = {double(c & 1), double((c >> 1) & 1), double((c >> 2) & 1)};
    bool found = false;
    for (size_t v = 0; v < m.num_vertices() && !found; ++v)
      found = m.points[3 * v] == p[0] && m.points[3 * v + 1] == p[1] && m.points[3 * v + 2] == p[2];
    CAPTURE(c);
    CHECK(found);
  }
  // The volume of the cube, up to the rounding of its edges.
  CHECK(total_volume(m) == doctest::Approx(1.0).epsilon(0.02));
  CHECK(mean_radius_ratio(m) > 0.8);
}

TEST_CASE("a sphere with a spherical void, and two separate tori") {
  SUBCASE("void") {
    const vtm::Surface hollow =
        vtm::merge_surfaces({vtm::make_sphere(1.0, 4), vtm::flipped(vtm::make_sphere(0.5, 3))});
    const vtm::TetMesh m = vtm::mesh(hollow, uniform(1500));
    check_valid(m);
    const double exact = 4.0 / 3.0 * M_PI * (1.0 - 0.125);
    CHECK(total_volume(m) == doctest::Approx(exact).epsilon(0.04));
    // No vertex inside the void.
    for (size_t v = 0; v < m.num_vertices(); ++v) {
      const double* p = &m.points[3 * v];
      CHECK(std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) > 0.5 * 0.97);
    }
  }
  SUBCASE("two components") {
    vtm::Surface a = vtm::make_torus(1.0, 0.3, 64, 24), b = a;
    for (size_t i = 0; i < b.num_vertices(); ++i) b.points[3 * i] += 3.0;
    const vtm::TetMesh m = vtm::mesh(vtm::merge_surfaces({a, b}), uniform(800));
    check_valid(m);
    size_t left = 0;
    for (size_t v = 0; v < m.num_vertices(); ++v) left += m.points[3 * v] < 1.5;
    // Equal shapes share the budget about equally.
    CHECK(double(left) / double(m.num_vertices()) == doctest::Approx(0.5).epsilon(0.1));
  }
}

TEST_CASE("gradation and a user sizing function change where the vertices go") {
  const vtm::Surface sphere = vtm::make_sphere(1.0, 4);
  // Finer towards x > 0: more vertices there.
  vtm::Options o = uniform(800);
  o.sizing = [](const double* p) { return p[0] > 0 ? 0.5 : 1.0; };
  const vtm::TetMesh m = vtm::mesh(sphere, o);
  check_valid(m);
  size_t right = 0;
  for (size_t v = 0; v < m.num_vertices(); ++v) right += m.points[3 * v] > 0;
  CHECK(double(right) > 0.75 * double(m.num_vertices()));
}

TEST_CASE("the Eigen overload gives the same mesh") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 48, 16);
  vtm::Options o = uniform(300);
  o.iterations = 10;
  const vtm::TetMesh m = vtm::mesh(torus, o);
  Eigen::MatrixXd V(Eigen::Index(torus.num_vertices()), 3), TV;
  Eigen::MatrixXi F(Eigen::Index(torus.num_triangles()), 3), TT, TF;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k) V(i, k) = torus.points[size_t(3 * i + k)];
  for (Eigen::Index i = 0; i < F.rows(); ++i)
    for (int k = 0; k < 3; ++k) F(i, k) = int(torus.triangles[size_t(3 * i + k)]);
  vtm::mesh(V, F, TV, TT, &TF, o);
  REQUIRE(size_t(TV.rows()) == m.num_vertices());
  REQUIRE(size_t(TT.rows()) == m.num_tets());
  CHECK(size_t(TF.rows()) == m.triangles.size() / 3);
  for (size_t i = 0; i < m.num_vertices(); ++i)
    for (int k = 0; k < 3; ++k) CHECK(TV(Eigen::Index(i), k) == m.points[3 * i + size_t(k)]);
  for (size_t i = 0; i < m.num_tets(); ++i)
    for (int k = 0; k < 4; ++k)
      CHECK(uint32_t(TT(Eigen::Index(i), k)) == m.tets[4 * i + size_t(k)]);
  Eigen::MatrixXi bad = F;
  bad(3, 1) = int(V.rows());
  CHECK_THROWS_AS(vtm::mesh(V, bad, TV, TT, nullptr, o), vtm::Error);
}

TEST_CASE("errors: invalid surfaces, bad options, cancellation") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 32, 12);
  auto code_of = [](auto&& f) {
    try {
      f();
    } catch (const vtm::Error& e) {
      return e.code();
    }
    return vtm::Error::Code::Internal;
  };
  vtm::Surface open = torus;
  open.triangles.resize(open.triangles.size() - 3);
  CHECK(code_of([&] { vtm::mesh(open, uniform(200)); }) == vtm::Error::Code::BadInput);
  vtm::Options o = uniform(3);
  CHECK(code_of([&] { vtm::mesh(torus, o); }) == vtm::Error::Code::Usage);
  o = uniform(200);
  o.gradation = -1;
  CHECK(code_of([&] { vtm::mesh(torus, o); }) == vtm::Error::Code::Usage);
  o = uniform(200);
  int calls = 0;
  o.progress = [&](const vtm::Progress& p) {
    return ++calls < 3 || std::string(p.phase) != "optimise";
  };
  CHECK(code_of([&] { vtm::mesh(torus, o); }) == vtm::Error::Code::Cancelled);
}

TEST_CASE("the tricks of §3.6: each runs, keeps the mesh valid, and does its job") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 128, 48);
  auto min_rr = [](const vtm::TetMesh& m) {
    double worst = 1;
    for (size_t t = 0; t < m.num_tets(); ++t) {
      const uint32_t* q = &m.tets[4 * t];
      worst = std::min(worst, vtm::tet_radius_ratio(&m.points[3 * q[0]], &m.points[3 * q[1]],
                                                    &m.points[3 * q[2]], &m.points[3 * q[3]]));
    }
    return worst;
  };
  vtm::Options o = uniform(1000);
  o.improvement = false;  // judged on the Delaunay mesh: the improvement would mask it
  o.sliver_removal = true;
  vtm::MeshInfo with_info, without_info;
  const vtm::TetMesh with = vtm::mesh(torus, o, &with_info);
  o.sliver_removal = false;
  const vtm::TetMesh without = vtm::mesh(torus, o, &without_info);
  check_valid(with);
  check_valid(without);
  MESSAGE("min radius ratio: " << min_rr(without) << " without sliver removal, " << min_rr(with)
                               << " with");
  // Sliver removal: the worst tet gets better, and no sliver is left.
  CHECK(with_info.sliver_moves > 0);
  CHECK(min_rr(with) > min_rr(without));
  CHECK(min_rr(with) >= 0.25);
  CHECK(with.num_vertices() == without.num_vertices());
  // Refinement: `always` runs the stages (more iterations), `never` puts
  // all vertices in from the start; both valid and on budget. `automatic`
  // (the default) skips them on the smooth torus.
  CHECK_FALSE(with_info.refinement);
  for (auto mode : {vtm::Options::Refinement::always, vtm::Options::Refinement::never}) {
    o = uniform(1000);
    o.refinement = mode;
    vtm::MeshInfo info;
    const vtm::TetMesh m = vtm::mesh(torus, o, &info);
    check_valid(m);
    CHECK(std::abs(double(m.num_vertices()) - 1000) <= 10);
    CHECK(info.refinement == (mode == vtm::Options::Refinement::always));
    if (info.refinement)
      CHECK(info.iterations > with_info.iterations);  // the stages' iterations come first
    else
      CHECK(info.iterations == with_info.iterations);  // the default's run, on a smooth surface
  }
}

// Over the tets with no vertex on the boundary: the worst radius ratio and
// the number below 0.3.
static std::pair<double, int> interior_quality(const vtm::TetMesh& m) {
  std::vector<char> on_boundary(m.num_vertices(), 0);
  for (uint32_t v : vtm::boundary_triangles(m)) on_boundary[v] = 1;
  double worst = 1;
  int bad = 0;
  for (size_t t = 0; t < m.num_tets(); ++t) {
    const uint32_t* q = &m.tets[4 * t];
    if (on_boundary[q[0]] || on_boundary[q[1]] || on_boundary[q[2]] || on_boundary[q[3]]) continue;
    const double r = vtm::tet_radius_ratio(&m.points[3 * q[0]], &m.points[3 * q[1]],
                                           &m.points[3 * q[2]], &m.points[3 * q[3]]);
    worst = std::min(worst, r);
    bad += r < 0.3;
  }
  return {worst, bad};
}

TEST_CASE("selective optimisation: fewer vertex updates, a valid mesh without slivers") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 128, 48);
  vtm::Options o = paper_update(uniform(1000));
  o.selective_move = 0;
  vtm::MeshInfo full_info, sel_info;
  const vtm::TetMesh full = vtm::mesh(torus, o, &full_info);
  o.selective_move = 0.05;  // switch early, so the effect is large
  const vtm::TetMesh sel = vtm::mesh(torus, o, &sel_info);
  check_valid(sel);
  CHECK(full_info.selective_from == 0);
  CHECK(sel_info.selective_from > 0);
  MESSAGE("vertex updates " << full_info.vertex_updates << " -> " << sel_info.vertex_updates
                            << ", sample walks " << full_info.sample_walks << " -> "
                            << sel_info.sample_walks << ", mean radius ratio "
                            << mean_radius_ratio(full) << " -> " << mean_radius_ratio(sel));
  CHECK(sel_info.vertex_updates < 0.8 * double(full_info.vertex_updates));
  CHECK(sel_info.sample_walks < full_info.sample_walks);
  CHECK(std::abs(double(sel.num_vertices()) - 1000) <= 10);
  vtm::QualityReport q = vtm::quality_report(sel, &torus);
  CHECK(q.slivers == 0);
  CHECK(mean_radius_ratio(sel) > 0.86);
}

// The A/B runs of the tricks' tests: s meshed with o, then with o changed.
struct MeshPair {
  vtm::TetMesh off, on;
  vtm::MeshInfo off_info, on_info;
};
static MeshPair mesh_before_and_after(const vtm::Surface& s, vtm::Options o,
                                      const std::function<void(vtm::Options&)>& change) {
  MeshPair p;
  p.off = vtm::mesh(s, o, &p.off_info);
  change(o);
  p.on = vtm::mesh(s, o, &p.on_info);
  return p;
}

TEST_CASE("teleportation: fewer bad interior tets, a better worst one, the budget kept") {
  // Its effect is small and varies with the seed: judged over four seeds,
  // with the sliver removal and the improvement off so that the
  // optimisation's own tets show.
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 128, 48);
  double worst_off = 1, worst_on = 1;
  int bad_off = 0, bad_on = 0;
  for (uint64_t seed : {1, 2, 3, 4}) {
    vtm::Options o = paper_update(uniform(1000));
    o.seed = seed;
    o.sliver_removal = false;
    o.improvement = false;
    o.teleport_every = 0;
    // With the refinement schedule, where the trick was measured (README);
    // on the torus without it there is little left to teleport to (the
    // interior tets below 0.3 over these seeds: 3 either way).
    o.refinement = vtm::Options::Refinement::always;
    const auto [off, on, off_info, on_info] =
        mesh_before_and_after(torus, o, [](vtm::Options& x) { x.teleport_every = 2; });
    check_valid(on);
    CHECK(off_info.teleported == 0);
    CHECK(on_info.teleported > 0);
    CHECK(std::abs(double(on.num_vertices()) - double(off.num_vertices())) <=
          10);  // the budget is kept
    const auto [w0, b0] = interior_quality(off);
    const auto [w1, b1] = interior_quality(on);
    MESSAGE("seed " << seed << ": interior tets below 0.3 " << b0 << " -> " << b1 << ", worst "
                    << w0 << " -> " << w1 << " (" << on_info.teleported << " teleported)");
    worst_off = std::min(worst_off, w0);
    worst_on = std::min(worst_on, w1);
    bad_off += b0;
    bad_on += b1;
  }
  CHECK(bad_on < bad_off);
  CHECK(worst_on > worst_off);
}

TEST_CASE(
    "capture threshold: interior vertices stop jumping onto the surface late in the optimisation") {
  // Without it, some 28 interior vertices of the torus become boundary
  // vertices after the boundary balancing is over, each a jump of most of
  // an edge that the last iterations must absorb; with it, 0 to 8.
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 128, 48);
  for (uint64_t seed : {1, 2}) {
    vtm::Options o = paper_update(uniform(1000));
    o.seed = seed;
    o.capture_area = 0;
    const auto [paper, m, paper_info, info] =
        mesh_before_and_after(torus, o, [](vtm::Options& x) { x.capture_area = 0.1; });
    check_valid(m);
    MESSAGE("seed " << seed << ": late captures " << paper_info.late_captures << " -> "
                    << info.late_captures << " (" << info.captures_refused
                    << " refusals), mean radius ratio " << mean_radius_ratio(paper) << " -> "
                    << mean_radius_ratio(m));
    CHECK(paper_info.captures_refused == 0);
    CHECK(info.captures_refused > 0);
    CHECK(paper_info.late_captures >= 10);
    CHECK(2 * info.late_captures < paper_info.late_captures);
    CHECK(std::abs(double(m.num_vertices()) - 1000) <= 10);
    CHECK(vtm::quality_report(m, &torus).slivers == 0);
  }
  vtm::Options bad = uniform(1000);
  bad.capture_area = -1;
  CHECK_THROWS_AS(vtm::mesh(torus, bad), vtm::Error);
}

TEST_CASE("over-relaxation: a better mesh in fewer iterations than the paper's update") {
  // The optimisation's own tets (no improvement after it), over four seeds:
  // 40 over-relaxed iterations against 40 and 50 of the paper's update.
  // Both leave a few tets below 0.25 on most seeds (the improvement removes
  // them): over seeds 1-12, 15 with over-relaxation against 30 with the
  // paper's 40 iterations, so the test compares their counts.
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 128, 48);
  size_t relaxed_slivers = 0, paper_slivers = 0;
  for (uint64_t seed : {1, 2, 3, 4}) {
    vtm::Options o = uniform(1000);
    o.seed = seed;
    o.improvement = false;
    o.iterations = 40;
    const vtm::TetMesh relaxed = vtm::mesh(torus, o);
    o.over_relaxation = 1.0;
    const vtm::TetMesh paper40 = vtm::mesh(torus, o);
    o.iterations = 50;
    const vtm::TetMesh paper50 = vtm::mesh(torus, o);
    check_valid(relaxed);
    const double r = mean_radius_ratio(relaxed), p40 = mean_radius_ratio(paper40),
                 p50 = mean_radius_ratio(paper50);
    MESSAGE("seed " << seed << ": mean radius ratio, w = 1.2 in 40 iterations " << r
                    << "; w = 1 in 40 " << p40 << ", in 50 " << p50);
    CHECK(r > p40);
    CHECK(r > p50);
    relaxed_slivers += vtm::quality_report(relaxed, &torus).slivers;
    paper_slivers += vtm::quality_report(paper40, &torus).slivers;
  }
  MESSAGE("tets below 0.25 over the seeds: over-relaxed " << relaxed_slivers << ", paper's 40 "
                                                          << paper_slivers);
  CHECK(relaxed_slivers < paper_slivers);
  vtm::Options bad = uniform(1000);
  for (double w : {0.0, 2.0, -1.0}) {
    bad.over_relaxation = w;
    CHECK_THROWS_AS(vtm::mesh(torus, bad), vtm::Error);
  }
}
