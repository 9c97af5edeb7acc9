// Measuring a run in a forked child process, shared by bench_mesh and the
// sweep: peak memory from /proc (VmHWM after clearing it), wall and CPU
// time, and a plain-data Run sent back through a pipe, so that a crash or a
// leak of one run cannot touch the next. Also the small statistics and
// quality helpers both programs print from. Header only (inline), in
// namespace bench.
#pragma once

#include <malloc.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "vtm.h"
#include "vtm/report/quality.h"

namespace bench {

using Clock = std::chrono::steady_clock;

inline long status_kb(const char* key) {
  FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return -1;
  char line[256];
  long v = -1;
  const size_t len = std::strlen(key);
  while (std::fgets(line, sizeof line, f))
    if (std::strncmp(line, key, len) == 0) {
      v = std::atol(line + len);
      break;
    }
  std::fclose(f);
  return v;
}

// Writes n bytes to a pipe or file, as far as it takes them.
inline void write_all(int fd, const void* data, size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = write(fd, p, n);
    if (w <= 0) break;
    p += w;
    n -= size_t(w);
  }
}

inline void reset_peak() {
  FILE* f = std::fopen("/proc/self/clear_refs", "w");
  if (!f) return;
  std::fputs("5", f);
  std::fclose(f);
}

inline double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

inline double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Everything a run sends back: plain data, written through a pipe.
struct Run {
  bool ok = false;
  char error[512] = "";
  // quality (vtm::quality_report on the mesh, with the input surface)
  double vertices = 0, tets = 0;
  double rr_min = 0, rr_mean = 0, dih_min = 0, dih_max = 0, slivers = 0;
  double problems = 0;
  char first_problem[256] = "";
  double dist_mean = 0, dist_max = 0;
  double volume = 0;  // sum of the signed tet volumes
  // measurement
  double total = 0, cpu = 0, peak_mb = 0;
  static constexpr int kMaxPhases = 12;
  int num_phases = 0;
  char phase_name[kMaxPhases][32] = {};
  double phase_sec[kMaxPhases] = {};
  // vtm
  int iterations = 0;
  double sec_delaunay = 0, sec_quadrature = 0, sec_update = 0, last_move = 0;
  double crease_edges = 0, corners = 0, dropped = 0;
  // CGAL
  double size = 0;
  char codes[128] = "";  // the optimisers' return codes

  void add_phase(const char* name, double s) {
    if (num_phases >= kMaxPhases) return;
    std::snprintf(phase_name[num_phases], sizeof phase_name[0], "%s", name);
    phase_sec[num_phases++] = s;
  }
  double phase(const char* name) const {
    for (int i = 0; i < num_phases; ++i)
      if (std::strcmp(phase_name[i], name) == 0) return phase_sec[i];
    return 0;
  }
};

struct Marker {
  long baseline_kb = 0;
  double cpu0 = 0;
  Clock::time_point t0;
};

inline Marker start() {
  // The memory the parent had freed before the fork is still resident in
  // the child: without giving it back first, the run's allocations would
  // reuse it and not show in the peak.
  malloc_trim(0);
  reset_peak();
  Marker m;
  m.baseline_kb = std::max(0L, status_kb("VmRSS:"));
  m.cpu0 = cpu_now();
  m.t0 = Clock::now();
  return m;
}

inline void stop(const Marker& m, Run& r) {
  r.total = since(m.t0);
  r.cpu = cpu_now() - m.cpu0;
  long hwm = status_kb("VmHWM:");
  if (hwm < 0) {  // no /proc: ru_maxrss, baseline included
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    hwm = ru.ru_maxrss;
  }
  r.peak_mb = double(hwm - m.baseline_kb) / 1024.0;
}

// Runs f(R&) in a forked child; a throw or a crash gives ok = false with
// the reason. With timeout_s > 0 the child is killed (SIGKILL) when it has
// not answered after that many seconds, and the error says "timeout".
// R is Run or a plain-data extension of it (MaterialRun).
template <class R, class F>
R in_child_as(F&& f, double timeout_s = 0) {
  R r;
  int fd[2];
  if (pipe(fd) != 0) {
    std::snprintf(r.error, sizeof r.error, "pipe: %s", std::strerror(errno));
    return r;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) {
    std::snprintf(r.error, sizeof r.error, "fork: %s", std::strerror(errno));
    close(fd[0]);
    close(fd[1]);
    return r;
  }
  if (pid == 0) {
    close(fd[0]);
    R c;
    try {
      f(c);
      c.ok = true;
    } catch (const std::exception& e) {
      std::snprintf(c.error, sizeof c.error, "%s", e.what());
      c.ok = false;
    }
    write_all(fd[1], &c, sizeof c);
    _exit(0);
  }
  close(fd[1]);
  const Clock::time_point deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                        std::chrono::duration<double>(timeout_s));
  bool timed_out = false;
  char* p = reinterpret_cast<char*>(&r);
  size_t got = 0;
  while (got < sizeof r) {
    if (timeout_s > 0) {
      const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
      pollfd pf = {fd[0], POLLIN, 0};
      const int k = left > 0 ? poll(&pf, 1, int(std::min(left * 1000.0 + 1.0, 1e9))) : 0;
      if (k < 0 && errno == EINTR) continue;
      if (k == 0) {
        timed_out = true;
        break;
      }
    }
    const ssize_t n = read(fd[0], p + got, sizeof r - got);
    if (n <= 0) break;
    got += size_t(n);
  }
  close(fd[0]);
  if (timed_out) kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  if (timed_out) {
    r = R();
    std::snprintf(r.error, sizeof r.error, "timeout (killed after %g s)", timeout_s);
  } else if (got != sizeof r) {
    r = R();
    if (WIFSIGNALED(status))
      std::snprintf(r.error, sizeof r.error, "the child died of signal %d (%s)", WTERMSIG(status),
                    strsignal(WTERMSIG(status)));
    else
      std::snprintf(r.error, sizeof r.error, "the child exited with status %d without a result",
                    WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  }
  return r;
}

template <class F>
Run in_child(F&& f, double timeout_s = 0) {
  return in_child_as<Run>(std::forward<F>(f), timeout_s);
}

inline void fill_quality(const vtm::TetMesh& mesh, const vtm::Surface& input, Run& r) {
  const vtm::QualityReport q = vtm::quality_report(mesh, &input);
  r.vertices = double(q.vertices);
  r.tets = double(q.tets);
  r.rr_min = q.radius_ratio_min;
  r.rr_mean = q.radius_ratio_mean;
  r.dih_min = q.dihedral_min;
  r.dih_max = q.dihedral_max;
  r.slivers = double(q.slivers);
  r.problems = double(q.problems.size());
  if (!q.problems.empty())
    std::snprintf(r.first_problem, sizeof r.first_problem, "%s", q.problems[0].c_str());
  r.dist_mean = q.has_surface_distance ? q.distance_mean_percent : -1;
  r.dist_max = q.has_surface_distance ? q.distance_max_percent : -1;
  r.volume = q.volume;
}

// ---- statistics and small helpers ------------------------------------------

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t k = v.size();
  return k % 2 ? v[k / 2] : 0.5 * (v[k / 2 - 1] + v[k / 2]);
}

// The first successful run with its times and memory replaced by the
// medians over all the successful runs; the first failure if none succeeded.
// R: Run or an extension of it (its own fields are the first run's).
template <class R>
R combine(const std::vector<R>& runs) {
  std::vector<const R*> ok;
  for (const R& r : runs)
    if (r.ok) ok.push_back(&r);
  if (ok.empty()) return runs.empty() ? R() : runs[0];
  R out = *ok[0];
  auto med = [&](auto get) {
    std::vector<double> v;
    for (const R* r : ok) v.push_back(get(*r));
    return median(v);
  };
  out.total = med([](const Run& r) { return r.total; });
  out.cpu = med([](const Run& r) { return r.cpu; });
  out.peak_mb = med([](const Run& r) { return r.peak_mb; });
  out.sec_delaunay = med([](const Run& r) { return r.sec_delaunay; });
  out.sec_quadrature = med([](const Run& r) { return r.sec_quadrature; });
  out.sec_update = med([](const Run& r) { return r.sec_update; });
  for (int i = 0; i < out.num_phases; ++i) {
    const std::string name = out.phase_name[i];
    out.phase_sec[i] = med([&](const Run& r) { return r.phase(name.c_str()); });
  }
  return out;
}

// f(R&) run `repeat` times, each in a forked child (in_child_as), combined.
template <class R = Run, class F>
R repeated(int repeat, F&& f) {
  std::vector<R> runs;
  for (int k = 0; k < repeat; ++k) runs.push_back(in_child_as<R>(f));
  return combine(runs);
}

inline std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// |signed volume| of a closed, consistently oriented surface.
inline double surface_volume(const vtm::Surface& s) {
  double v = 0;
  const double* P = s.points.data();
  for (size_t t = 0; t < s.num_triangles(); ++t) {
    const double* a = P + 3 * s.triangles[3 * t];
    const double* b = P + 3 * s.triangles[3 * t + 1];
    const double* c = P + 3 * s.triangles[3 * t + 2];
    v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return std::fabs(v) / 6.0;
}

inline bool file_exists(const std::string& p) {
  struct stat st;
  return stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

}  // namespace bench
