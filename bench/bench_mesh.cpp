// Benchmark of vtm's mesher against CGAL Mesh_3 (5.5, the Debian
// libcgal-dev peer; CGAL is a benchmark peer only, never an engine
// dependency): the same surfaces, the same vertex count, and the quality
// figures of both meshes computed by the same code (vtm::quality_report with
// the same input surface).
//
// Usage:
//   bench_mesh [--models DIR] [--only MODEL] [--quick] [--repeat R] [--no-cgal]
//   bench_mesh --scale [--scale-max N] [--models DIR] [--repeat R]
//   bench_mesh --tricks [--only MODEL] [--models DIR] [--repeat R]
//   bench_mesh --materials [--materials-vertices N] [--materials-gradation K]
//              [--only INPUT] [--models DIR] [--repeat R] [--no-cgal]
//
//   --models DIR   where fandisk.off, joint.off and bunny00.off are
//                  (default /tmp/models; they come from CGAL's data,
//                  /usr/share/doc/libcgal-dev/data.tar.gz, data/meshes/).
//                  A model whose file is absent is skipped, with a message.
//   --only MODEL   one model: torus, fandisk, joint or bunny00 (or bunny)
//   --quick        torus and joint only
//   --repeat R     times and memory are the median of R runs (default 1);
//                  the quality figures are those of the first run
//   --no-cgal      vtm alone
//   --scale        vtm alone on bunny00 with K = 1 at 10^3, 10^4, 10^5
//                  vertices: the optimisation's time per iteration split into
//                  Delaunay, quadrature and vertex updates, the extraction,
//                  the total and the peak memory
//   --scale-max N  the largest size of --scale (default 1e5; 1e6 adds 10^6)
//   --tricks       vtm alone on each model (or --only's), once with the
//                  defaults, then with one trick of §3.6 changed at a time:
//                  refinement always and never, selective optimisation on, sliver removal
//                  on, improvement off, over-relaxation off (at 40 and at 50 iterations),
//                  capture threshold off, teleportation on, one thread;
//                  quality and time side by side
//   --cgal-edge E, --cgal-distance D, --cgal-manifold
//                  CGAL's criteria: edge_size = E s (default 1), facet_distance
//                  = D s (default 0.1), and make_mesh_3's manifold() option
//                  (default off: CGAL's default topology)
//   --cgal-graded  on a graded model (the bunny), CGAL's sizes follow vtm's
//                  sizing field mu instead of being uniform (see load_field)
//   --materials    several materials in one mesh (issue 16), below, instead
//                  of the models; --only spheres, bunny, boxes or blocks
//   --materials-vertices N   its vertex budget (default 10000)
//   --materials-gradation K  vtm's K there (default 0: uniform, as CGAL's)
//
// The models (vertex budget N, sizing):
//   torus    R = 1, r = 0.4, vtm::make_torus(1, 0.4, 128, 48), N = 1000,
//            uniform; written to a temporary OFF that both programs read
//   fandisk  fandisk.off, N = 3000, uniform, creases (20 degrees)
//   joint    joint.off,   N = 1200, uniform, creases (20 degrees)
//   bunny00  bunny00.off, N = 49000, vtm with K = 1; CGAL has no analogue of
//            the graded field mu = min_s [K |x - s| + lfs(s)], so its run is
//            uniform (labelled so in the output)
//
// vtm: vtm::read_surface, then vtm::mesh with Options{vertices = N,
// gradation = 0 (uniform) or 1 (bunny)}, every other option at its default
// (feature angle 20 degrees: vtm fits the creases it finds on every model).
//
// CGAL: the OFF read into a Polyhedron (Mesh_polyhedron_3), a
// Polyhedral_mesh_domain_with_features_3; detect_features(20) on fandisk and
// joint (CGAL's angle is, like vtm's, the angle between the normals of the
// two faces of an edge, so 20 is the same criterion as vtm's default; the
// torus has no edge above 7.5 degrees, and the bunny's 20-degree "creases"
// are 343 scattered edges of scanning noise that a CGAL user would not
// protect). make_mesh_3 with no_perturb(), no_exude() and the criteria
//   facet_angle 25, cell_radius_edge_ratio 3,
//   cell_size = facet_size = edge_size = s, facet_distance = s / 10
// (the ratio of CGAL's own polyhedral example), then
// odt_optimize_mesh_3(max_iteration_number = 100, default convergence 0.02
// and freeze bound 0.01, no time limit), perturb_mesh_3 and exude_mesh_3 with
// their defaults (no time limit, sliver bound 0: as long as they improve).
// s is found first, in separate child processes, by a secant search on
// log(vertices) against log(s) using the cheap refinement alone (no
// optimiser; the optimisers do not add or remove vertices, but may change
// which ones the complex uses by a few), stopping within 1.5% of N or after
// 8 passes, keeping the closest. Only the final run is timed. The C3T3 is
// converted to a vtm::TetMesh: the cells in the complex, their vertices
// renumbered in order of first use, every tet positively oriented (two
// vertices swapped when its volume is negative).
//
// How it measures. Every run is a forked child process that starts from the
// file name: it gives the heap the parent had freed back to the system
// (malloc_trim), resets the kernel's peak-RSS counter (writes 5 to
// /proc/self/clear_refs), reads the baseline VmRSS, reads the input and
// meshes it (timed with steady_clock; the CGAL phases are read, domain
// construction with feature detection, refinement, odt, perturb and exude),
// and reads VmHWM: "peak MB" is VmHWM - baseline, the memory the mesher
// allocated at its peak, input included. The quality report is computed
// after that, outside the measurement, and sent back through a pipe. Wall
// time; "cpu" is the child's user + system time over the same span (vtm may
// use both cores; CGAL runs sequentially, Sequential_tag).
//
// --materials: the inputs of tests/material_fixtures.h, each a list of
// closed surfaces, one material each (labels 1, 2, ...):
//   spheres  nested_spheres(): radii 1, 0.75, 0.5, 0.25, four materials
//   bunny    inside_sphere(bunny00.off): the bunny (2) in a sphere (1);
//            skipped, with a message, when --models has no bunny00.off
//   boxes    two_boxes(): two unit cubes sharing a face
//   blocks   three_blocks(): three blocks meeting along a line
// vtm: vtm::mesh(surfaces, Options{vertices = N, gradation = K}), the other
// options at their defaults, timed around that call alone (the surfaces are
// in memory; it checks them and builds their complex itself). CGAL:
// cgal_materials.h, a Polyhedral_complex_mesh_domain_3 whose patches are
// vtm::build_material_complex's triangles grouped by their pair of labels
// (built in the parent, an input like a user's patch files), with
// detect_features(20) on the boxes and blocks and detect_borders() alone on
// the smooth spheres and bunny; the criteria, the optimisers and the size
// search as for the models (s tuned to N vertices), timed from making the
// patches' Polyhedra to the end of exude. Both runs are children as above.
// The figures, by the same code for both (fill_materials): per input the
// whole mesh (vertices, tets, volume, radius ratio min and mean, min
// dihedral, slivers below 0.25, and the problems check_mesh finds in the
// mesh with its tet_refs: every material's own boundary must be a closed
// 2-manifold; vtm's mesh is checked as it comes, its triangles the boundary
// and interfaces with their refs, CGAL's has tets and labels only), and per
// material its tets (vtm's tet_refs, CGAL's subdomain index) measured with
// tet_shape, its volume against its region's in the input (the divergence
// theorem over the complex's triangles, counted for the label behind and
// against the one in front), and the check_mesh problems of its sub-mesh
// (its tets alone); then the vtm/CGAL
// ratios of tets, radius ratio min and mean and min dihedral per row, of
// time per input, and a summary.
//
// Exit codes: 0, 64 for a bad option, 70 when a run failed (the tables are
// still printed, the failed run marked).
//
// Build: the Makefile's bench rule (linked with libvtm.a, -lgmpxx -lgmp
// -lmpfr). CGAL's headers make this file slow to compile (a minute or two).
// The child-process measurement (bench_util.h) and the CGAL peer
// (cgal_peer.h) are shared with the sweep (sweep.cpp).

// CGAL first: cgal_peer.h turns CGAL's assertions off before its headers.
#include "bench/cgal_peer.h"
// After cgal_peer.h: the complex domain, the per-material figures.
#include "bench/cgal_materials.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "bench/bench_util.h"
#include "tests/material_fixtures.h"
#include "vtm.h"
#include "vtm/io/atomic_file.h"
#include "vtm/mesher.h"
#include "vtm/report/quality.h"

namespace {

using namespace bench;

constexpr double kFeatureAngle = 20.0;  // vtm's default, used for CGAL too

// ---- vtm -------------------------------------------------------------------

// A run's phases and counts from vtm's MeshInfo.
void record_info(const vtm::MeshInfo& info, Run& r) {
  for (const auto& ph : info.seconds) r.add_phase(ph.first.c_str(), ph.second);
  r.iterations = info.iterations;
  r.sec_delaunay = info.seconds_delaunay;
  r.sec_quadrature = info.seconds_quadrature;
  r.sec_update = info.seconds_update;
  r.last_move = info.last_move;
  r.crease_edges = double(info.crease_edges);
  r.corners = double(info.corners);
  r.dropped = double(info.dropped_vertices);
}

// tweak (may be empty) changes the options after vertices and gradation.
void run_vtm(const std::string& path, size_t n, double gradation, bool quality, Run& r,
             const std::function<void(vtm::Options&)>& tweak = {}) {
  const Marker m = start();
  const Clock::time_point t0 = Clock::now();
  vtm::Surface surface = vtm::read_surface(path);
  r.add_phase("read", since(t0));
  vtm::Options o;
  o.vertices = n;
  o.gradation = gradation;
  if (tweak) tweak(o);
  vtm::MeshInfo info;
  vtm::TetMesh mesh = vtm::mesh(surface, o, &info);
  stop(m, r);
  record_info(info, r);
  if (quality) {
    fill_quality(mesh, surface, r);
  } else {
    r.vertices = double(mesh.num_vertices());
    r.tets = double(mesh.num_tets());
  }
}

// ---- printing ---------------------------------------------------------------

void row(const char* label, const std::string& a, const std::string& b) {
  std::printf("  %-34s %14s %14s\n", label, a.c_str(), b.c_str());
}

// CGAL's criteria at its size s, its features and sizing (setup, as
// printed), its optimisers' return codes (c may be null: not run), then the
// size search's passes (tuned may be null: none).
void print_cgal_setup(const Run* c, const Tuned* tuned, const std::string& setup) {
  if (c) {
    std::printf(
        "  CGAL: s = %.6g = cell_size = facet_size, edge_size = %.6g, facet_distance = %.6g,%s "
        "%s\n",
        c->size, g_cgal.edge * c->size, g_cgal.distance * c->size,
        g_cgal.manifold ? " manifold()," : "", setup.c_str());
    std::printf("  CGAL optimisers: %s\n", c->codes);
  }
  if (tuned && tuned->ok) {
    std::printf("  CGAL size search (refinement only, %.1f s):", tuned->seconds);
    for (const auto& p : tuned->passes) std::printf(" s=%.5g->%.0f", p.first, p.second);
    std::printf("\n");
  }
}

struct Model {
  const char* name;
  std::string path;  // empty for the generated torus until written
  size_t n;
  double gradation;
  bool cgal_features;
  const char* sizing;  // as printed
};

struct Summary {
  std::string name;
  bool has_vtm = false, has_cgal = false;
  Run vtm, cgal;
};

void print_model(const Model& m, const Summary& s, const Tuned* tuned, bool no_cgal) {
  const Run& v = s.vtm;
  const Run& c = s.cgal;
  const bool hv = s.has_vtm && v.ok, hc = s.has_cgal && c.ok;
  char graded[96];
  std::snprintf(graded, sizeof graded, "K = %g (CGAL: the same field, --cgal-graded)", m.gradation);
  std::printf("\n== %s  (%s)  N = %zu, vtm sizing %s\n", m.name, m.path.c_str(), m.n,
              g_cgal_graded && m.gradation > 0 ? graded : m.sizing);
  if (s.has_vtm && !v.ok) std::printf("  vtm FAILED: %s\n", v.error);
  if (s.has_cgal && !c.ok) std::printf("  CGAL FAILED: %s\n", c.error);
  if (!no_cgal && tuned && !tuned->ok)
    std::printf("  CGAL size search FAILED: %s\n", tuned->error.c_str());
  auto V = [&](const char* f, double x) { return hv ? fmt(f, x) : std::string("-"); };
  auto C = [&](const char* f, double x) { return hc ? fmt(f, x) : std::string("-"); };
  row("", "vtm", no_cgal ? "" : "CGAL");
  row("vertices", V("%.0f", v.vertices), C("%.0f", c.vertices));
  row("tets", V("%.0f", v.tets), C("%.0f", c.tets));
  row("radius ratio min", V("%.4f", v.rr_min), C("%.4f", c.rr_min));
  row("radius ratio mean", V("%.4f", v.rr_mean), C("%.4f", c.rr_mean));
  row("dihedral min (deg)", V("%.2f", v.dih_min), C("%.2f", c.dih_min));
  row("dihedral max (deg)", V("%.2f", v.dih_max), C("%.2f", c.dih_max));
  row("slivers (rr < 0.25)", V("%.0f", v.slivers), C("%.0f", c.slivers));
  row("validity problems", V("%.0f", v.problems), C("%.0f", c.problems));
  row("surface distance mean (% diag)", V("%.4f", v.dist_mean), C("%.4f", c.dist_mean));
  row("surface distance max (% diag)", V("%.4f", v.dist_max), C("%.4f", c.dist_max));
  row("time total (s)", V("%.3f", v.total), C("%.3f", c.total));
  if (hv) {
    for (int i = 0; i < v.num_phases; ++i) {
      const std::string label = std::string("  vtm ") + v.phase_name[i];
      row(label.c_str(), fmt("%.3f", v.phase_sec[i]), "");
      if (std::strcmp(v.phase_name[i], "optimise") == 0) {
        row("    delaunay", fmt("%.3f", v.sec_delaunay), "");
        row("    quadrature", fmt("%.3f", v.sec_quadrature), "");
        row("    vertex updates", fmt("%.3f", v.sec_update), "");
        row("    iterations", fmt("%.0f", v.iterations), "");
      }
    }
  }
  if (hc)
    for (int i = 0; i < c.num_phases; ++i) {
      const std::string label = std::string("  CGAL ") + c.phase_name[i];
      row(label.c_str(), "", fmt("%.3f", c.phase_sec[i]));
    }
  row("cpu (s)", V("%.3f", v.cpu), C("%.3f", c.cpu));
  row("peak MB", V("%.1f", v.peak_mb), C("%.1f", c.peak_mb));
  if (hv && v.problems > 0) std::printf("  vtm first problem: %s\n", v.first_problem);
  if (hc && c.problems > 0) std::printf("  CGAL first problem: %s\n", c.first_problem);
  if (hv)
    std::printf(
        "  vtm: %.0f crease edges, %.0f corners, %.0f vertices dropped by the extraction, last "
        "move %.3g\n",
        v.crease_edges, v.corners, v.dropped, v.last_move);
  const std::string setup =
      std::string(m.cgal_features ? "detect_features(20)" : "no feature detection") + ", " +
      (m.gradation > 0 ? (g_cgal_graded ? "graded: sizes times vtm's mu(x) / mu_ref (--cgal-graded)"
                                        : "uniform (no analogue of vtm's K)")
                       : "uniform");
  print_cgal_setup(hc ? &c : nullptr, tuned, setup);
  if (hv && hc)
    std::printf(
        "  ratios: CGAL/vtm time %.2f (cpu %.2f), CGAL/vtm memory %.2f, min rr vtm-CGAL %+.4f, "
        "mean rr vtm-CGAL %+.4f\n",
        c.total / v.total, c.cpu / v.cpu, c.peak_mb / v.peak_mb, v.rr_min - c.rr_min,
        v.rr_mean - c.rr_mean);
}

void print_summary(const std::vector<Summary>& all, bool no_cgal) {
  std::printf(
      "\n== summary (radius ratio min/mean, dihedral min/max in degrees, surface distance mean/max "
      "%% of the diagonal)\n");
  std::printf("%-8s %-4s %7s %8s %13s %13s %5s %4s %15s %8s %8s\n", "model", "who", "verts", "tets",
              "rr min/mean", "dih min/max", "sliv", "bad", "dist mean/max", "time s", "peak MB");
  auto line = [](const std::string& name, const char* who, const Run& r) {
    if (!r.ok) {
      std::printf("%-8s %-4s FAILED: %s\n", name.c_str(), who, r.error);
      return;
    }
    std::printf(
        "%-8s %-4s %7.0f %8.0f %6.4f/%6.4f %6.2f/%6.2f %5.0f %4.0f %7.4f/%7.4f %8.3f %8.1f\n",
        name.c_str(), who, r.vertices, r.tets, r.rr_min, r.rr_mean, r.dih_min, r.dih_max, r.slivers,
        r.problems, r.dist_mean, r.dist_max, r.total, r.peak_mb);
  };
  for (const Summary& s : all) {
    if (s.has_vtm) line(s.name, "vtm", s.vtm);
    if (s.has_cgal) line(s.name, "CGAL", s.cgal);
  }
  if (no_cgal) return;
  std::printf("\n%-8s %12s %12s %12s %16s %16s\n", "model", "CGAL/vtm t", "CGAL/vtm cpu",
              "CGAL/vtm mem", "min rr vtm-CGAL", "mean rr vtm-CGAL");
  for (const Summary& s : all)
    if (s.has_vtm && s.has_cgal && s.vtm.ok && s.cgal.ok)
      std::printf("%-8s %12.2f %12.2f %12.2f %+16.4f %+16.4f\n", s.name.c_str(),
                  s.cgal.total / s.vtm.total, s.cgal.cpu / s.vtm.cpu,
                  s.cgal.peak_mb / s.vtm.peak_mb, s.vtm.rr_min - s.cgal.rr_min,
                  s.vtm.rr_mean - s.cgal.rr_mean);
}

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr,
               "bench_mesh: %s\n"
               "usage: bench_mesh [--models DIR] [--only torus|fandisk|joint|bunny00] [--quick]\n"
               "                  [--repeat R] [--no-cgal] [--cgal-edge E] [--cgal-distance D] "
               "[--cgal-manifold] [--cgal-graded]\n"
               "                  [--scale [--scale-max N]] [--tricks]\n"
               "       bench_mesh --materials [--materials-vertices N] [--materials-gradation K]\n"
               "                  [--only spheres|bunny|boxes|blocks] [--models DIR] [--repeat R] "
               "[--no-cgal]\n",
               msg);
  std::exit(64);
}

// Writes the torus as OFF (%.17g) through vtm's atomic file.
void write_off(const std::string& path, const vtm::Surface& s) {
  vtm::AtomicFile f(path);
  std::fprintf(f.stream(), "OFF\n%zu %zu 0\n", s.num_vertices(), s.num_triangles());
  for (size_t i = 0; i < s.num_vertices(); ++i)
    std::fprintf(f.stream(), "%.17g %.17g %.17g\n", s.points[3 * i], s.points[3 * i + 1],
                 s.points[3 * i + 2]);
  for (size_t t = 0; t < s.num_triangles(); ++t)
    std::fprintf(f.stream(), "3 %u %u %u\n", s.triangles[3 * t], s.triangles[3 * t + 1],
                 s.triangles[3 * t + 2]);
  f.commit();
}

int run_scale(const std::string& dir, double max_n, int repeat) {
  const std::string path = dir + "/bunny00.off";
  if (!file_exists(path)) {
    std::printf("bench_mesh --scale: %s is absent, nothing to do\n", path.c_str());
    return 0;
  }
  std::printf(
      "== scale: vtm on %s, K = 1, median of %d run(s); per-iteration seconds of the "
      "optimisation\n",
      path.c_str(), repeat);
  std::printf("%8s %8s %9s %5s %9s %9s %9s %9s %9s %9s %9s %9s %8s %8s %13s\n", "N", "verts",
              "tets", "iter", "dt/it", "quad/it", "upd/it", "optimise", "extract", "improve",
              "other", "total", "cpu", "peak MB", "rr min/mean");
  bool failed = false;
  for (double nd = 1e3; nd <= max_n * 1.0000001; nd *= 10) {
    const size_t n = size_t(std::llround(nd));
    const Run r = repeated(repeat, [&](Run& c) { run_vtm(path, n, 1.0, true, c); });
    if (!r.ok) {
      std::printf("%8zu FAILED: %s\n", n, r.error);
      failed = true;
      continue;
    }
    const double it = std::max(1, r.iterations);
    const double opt = r.phase("optimise"), ext = r.phase("extract"), imp = r.phase("improve");
    std::printf(
        "%8zu %8.0f %9.0f %5d %9.4f %9.4f %9.4f %9.3f %9.3f %9.3f %9.3f %9.3f %8.3f %8.1f "
        "%6.4f/%6.4f\n",
        n, r.vertices, r.tets, r.iterations, r.sec_delaunay / it, r.sec_quadrature / it,
        r.sec_update / it, opt, ext, imp, r.total - opt - ext - imp, r.total, r.cpu, r.peak_mb,
        r.rr_min, r.rr_mean);
    std::fflush(stdout);
  }
  std::printf(
      "(dt/it, quad/it, upd/it: the optimisation's Delaunay, quadrature and vertex-update seconds\n"
      " per iteration, the Delaunay overlapping the vertex updates on 2+ threads;\n"
      " optimise, extract and improve: the phases' totals; other: read, surface,\n"
      " sizing, sampling and sliver removal; total: wall seconds from reading the file to the\n"
      " final mesh)\n");
  return failed ? 70 : 0;
}

// --tricks: each trick of §3.6 (and the threads) switched off, or on when it
// is off by default (selective optimisation, teleportation, sliver removal), one at a time,
// on each model; vtm only.
int run_tricks(const std::vector<Model>& models, const std::string& only, int repeat) {
  struct Variant {
    const char* name;
    std::function<void(vtm::Options&)> tweak;
  };
  const std::vector<Variant> variants = {
      {"defaults", {}},
      {"refinement always",
       [](vtm::Options& o) { o.refinement = vtm::Options::Refinement::always; }},
      {"refinement never", [](vtm::Options& o) { o.refinement = vtm::Options::Refinement::never; }},
      {"+ selective 0.02", [](vtm::Options& o) { o.selective_move = 0.02; }},
      {"+ sliver removal", [](vtm::Options& o) { o.sliver_removal = true; }},
      {"no improvement", [](vtm::Options& o) { o.improvement = false; }},
      {"no over-relaxation", [](vtm::Options& o) { o.over_relaxation = 1; }},
      {"paper update, 50 it",
       [](vtm::Options& o) {
         o.over_relaxation = 1;
         o.iterations = 50;
       }},
      {"no capture threshold", [](vtm::Options& o) { o.capture_area = 0; }},
      {"+ teleport every 5", [](vtm::Options& o) { o.teleport_every = 5; }},
      {"1 thread", [](vtm::Options& o) { o.threads = 1; }},
  };
  std::printf("bench_mesh --tricks: vtm %s, one trick changed at a time; median of %d run(s)\n",
              vtm::version(), repeat);
  std::printf("%-8s %-20s %13s %7s %7s %9s %8s %8s %8s %8s %7s\n", "model", "variant",
              "rr min/mean", "dih min", "<0.25", "dist %", "optimise", "slivers", "improve",
              "total", "/dflt");
  bool failed = false;
  for (const Model& m : models) {
    if (!only.empty() && only != m.name) continue;
    if (!file_exists(m.path)) {
      std::printf("%-8s skipped, %s is absent\n", m.name, m.path.c_str());
      continue;
    }
    double base = 0;
    for (const Variant& v : variants) {
      const Run r =
          repeated(repeat, [&](Run& c) { run_vtm(m.path, m.n, m.gradation, true, c, v.tweak); });
      if (!r.ok) {
        std::printf("%-8s %-20s FAILED: %s\n", m.name, v.name, r.error);
        failed = true;
        continue;
      }
      if (base == 0) base = r.total;
      std::printf("%-8s %-20s %6.3f/%6.4f %7.2f %7.0f %9.4f %8.3f %8.3f %8.3f %8.3f %7.2f%s\n",
                  m.name, v.name, r.rr_min, r.rr_mean, r.dih_min, r.slivers, r.dist_mean,
                  r.phase("optimise"), r.phase("slivers"), r.phase("improve"), r.total,
                  r.total / base, r.problems > 0 ? "  INVALID" : "");
    }
  }
  std::printf(
      "(total: wall seconds from reading the file to the final mesh; /dflt: total over the\n"
      " defaults' total; <0.25: tets with radius ratio below 0.25; dist: mean distance between "
      "the\n"
      " mesh boundary and the input, %% of the bounding-box diagonal)\n");
  return failed ? 70 : 0;
}

// ---- several materials (--materials) ----------------------------------------

struct MaterialInput {
  const char* name;
  std::string what;                    // as printed
  std::vector<vtm::Surface> surfaces;  // one material each, labels 1, 2, ...
  double cgal_angle;                   // detect_features' angle; 0: borders only
  std::string skipped;                 // why it is not measured (empty: it is)
};

// vtm on the surfaces in memory, timed around vtm::mesh alone (it checks
// them and builds their complex itself).
void run_vtm_materials(const MaterialInput& in, size_t n, double gradation,
                       const vtm::Surface& boundary, MaterialRun& r) {
  const Marker m = start();
  vtm::Options o;
  o.vertices = n;
  o.gradation = gradation;
  vtm::MeshInfo info;
  const vtm::TetMesh mesh = vtm::mesh(in.surfaces, o, &info);
  stop(m, r);
  record_info(info, r);
  fill_materials(mesh, int(in.surfaces.size()), boundary, r);
}

struct MaterialSummary {
  std::string name;
  std::vector<double> volumes;  // the input regions', per label
  bool has_vtm = false, has_cgal = false;
  MaterialRun vtm, cgal;
};

// (mesh - input) / input, in percent.
double volume_error(double mesh, double input) {
  return input != 0 ? 100.0 * (mesh - input) / input : 0.0;
}

void material_line(const char* material, const char* who, const MaterialFigures& f,
                   double input_volume) {
  std::printf("  %-8s %-8s %7.0f %8.0f %10.5f %+9.3f %7.4f %7.4f %7.2f %6.0f %5.0f\n", material,
              who, f.vertices, f.tets, f.volume, volume_error(f.volume, input_volume), f.rr_min,
              f.rr_mean, f.dih_min, f.slivers, f.problems);
}

void ratio_line(const MaterialFigures& v, const MaterialFigures& c) {
  auto q = [](double a, double b) { return b > 0 ? fmt("%.2f", a / b) : std::string("-"); };
  std::printf("  %-8s %-8s %7s %8s %10s %9s %7s %7s %7s\n", "", "vtm/CGAL", "",
              q(v.tets, c.tets).c_str(), "", "", q(v.rr_min, c.rr_min).c_str(),
              q(v.rr_mean, c.rr_mean).c_str(), q(v.dih_min, c.dih_min).c_str());
}

// The whole mesh's figures as a MaterialFigures (its problems: check_mesh).
MaterialFigures whole_figures(const MaterialRun& r) {
  MaterialFigures f;
  f.vertices = r.vertices;
  f.tets = r.tets;
  f.volume = r.volume;
  f.rr_min = r.rr_min;
  f.rr_mean = r.rr_mean;
  f.dih_min = r.dih_min;
  f.slivers = r.slivers;
  f.problems = r.problems;
  return f;
}

void print_phases(const char* who, const Run& r) {
  std::printf("  %s phases (s):", who);
  for (int i = 0; i < r.num_phases; ++i)
    std::printf("%s %s %.3f", i ? "," : "", r.phase_name[i], r.phase_sec[i]);
  std::printf("\n");
}

void print_material_input(const MaterialInput& in, const MaterialSummary& s, const Tuned* tuned,
                          size_t n, double gradation) {
  const MaterialRun& v = s.vtm;
  const MaterialRun& c = s.cgal;
  const bool hv = s.has_vtm && v.ok, hc = s.has_cgal && c.ok;
  std::printf("\n== %s: %s; %zu materials, N = %zu, vtm K = %g, CGAL uniform\n", in.name,
              in.what.c_str(), in.surfaces.size(), n, gradation);
  double total = 0;
  std::printf("  input volumes:");
  for (size_t l = 0; l < s.volumes.size(); ++l) {
    std::printf(" %zu: %.6g", l + 1, s.volumes[l]);
    total += s.volumes[l];
  }
  std::printf("; all %.6g\n", total);
  if (s.has_vtm && !v.ok) std::printf("  vtm FAILED: %s\n", v.error);
  if (s.has_cgal && !c.ok) std::printf("  CGAL FAILED: %s\n", c.error);
  if (tuned && !tuned->ok) std::printf("  CGAL size search FAILED: %s\n", tuned->error.c_str());
  std::printf("  %-8s %-8s %7s %8s %10s %9s %7s %7s %7s %6s %5s\n", "material", "who", "verts",
              "tets", "volume", "vol err%", "rr min", "rr mean", "dih min", "sliv", "bad");
  for (int l = 0; l <= int(s.volumes.size()); ++l) {
    const std::string name = l == 0 ? "all" : std::to_string(l);
    const double input = l == 0 ? total : s.volumes[l - 1];
    const MaterialFigures fv = l == 0 ? whole_figures(v) : v.mat[l - 1];
    const MaterialFigures fc = l == 0 ? whole_figures(c) : c.mat[l - 1];
    if (hv) material_line(name.c_str(), "vtm", fv, input);
    if (hc) material_line(hv ? "" : name.c_str(), "CGAL", fc, input);
    if (hv && hc) ratio_line(fv, fc);
  }
  if (hv || hc) {
    std::printf("  time (s):");
    if (hv) std::printf(" vtm %.3f (cpu %.3f, peak %.1f MB)", v.total, v.cpu, v.peak_mb);
    if (hc)
      std::printf("%s CGAL %.3f (cpu %.3f, peak %.1f MB)", hv ? "," : "", c.total, c.cpu,
                  c.peak_mb);
    if (hv && hc) std::printf("; vtm/CGAL %.3f", v.total / c.total);
    std::printf("\n");
  }
  if (hv) print_phases("vtm", v);
  if (hc) print_phases("CGAL", c);
  for (const MaterialRun* r : {hv ? &v : nullptr, hc ? &c : nullptr}) {
    if (!r) continue;
    const char* who = r == &v ? "vtm" : "CGAL";
    if (r->problems > 0) std::printf("  %s first problem: %s\n", who, r->first_problem);
    if (r->first_material_problem[0])
      std::printf("  %s first problem of a material: %s\n", who, r->first_material_problem);
    if (r->unlabelled > 0) std::printf("  %s: %.0f tets without a material\n", who, r->unlabelled);
  }
  if (hv) std::printf("  vtm: %.0f crease edges, %.0f corners\n", v.crease_edges, v.corners);
  if (hv || hc) {
    std::printf("  surface distance mean/max (%% diag):");
    if (hv) std::printf(" vtm %.4f/%.4f", v.dist_mean, v.dist_max);
    if (hc) std::printf("%s CGAL %.4f/%.4f", hv ? "," : "", c.dist_mean, c.dist_max);
    std::printf("\n");
  }
  print_cgal_setup(hc ? &c : nullptr, tuned,
                   in.cgal_angle > 0 ? "detect_features(20)" : "detect_borders()");
}

// The largest |volume error| of a material, in percent.
double worst_volume_error(const MaterialRun& r, const std::vector<double>& volumes) {
  double w = 0;
  for (int l = 0; l < r.materials; ++l)
    w = std::max(w, std::fabs(volume_error(r.mat[l].volume, volumes[l])));
  return w;
}

void print_material_summary(const std::vector<MaterialSummary>& all, bool no_cgal) {
  std::printf(
      "\n== summary (whole meshes; vol err: the largest |volume error| of a material, %%; bad: "
      "check_mesh's problems with the materials)\n");
  std::printf("%-7s %-4s %7s %8s %13s %7s %5s %5s %8s %8s %8s\n", "input", "who", "verts", "tets",
              "rr min/mean", "dih min", "sliv", "bad", "vol err", "time s", "peak MB");
  auto line = [](const MaterialSummary& s, const char* who, const MaterialRun& r) {
    if (!r.ok) {
      std::printf("%-7s %-4s FAILED: %s\n", s.name.c_str(), who, r.error);
      return;
    }
    std::printf("%-7s %-4s %7.0f %8.0f %6.4f/%6.4f %7.2f %5.0f %5.0f %8.3f %8.3f %8.1f\n",
                s.name.c_str(), who, r.vertices, r.tets, r.rr_min, r.rr_mean, r.dih_min, r.slivers,
                r.problems, worst_volume_error(r, s.volumes), r.total, r.peak_mb);
  };
  for (const MaterialSummary& s : all) {
    if (s.has_vtm) line(s, "vtm", s.vtm);
    if (s.has_cgal) line(s, "CGAL", s.cgal);
  }
  if (no_cgal) return;
  std::printf(
      "\n== vtm/CGAL ratios (time, cpu; radius ratio min and mean, min dihedral of the whole mesh; "
      "per material: the vtm/CGAL rows above)\n");
  std::printf("%-7s %10s %10s %10s %10s %10s\n", "input", "time", "cpu", "rr min", "rr mean",
              "dih min");
  for (const MaterialSummary& s : all)
    if (s.has_vtm && s.has_cgal && s.vtm.ok && s.cgal.ok)
      std::printf("%-7s %10.3f %10.3f %10.2f %10.2f %10.2f\n", s.name.c_str(),
                  s.vtm.total / s.cgal.total, s.vtm.cpu / s.cgal.cpu, s.vtm.rr_min / s.cgal.rr_min,
                  s.vtm.rr_mean / s.cgal.rr_mean, s.vtm.dih_min / s.cgal.dih_min);
}

int run_materials(const std::string& dir, const std::string& only, size_t n, double gradation,
                  int repeat, bool no_cgal) {
  std::printf(
      "bench_mesh --materials: vtm %s against CGAL %s Mesh_3 (Polyhedral_complex_mesh_domain_3, "
      "make_mesh_3 + odt + perturb + exude), %d run(s) each%s\n",
      vtm::version(), CGAL_VERSION_STR, repeat, no_cgal ? " (vtm only)" : "");
  std::vector<MaterialInput> inputs;
  inputs.push_back({"spheres", "4 nested spheres of radii 1, 0.75, 0.5, 0.25",
                    fixtures::nested_spheres(), 0.0, ""});
  const std::string bunny = dir + "/bunny00.off";
  MaterialInput b{"bunny", "bunny00.off inside a sphere", {}, 0.0, ""};
  if (!file_exists(bunny)) {
    b.skipped = bunny + " is absent";
  } else if (only.empty() || only == "bunny") {
    try {
      b.surfaces = fixtures::inside_sphere(vtm::read_surface(bunny));
    } catch (const std::exception& e) {
      b.skipped = e.what();
    }
  }
  inputs.push_back(b);
  inputs.push_back(
      {"boxes", "two unit cubes sharing the face x = 1", fixtures::two_boxes(), kFeatureAngle, ""});
  inputs.push_back({"blocks", "three blocks meeting along the line x = y = 1",
                    fixtures::three_blocks(), kFeatureAngle, ""});

  std::vector<MaterialSummary> all;
  bool failed = false;
  for (const MaterialInput& in : inputs) {
    if (!only.empty() && only != in.name) continue;
    if (!in.skipped.empty()) {
      std::printf("\n== %s: skipped, %s\n", in.name, in.skipped.c_str());
      continue;
    }
    MaterialSummary s;
    s.name = in.name;
    vtm::MaterialComplex mc;
    try {
      mc = vtm::build_material_complex(in.surfaces, {});
    } catch (const std::exception& e) {
      std::printf("\n== %s: the input complex FAILED: %s\n", in.name, e.what());
      failed = true;
      continue;
    }
    s.volumes = region_volumes(mc);
    const vtm::Surface boundary = complex_boundary(mc);
    s.vtm = repeated<MaterialRun>(
        repeat, [&](MaterialRun& r) { run_vtm_materials(in, n, gradation, boundary, r); });
    s.has_vtm = true;
    failed |= !s.vtm.ok;
    Tuned tuned;
    if (!no_cgal) {
      double volume = 0;
      for (double v : s.volumes) volume += v;
      tuned = tune_cgal_materials(mc, in.cgal_angle, n, volume);
      if (tuned.ok) {
        s.cgal = repeated<MaterialRun>(
            repeat, [&](MaterialRun& r) { run_cgal_materials(mc, in.cgal_angle, tuned.size, r); });
        s.has_cgal = true;
        failed |= !s.cgal.ok;
      } else {
        failed = true;
      }
    }
    print_material_input(in, s, no_cgal ? nullptr : &tuned, n, gradation);
    all.push_back(s);
  }
  print_material_summary(all, no_cgal);
  return failed ? 70 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dir = "/tmp/models", only;
  bool quick = false, no_cgal = false, scale = false, tricks = false, materials = false;
  int repeat = 1;
  double scale_max = 1e5;
  size_t materials_n = 10000;
  double materials_k = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage((a + " needs a value").c_str());
      return argv[++i];
    };
    // The next argument as a number in [lo, hi] ((lo, hi] when lo_open), an
    // integer when integral; usage() otherwise.
    auto number = [&](double lo, double hi, bool integral, bool lo_open = false) {
      const std::string v = value();
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || *end || !(lo_open ? x > lo : x >= lo) || !(x <= hi) ||
          (integral && x != std::floor(x)))
        usage((a + " wants " + (integral ? "an integer" : "a number") + " in " +
               (lo_open ? "(" : "[") + fmt("%g", lo) + ", " + fmt("%g", hi) + "], not '" + v + "'")
                  .c_str());
      return x;
    };
    if (a == "--models")
      dir = value();
    else if (a == "--only")
      only = value();
    else if (a == "--quick")
      quick = true;
    else if (a == "--no-cgal")
      no_cgal = true;
    else if (a == "--scale")
      scale = true;
    else if (a == "--tricks")
      tricks = true;
    else if (a == "--materials")
      materials = true;
    else if (a == "--materials-vertices")
      materials_n = size_t(number(100, 1e7, true));
    else if (a == "--materials-gradation")
      materials_k = number(0, 10, false);
    else if (a == "--cgal-manifold")
      g_cgal.manifold = true;
    else if (a == "--cgal-graded")
      g_cgal_graded = true;
    else if (a == "--cgal-edge")
      g_cgal.edge = number(0, 10, false, true);
    else if (a == "--cgal-distance")
      g_cgal.distance = number(0, 10, false, true);
    else if (a == "--repeat")
      repeat = int(number(1, 100, true));
    else if (a == "--scale-max")
      scale_max = number(1e3, 1e7, false);
    else if (a == "-h" || a == "--help") {
      std::printf(
          "usage: bench_mesh [--models DIR] [--only torus|fandisk|joint|bunny00] [--quick]\n"
          "                  [--repeat R] [--no-cgal] [--cgal-edge E] [--cgal-distance D] "
          "[--cgal-manifold] [--cgal-graded]\n"
          "                  [--scale [--scale-max N]] [--tricks]\n"
          "       bench_mesh --materials [--materials-vertices N] [--materials-gradation K]\n"
          "                  [--only spheres|bunny|boxes|blocks] [--models DIR] [--repeat R] "
          "[--no-cgal]\n"
          "(details: the comment at the top of bench/bench_mesh.cpp)\n");
      return 0;
    } else
      usage(("unknown argument '" + a + "'").c_str());
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  if (materials) {
    if (only == "bunny00") only = "bunny";
    if (!only.empty() && only != "spheres" && only != "bunny" && only != "boxes" &&
        only != "blocks")
      usage(("--only: unknown input '" + only + "' (spheres, bunny, boxes, blocks)").c_str());
    return run_materials(dir, only, materials_n, materials_k, repeat, no_cgal);
  }
  if (only == "bunny") only = "bunny00";
  if (!only.empty() && only != "torus" && only != "fandisk" && only != "joint" && only != "bunny00")
    usage(("--only: unknown model '" + only + "' (torus, fandisk, joint, bunny00)").c_str());

  if (scale) return run_scale(dir, scale_max, repeat);

  std::vector<Model> models = {
      {"torus", "", 1000, 0.0, false, "uniform (K = 0)"},
      {"fandisk", dir + "/fandisk.off", 3000, 0.0, true, "uniform (K = 0), creases"},
      {"joint", dir + "/joint.off", 1200, 0.0, true, "uniform (K = 0), creases"},
      {"bunny00", dir + "/bunny00.off", 49000, 1.0, false, "K = 1 (CGAL: uniform)"},
  };

  // The generated torus, written where both programs read it.
  char tmpl[] = "/tmp/bench_mesh_XXXXXX";
  std::string tmpdir;
  bool need_torus = (only.empty() || only == "torus");
  if (need_torus) {
    if (!mkdtemp(tmpl)) {
      std::fprintf(stderr, "bench_mesh: cannot create a temporary directory: %s\n",
                   std::strerror(errno));
      return 73;
    }
    tmpdir = tmpl;
    models[0].path = tmpdir + "/torus.off";
    try {
      write_off(models[0].path, vtm::make_torus(1, 0.4, 128, 48));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_mesh: %s\n", e.what());
      return 73;
    }
  }

  if (tricks) {
    const int rc = run_tricks(models, only, repeat);
    if (!tmpdir.empty()) {
      std::remove(models[0].path.c_str());
      rmdir(tmpdir.c_str());
    }
    return rc;
  }

  std::printf(
      "bench_mesh: vtm %s against CGAL %s Mesh_3 (make_mesh_3 + odt + perturb + exude), %d run(s) "
      "each%s\n",
      vtm::version(), CGAL_VERSION_STR, repeat, no_cgal ? " (vtm only)" : "");
  std::vector<Summary> all;
  bool failed = false;
  for (const Model& m : models) {
    if (!only.empty() && only != m.name) continue;
    if (quick && only.empty() && std::strcmp(m.name, "torus") != 0 &&
        std::strcmp(m.name, "joint") != 0)
      continue;
    if (!file_exists(m.path)) {
      std::printf("\n== %s: skipped, %s is absent\n", m.name, m.path.c_str());
      continue;
    }
    Summary s;
    s.name = m.name;
    s.vtm = repeated(repeat, [&](Run& r) { run_vtm(m.path, m.n, m.gradation, true, r); });
    s.has_vtm = true;
    failed |= !s.vtm.ok;
    Tuned tuned;
    if (!no_cgal) {
      double volume = 0;
      try {
        volume = surface_volume(vtm::read_surface(m.path));
      } catch (const std::exception& e) {
        tuned.error = e.what();
      }
      g_grade_k = m.gradation;
      g_grade_n = m.n;
      const double angle = m.cgal_features ? kFeatureAngle : 0.0;
      if (volume > 0) tuned = tune_cgal(m.path, angle, m.n, volume);
      if (tuned.ok) {
        s.cgal = repeated(repeat, [&](Run& r) { run_cgal(m.path, angle, tuned.size, r); });
        s.has_cgal = true;
        failed |= !s.cgal.ok;
      } else {
        failed = true;
      }
    }
    print_model(m, s, no_cgal ? nullptr : &tuned, no_cgal);
    all.push_back(s);
  }
  print_summary(all, no_cgal);
  if (!tmpdir.empty()) {
    std::remove(models[0].path.c_str());
    rmdir(tmpdir.c_str());
  }
  return failed ? 70 : 0;
}
