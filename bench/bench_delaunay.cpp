// Benchmark of vtm's 3D Delaunay kernel against CGAL's Delaunay_triangulation_3
// (Exact_predicates_inexact_constructions_kernel, range insertion
// T.insert(begin, end), which spatially sorts the points first), on the same
// points in the same program.
//
// Usage:
//   bench_delaunay                       the full table (10^4, 10^5, 10^6
//                                        uniform points, jittered 100^3 grid,
//                                        and rebuild after small moves)
//   bench_delaunay --quick               the same without the 10^6 cases
//   bench_delaunay --cgal-file POINTS    triangulate a file of "x y z" lines
//                                        with CGAL; prints the finite tet count
//                                        and times (to time the whole process
//                                        against `vtm delaunay POINTS`)
//   bench_delaunay --write-points N FILE [SEED]
//                                        write N uniform random points in the
//                                        unit cube, one "x y z" line each (%.17g)
//
// Build:
//   g++ -std=c++17 -O2 -DNDEBUG -I. -ffp-contract=off -c delaunay/predicates.cpp -o /tmp/pred.o
//   g++ -std=c++17 -O2 -DNDEBUG -I. bench/bench_delaunay.cpp delaunay/delaunay.cpp
//       delaunay/spatial_sort.cpp /tmp/pred.o -o /tmp/bench_delaunay -lgmp -lmpfr
//   (one command line)
//
// How it measures. Every measurement runs in its own forked child process,
// which generates the points itself (deterministically), so each library
// starts from the same fresh process state: no heap memory left over from an
// earlier run that could be reused without page faults, and no malloc
// threshold tuned by earlier allocations. In the child:
//   - the points are generated (and, for CGAL, converted to a vector of
//     Point_3, since that is CGAL's input format; vtm reads the double array);
//   - the kernel's peak-RSS counter is reset (writing 5 to
//     /proc/self/clear_refs) and the baseline VmRSS is read from
//     /proc/self/status; the baseline thus contains the input points;
//   - the triangulation is built and timed (steady_clock, construction only,
//     no destruction: the child exits with _exit);
//   - the peak is read as VmHWM. "Peak MB" is VmHWM - baseline: the memory
//     the library itself allocated at its peak, including its own copy of the
//     points (both libraries copy them: vtm into its xyz array, CGAL into its
//     vertices and into the vector it sorts).
// The time is the median over the runs (3 at 10^6 points, 5 below), the memory
// the median of the same runs.
//
// Rebuild: after every point moved by a uniform random displacement of up to
// 1% of the mean spacing in each coordinate, vtm's rebuild() (reusing the
// buffers of the first build) is timed against CGAL building a fresh
// triangulation of the moved points: CGAL has no rebuild operation. The
// memory column of the rebuild rows is the extra peak during the rebuild
// itself (for vtm the buffers already exist; for CGAL a full build).
// CGAL as its users build it for speed: a release build, without its
// assertions (the Makefile's default flags do not define NDEBUG).
#ifndef NDEBUG
#define NDEBUG
#endif
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "bench_util.h"
#include "delaunay/delaunay.h"
#include "tests/delaunay_check.h"

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalDT = CGAL::Delaunay_triangulation_3<K>;
using Clock = std::chrono::steady_clock;

// The tests' generator: the same points on every platform.
using dcheck::Rng;

std::vector<double> uniform_points(size_t n, uint64_t seed) {
  Rng rng(seed);
  std::vector<double> p(3 * n);
  for (double& x : p) x = rng.uniform();
  return p;
}

// m^3 grid points of spacing 1/m in the unit cube, each coordinate plus a
// uniform noise in [-0.5e-3, 0.5e-3] times the spacing, in random order.
std::vector<double> jittered_grid(int m, uint64_t seed) {
  Rng rng(seed);
  const double h = 1.0 / m;
  size_t n = size_t(m) * m * m;
  std::vector<double> p(3 * n);
  size_t i = 0;
  for (int z = 0; z < m; ++z)
    for (int y = 0; y < m; ++y)
      for (int x = 0; x < m; ++x, ++i) {
        p[3 * i] = (x + rng.uniform(-0.5e-3, 0.5e-3)) * h;
        p[3 * i + 1] = (y + rng.uniform(-0.5e-3, 0.5e-3)) * h;
        p[3 * i + 2] = (z + rng.uniform(-0.5e-3, 0.5e-3)) * h;
      }
  for (size_t k = n; k > 1; --k) {
    size_t j = rng.next() % k;
    for (int d = 0; d < 3; ++d) std::swap(p[3 * (k - 1) + d], p[3 * j + d]);
  }
  return p;
}

// Every coordinate moved by a uniform displacement of up to `amplitude`.
std::vector<double> moved(const std::vector<double>& p, double amplitude, uint64_t seed) {
  Rng rng(seed);
  std::vector<double> q = p;
  for (double& x : q) x += rng.uniform(-amplitude, amplitude);
  return q;
}

struct Sample {
  double seconds = -1;
  double cpu = -1;
  double peak_mb = -1;
  double tets = 0;
  bool ok = false;
};

struct Marker {
  long baseline_kb;
  Clock::time_point t0;
  double cpu0;
};

Marker start_measure() {
  bench::reset_peak();
  Marker m;
  m.baseline_kb = bench::status_kb("VmRSS:");
  m.cpu0 = bench::cpu_now();
  m.t0 = Clock::now();
  return m;
}

Sample end_measure(const Marker& m, size_t tets) {
  Sample s;
  s.seconds = std::chrono::duration<double>(Clock::now() - m.t0).count();
  s.cpu = bench::cpu_now() - m.cpu0;
  long hwm = bench::status_kb("VmHWM:");
  // Without VmHWM (no /proc), fall back to ru_maxrss, which then includes
  // the baseline.
  if (hwm < 0) {
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    hwm = ru.ru_maxrss;
  }
  s.peak_mb = double(hwm - std::max(0L, m.baseline_kb)) / 1024.0;
  s.tets = double(tets);
  s.ok = true;
  return s;
}

// Runs f() -> Sample in a forked child and returns its result.
template <class F>
Sample in_child(F&& f) {
  int fd[2];
  if (pipe(fd) != 0) return {};
  std::fflush(stdout);
  pid_t pid = fork();
  if (pid < 0) return {};
  if (pid == 0) {
    close(fd[0]);
    Sample s;
    try {
      s = f();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: %s\n", e.what());
      s.ok = false;
    }
    ssize_t w = write(fd[1], &s, sizeof s);
    (void)w;
    _exit(0);
  }
  close(fd[1]);
  Sample s;
  ssize_t r = read(fd[0], &s, sizeof s);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (r != ssize_t(sizeof s) || !WIFEXITED(status)) return {};
  return s;
}

enum class Lib { vtm, vtm_one_thread, cgal };
enum class Task { build, rebuild };

using Generator = std::vector<double> (*)(size_t n, uint64_t seed);

std::vector<double> gen_uniform(size_t n, uint64_t seed) { return uniform_points(n, seed); }
std::vector<double> gen_grid(size_t n, uint64_t seed) {
  int m = int(std::lround(std::cbrt(double(n))));
  return jittered_grid(m, seed);
}

// vtm on every hardware thread (as `vtm delaunay` runs), or on one.
vtm_delaunay::Options vtm_options(Lib lib) {
  vtm_delaunay::Options o;
  o.threads = lib == Lib::vtm_one_thread ? 1 : 0;
  return o;
}

Sample measure_once(Lib lib, Task task, Generator gen, size_t n) {
  return in_child([&]() -> Sample {
    std::vector<double> p = gen(n, 12345);
    if (task == Task::rebuild) {
      double spacing = std::cbrt(1.0 / double(n));  // unit cube
      std::vector<double> q = moved(p, 0.01 * spacing, 777);
      if (lib != Lib::cgal) {
        vtm_delaunay::Delaunay D;
        D.build(p.data(), n, vtm_options(lib));
        Marker m = start_measure();
        D.rebuild(q.data());
        return end_measure(m, D.num_finite_tets());
      }
      std::vector<K::Point_3> pts(n);
      for (size_t i = 0; i < n; ++i) pts[i] = K::Point_3(q[3 * i], q[3 * i + 1], q[3 * i + 2]);
      Marker m = start_measure();
      CgalDT* T = new CgalDT;  // leaked on purpose: the child exits
      T->insert(pts.begin(), pts.end());
      return end_measure(m, T->number_of_finite_cells());
    }
    if (lib != Lib::cgal) {
      Marker m = start_measure();
      auto* D = new vtm_delaunay::Delaunay;  // leaked on purpose: the child exits
      D->build(p.data(), n, vtm_options(lib));
      return end_measure(m, D->num_finite_tets());
    }
    std::vector<K::Point_3> pts(n);
    for (size_t i = 0; i < n; ++i) pts[i] = K::Point_3(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    Marker m = start_measure();
    CgalDT* T = new CgalDT;
    T->insert(pts.begin(), pts.end());
    return end_measure(m, T->number_of_finite_cells());
  });
}

double median(std::vector<double> v) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  size_t k = v.size();
  return k % 2 ? v[k / 2] : 0.5 * (v[k / 2 - 1] + v[k / 2]);
}

struct Result {
  double seconds, cpu, peak_mb, tets;
  bool ok;
};

Result measure(Lib lib, Task task, Generator gen, size_t n, int runs) {
  std::vector<double> t, c, m;
  Result r{-1, -1, -1, 0, true};
  for (int i = 0; i < runs; ++i) {
    Sample s = measure_once(lib, task, gen, n);
    if (!s.ok) {
      r.ok = false;
      continue;
    }
    t.push_back(s.seconds);
    c.push_back(s.cpu);
    m.push_back(s.peak_mb);
    r.tets = s.tets;
  }
  if (t.empty()) r.ok = false;
  r.seconds = median(t);
  r.cpu = median(c);
  r.peak_mb = median(m);
  return r;
}

void print_header() {
  std::printf("%-20s %8s %9s | %7s %7s %7s %5s %5s | %7s %7s %5s | %6s %6s | %6s %6s %5s\n", "", "",
              "", "wall s", "", "", "", "", "cpu s", "", "", "Mtet/s", "", "peak MB", "", "");
  std::printf("%-20s %8s %9s | %7s %7s %7s %5s %5s | %7s %7s %5s | %6s %6s | %6s %6s %5s\n", "case",
              "points", "tets", "vtm", "vtm 1t", "CGAL", "C/v", "C/v1", "vtm", "CGAL", "C/v", "vtm",
              "CGAL", "vtm", "CGAL", "C/v");
}

void print_row(const char* name, size_t n, const Result& v, const Result& v1, const Result& c) {
  auto ratio = [](double a, double b) { return b > 0 ? a / b : 0.0; };
  const bool failed = !v.ok || !v1.ok || !c.ok;
  std::printf(
      "%-20s %8zu %9.0f | %7.3f %7.3f %7.3f %5.2f %5.2f | %7.3f %7.3f %5.2f | %6.2f %6.2f | "
      "%6.1f %6.1f %5.2f%s\n",
      name, n, v.tets, v.seconds, v1.seconds, c.seconds, ratio(c.seconds, v.seconds),
      ratio(c.seconds, v1.seconds), v.cpu, c.cpu, ratio(c.cpu, v.cpu),
      v.seconds > 0 ? v.tets / v.seconds / 1e6 : 0.0,
      c.seconds > 0 ? c.tets / c.seconds / 1e6 : 0.0, v.peak_mb, c.peak_mb,
      ratio(c.peak_mb, v.peak_mb),
      failed ? "  FAILED RUN"
             : (v.tets != c.tets || v1.tets != c.tets ? "  (CGAL tet count differs!)" : ""));
  std::fflush(stdout);
}

int run_table(bool quick) {
  struct Case {
    const char* name;
    Task task;
    Generator gen;
    size_t n;
  };
  std::vector<Case> cases = {
      {"uniform 1e4", Task::build, gen_uniform, 10000},
      {"uniform 1e5", Task::build, gen_uniform, 100000},
      {"uniform 1e6", Task::build, gen_uniform, 1000000},
      {"jittered grid 100^3", Task::build, gen_grid, 1000000},
      {"rebuild uniform 1e4", Task::rebuild, gen_uniform, 10000},
      {"rebuild uniform 1e5", Task::rebuild, gen_uniform, 100000},
      {"rebuild uniform 1e6", Task::rebuild, gen_uniform, 1000000},
      {"rebuild grid 100^3", Task::rebuild, gen_grid, 1000000},
  };
  std::printf(
      "vtm Delaunay vs CGAL Delaunay_triangulation_3<Epick> (range insert, sequential),\n"
      "same points. vtm: on every hardware thread (%u here: its large insertion rounds in\n"
      "zones, the same tets on any count), and on one (vtm 1t; C/v1 = CGAL / vtm 1t).\n"
      "Seconds: median of 3 runs at 1e6 points, 5 below; each run in a fresh forked process.\n"
      "MB: peak resident memory allocated by the library (VmHWM - VmRSS before the build,\n"
      "which already holds the input points). C/v = CGAL / vtm. Mtet/s = million finite tets\n"
      "per second (wall). cpu s: process CPU time of the same runs (less sensitive to a\n"
      "loaded machine). tets: finite tets, equal for both unless flagged. Rebuild: points\n"
      "moved by up to 1%% of the mean spacing; vtm rebuild() vs CGAL building a new\n"
      "triangulation (CGAL has no rebuild); its MB is the extra peak during the rebuild.\n\n",
      std::max(1u, std::thread::hardware_concurrency()));
  print_header();
  for (const Case& c : cases) {
    if (quick && c.n >= 1000000) continue;
    int runs = c.n >= 1000000 ? 3 : 5;
    Result v = measure(Lib::vtm, c.task, c.gen, c.n, runs);
    Result v1 = measure(Lib::vtm_one_thread, c.task, c.gen, c.n, runs);
    Result g = measure(Lib::cgal, c.task, c.gen, c.n, runs);
    print_row(c.name, c.n, v, v1, g);
  }
  return 0;
}

int cgal_file(const char* path) {
  auto t0 = Clock::now();
  FILE* f = std::fopen(path, "r");
  if (!f) {
    std::fprintf(stderr, "cannot open %s\n", path);
    return 1;
  }
  std::vector<K::Point_3> pts;
  char line[512];
  size_t lineno = 0;
  while (std::fgets(line, sizeof line, f)) {
    ++lineno;
    char* s = line;
    while (*s == ' ' || *s == '\t') ++s;
    if (*s == '#' || *s == '\n' || *s == '\r' || *s == 0) continue;
    char* e;
    double x = std::strtod(s, &e);
    if (e == s) goto bad;
    s = e;
    {
      double y = std::strtod(s, &e);
      if (e == s) goto bad;
      s = e;
      double z = std::strtod(s, &e);
      if (e == s) goto bad;
      pts.emplace_back(x, y, z);
      continue;
    }
  bad:
    std::fprintf(stderr, "%s:%zu: expected 3 numbers\n", path, lineno);
    std::fclose(f);
    return 1;
  }
  std::fclose(f);
  auto t1 = Clock::now();
  CgalDT T;
  T.insert(pts.begin(), pts.end());
  auto t2 = Clock::now();
  std::printf(
      "points %zu\nvertices %zu\nfinite_tets %zu\nread_seconds %.3f\n"
      "triangulate_seconds %.3f\n",
      pts.size(), size_t(T.number_of_vertices()), size_t(T.number_of_finite_cells()),
      std::chrono::duration<double>(t1 - t0).count(),
      std::chrono::duration<double>(t2 - t1).count());
  std::fflush(stdout);
  _exit(0);  // skip the destructor, as a one-shot program would
}

int write_points(size_t n, const char* path, uint64_t seed) {
  FILE* f = std::fopen(path, "w");
  if (!f) {
    std::fprintf(stderr, "cannot open %s\n", path);
    return 1;
  }
  std::vector<double> p = uniform_points(n, seed);
  for (size_t i = 0; i < n; ++i)
    std::fprintf(f, "%.17g %.17g %.17g\n", p[3 * i], p[3 * i + 1], p[3 * i + 2]);
  return std::fclose(f) == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string a1 = argc > 1 ? argv[1] : "";
  if (a1 == "--cgal-file" && argc == 3) return cgal_file(argv[2]);
  if (a1 == "--write-points" && (argc == 4 || argc == 5))
    return write_points(std::strtoull(argv[2], nullptr, 10), argv[3],
                        argc == 5 ? std::strtoull(argv[4], nullptr, 10) : 1);
  if (argc == 1 || (a1 == "--quick" && argc == 2)) return run_table(a1 == "--quick");
  std::fprintf(stderr,
               "usage: %s [--quick]\n"
               "       %s --cgal-file POINTS\n"
               "       %s --write-points N FILE [SEED]\n",
               argv[0], argv[0], argv[0]);
  return 2;
}
