// Benchmark of the sizing field (paper §3.3-3.4): grid construction, fast
// marching side by side with the exact evaluation (the point of §3.3 is
// the speed-up), and the error-diffusion sampling.
//
// Usage:
//   bench_sizing [SURFACE] [--sizes 64,128,256] [--repeat R] [--exact-cap M] [-k K] [--wall]
// SURFACE defaults to /tmp/models/data/meshes/bunny00.off (CGAL's demo data,
// package libcgal-demo: tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C
// /tmp/models); when it cannot be read, a built-in torus (R = 1, r = 0.4)
// is used instead, with a message.
//
// For each size N the grid has N nodes along the longest side of the
// bounding box (two of them margin cells on each side, as make_grid) and
// cubic cells. Times are process CPU time (wall time with --wall). Per
// size, each timing is the median of R runs (default 3):
//   flags     inside/outside of every node (one exact line query per x-line)
//   FM        sizing_by_fast_marching from the lfs samples
//   exact     ExactSizing::eval (minimum over all samples, pruned with the
//             kd-tree) at the inside nodes; when there are more than M
//             inside nodes (default 1,000,000), at M of them drawn at random
//             (fixed seed) and the time extrapolated to all inside nodes
//             (marked '*')
//   speed-up  exact time (for all inside nodes) / FM time (FM covers every
//             node of the grid, inside or not: the mesher needs both)
//   us/node   FM time per grid node, exact time per evaluated node
//   max err   the largest |FM - exact| / exact over the evaluated nodes
//   >1%       the share of evaluated nodes where that error exceeds 1%
//   sample    initial_sampling of 1K, 10K and 100K points on the field
// The surface preparation (validation, features, lfs) is timed once.
#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "vtm.h"
#include "vtm/sizing/initial_sampling.h"
#include "vtm/domain/inside.h"
#include "vtm/mesher.h"
#include "vtm/sizing/sizing_field.h"

namespace {

// The clock: the process's CPU time by default (the code is single
// threaded, and CPU time is less disturbed by other work on a shared
// machine), or wall time with --wall.
bool g_wall = false;

struct Clock {
  static double now() {
    timespec ts;
    clock_gettime(g_wall ? CLOCK_MONOTONIC : CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
  }
};

double seconds_since(double t0) { return Clock::now() - t0; }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// N nodes along the longest side, two margin cells each side, centred.
vtm::GridSpec grid_of_size(const double lo[3], const double hi[3], int N) {
  double extent[3], longest = 0;
  for (int k = 0; k < 3; ++k) longest = std::max(longest, extent[k] = hi[k] - lo[k]);
  vtm::GridSpec g;
  g.h = longest / (N - 1 - 4);
  for (int k = 0; k < 3; ++k) {
    g.n[k] = std::min(N, int(std::ceil(extent[k] / g.h - 1e-9)) + 1 + 4);
    g.origin[k] = lo[k] - 0.5 * (g.h * (g.n[k] - 1) - extent[k]);
  }
  return g;
}

std::vector<int> parse_sizes(const char* s) {
  std::vector<int> out;
  while (*s) {
    char* end = nullptr;
    const long v = std::strtol(s, &end, 10);
    if (end == s || v < 8 || v > 1024) {
      std::fprintf(stderr, "bench_sizing: bad --sizes\n");
      std::exit(64);
    }
    out.push_back(int(v));
    s = *end == ',' ? end + 1 : end;
  }
  return out;
}

std::string fmt_time(double s) {
  char buf[32];
  if (s < 1)
    std::snprintf(buf, sizeof buf, "%.1f ms", s * 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.2f s", s);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = "/tmp/models/data/meshes/bunny00.off";
  std::vector<int> sizes = {64, 128, 256};
  int repeat = 3;
  size_t exact_cap = 1000000;
  vtm::Options options;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--sizes" && a + 1 < argc)
      sizes = parse_sizes(argv[++a]);
    else if (arg == "--repeat" && a + 1 < argc)
      repeat = std::max(1, std::atoi(argv[++a]));
    else if (arg == "--exact-cap" && a + 1 < argc)
      exact_cap = size_t(std::max(1000L, std::atol(argv[++a])));
    else if (arg == "--wall")
      g_wall = true;
    else if (arg == "-k" && a + 1 < argc)
      options.gradation = std::atof(argv[++a]);
    else if (arg.size() > 1 && arg[0] == '-') {
      std::fprintf(stderr,
                   "usage: bench_sizing [SURFACE] [--sizes 64,128,256] [--repeat R] "
                   "[--exact-cap M] [-k K] [--wall]\n");
      return 64;
    } else
      path = arg;
  }

  vtm::Surface surface;
  std::string name = path;
  try {
    surface = vtm::read_surface(path);
  } catch (const vtm::Error& e) {
    std::printf("cannot read %s (%s): using the built-in torus R = 1, r = 0.4 instead\n",
                path.c_str(), e.what());
    surface = vtm::make_torus(1.0, 0.4, 128, 64);
    name = "built-in torus";
  }
  vtm::MeshInfo info;
  auto t0 = Clock::now();
  const vtm::Domain domain = vtm::prepare_domain(surface, options, info);
  const double t_prepare = seconds_since(t0);
  vtm::BoundarySizes boundary;
  boundary.xyz = domain.lfs.samples();
  boundary.lfs = domain.lfs.sample_lfs();
  std::printf(
      "%s: %zu vertices, %zu triangles; %zu lfs samples, lfs %.4g .. %.4g (median %.4g); "
      "K = %g\n",
      name.c_str(), domain.surface.num_vertices(), domain.surface.num_triangles(), boundary.size(),
      info.lfs_min, info.lfs_max, info.lfs_median, options.gradation);
  std::printf("surface preparation (validation, features, lfs): %.2f s\n", t_prepare);
  std::printf(
      "timings: %s time, median of %d runs; '*' = exact evaluated at a random subset of at most "
      "%zu "
      "inside nodes, time extrapolated\n\n",
      g_wall ? "wall" : "process CPU", repeat, exact_cap);
  std::printf("%-5s %-13s %10s %10s %10s %11s %9s %13s %9s %8s %9s %9s %9s\n", "grid", "nodes",
              "inside", "flags", "FM", "exact", "speed-up", "us/node FM|ex", "max err", ">1%",
              "1K pts", "10K pts", "100K pts");

  const vtm::ExactSizing exact(boundary, options.gradation);
  auto in_domain = [&](const double* p) { return vtm::inside(domain.tree, p); };
  for (int N : sizes) {
    const vtm::GridSpec g = grid_of_size(domain.report.lo, domain.report.hi, N);
    std::vector<double> t_flags, t_fm, t_exact, t_sample[3];
    std::vector<uint8_t> flags;
    vtm::SizingGrid field;
    for (int r = 0; r < repeat; ++r) {
      t0 = Clock::now();
      flags = vtm::inside_flags(g, domain.tree);
      t_flags.push_back(seconds_since(t0));
      t0 = Clock::now();
      field = vtm::sizing_by_fast_marching(g, boundary, options.gradation, flags);
      t_fm.push_back(seconds_since(t0));
    }
    std::vector<uint32_t> inside_nodes;
    for (size_t node = 0; node < flags.size(); ++node)
      if (flags[node]) inside_nodes.push_back(uint32_t(node));
    // The nodes the exact evaluation visits.
    std::vector<uint32_t> probe = inside_nodes;
    const bool subset = probe.size() > exact_cap;
    if (subset) {
      std::mt19937_64 rng(12345);
      std::shuffle(probe.begin(), probe.end(), rng);
      probe.resize(exact_cap);
      std::sort(probe.begin(), probe.end());  // memory order, as a full sweep
    }
    double worst = 0;
    size_t over = 0;
    for (int r = 0; r < repeat; ++r) {
      t0 = Clock::now();
      double w = 0;
      size_t o = 0;
      for (uint32_t node : probe) {
        const int i = int(node % uint32_t(g.n[0])),
                  j = int(node / uint32_t(g.n[0]) % uint32_t(g.n[1])),
                  k = int(node / (uint32_t(g.n[0]) * uint32_t(g.n[1])));
        double x[3];
        g.position(i, j, k, x);
        const double e = exact.eval(x);
        const double err = std::abs(field.mu[node] - e) / e;
        w = std::max(w, err);
        o += err > 0.01;
      }
      t_exact.push_back(seconds_since(t0) * double(inside_nodes.size()) / double(probe.size()));
      worst = w;
      over = o;
    }
    const size_t counts[3] = {1000, 10000, 100000};
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < repeat; ++r) {
        t0 = Clock::now();
        const std::vector<double> pts = vtm::initial_sampling(field, counts[c], 1, in_domain);
        t_sample[c].push_back(seconds_since(t0));
        if (pts.size() != 3 * counts[c]) {
          std::fprintf(stderr, "bench_sizing: sampling returned %zu points\n", pts.size() / 3);
          return 70;
        }
      }
    char nodes[32], pct[16];
    std::snprintf(nodes, sizeof nodes, "%dx%dx%d", g.n[0], g.n[1], g.n[2]);
    std::snprintf(pct, sizeof pct, "%.3f%%", worst * 100);
    const double fm = median(t_fm), ex = median(t_exact);
    char speed[16];
    std::snprintf(speed, sizeof speed, "%.1fx", ex / fm);
    char per_node[32];
    std::snprintf(per_node, sizeof per_node, "%.2f|%.2f", fm * 1e6 / double(g.num_nodes()),
                  ex * 1e6 / double(inside_nodes.size()));
    char share[16];
    std::snprintf(share, sizeof share, "%.4f%%", 100.0 * double(over) / double(probe.size()));
    std::printf("%-5d %-13s %10zu %10s %10s %10s%s %9s %13s %9s %8s %9s %9s %9s\n", N, nodes,
                inside_nodes.size(), fmt_time(median(t_flags)).c_str(), fmt_time(fm).c_str(),
                fmt_time(ex).c_str(), subset ? "*" : " ", speed, per_node, pct, share,
                fmt_time(median(t_sample[0])).c_str(), fmt_time(median(t_sample[1])).c_str(),
                fmt_time(median(t_sample[2])).c_str());
    std::fflush(stdout);
  }
  return 0;
}
