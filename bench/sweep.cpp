// The sweep: vtm's command line on every model of a directory, as a new user
// would run it, one aligned row of figures and a status word per model. A
// development tool, to see at a glance what a change does to all the models
// (CGAL's demo data through `make sweep`); bench_mesh is the benchmark.
//
// Usage:
//   sweep [--models DIR] [-n N] [-k K] [--only A,B,...] [--cgal] [--timeout S]
//         [--jobs J] [--vtm PATH] [--keep DIR] [--csv FILE] [--repair]
//         [-- FLAGS...]
//
//   --models DIR  the *.off files of DIR, in name order (default
//                 build/cgal-data/data/meshes, where `make sweep` puts them)
//   -n N          the vertex budget (default 5000)
//   -k K          the gradation (default 1, vtm's default)
//   --only A,B    these models only (file names, .off optional)
//   --cgal        CGAL Mesh_3 too, at the vertex count vtm produced (below)
//   --timeout S   seconds per model for vtm, and for CGAL's size search and
//                 run together (default 600); the child is then killed
//   --jobs J      models measured at once (default 1: vtm uses both cores,
//                 so times are only comparable at 1)
//   --vtm PATH    the CLI to run (default: <directory of the sweep>/../vtm,
//                 i.e. build/vtm); whatever it is, it is run as it is
//   --keep DIR    keep each model's mesh, JSON, stdout and stderr in DIR
//                 (default: a temporary directory, removed at the end)
//   --csv FILE    also the rows as CSV, one line per model, for scripts
//   --repair      the models check_surface refuses only (the others are
//                 skipped, counted in the summary), meshed with `vtm mesh
//                 --repair`; the input's volume and pieces are those of
//                 {w >= 1/2} as vtm::repair_boundary counts them, the
//                 distance is to the boundary it keeps (with its holes' caps)
//   -- FLAGS...   everything after -- goes to `vtm mesh` verbatim
//
// Per model M.off (T: the temporary or --keep directory):
//  1. vtm::read_surface, and vtm::check_surface on a copy: the acceptance of
//     `vtm inspect`. A refused model gets "refused: <the message's first
//     line>", is not meshed and is counted apart from the models.
//  2. `vtm mesh M.off -o T/M.mesh -n N -k K --json T/M.json FLAGS...`, by
//     fork and exec (no shell), stdout to T/M.out, stderr to T/M.err, timed
//     from fork to exit (wall). Not -q: the CLI names the creases and corners
//     it used only in its text report (the JSON is the quality report); the
//     keys "crease_edges" and "corners" are looked for in the JSON first.
//  3. T/M.mesh read back with vtm::read_mesh and measured with
//     vtm::quality_report against the validated input, plus the volume
//     error and the connected pieces, computed here.
//
// Columns:
//   verts       vertices of the mesh
//   N err%      (verts - N) / N * 100
//   rr min/mean radius ratio 3 r / R over the tets
//   dih min     the smallest dihedral angle (degrees)
//   <0.25       tets of radius ratio below 0.25 (QualityReport::slivers)
//   vol err%    (mesh volume - input volume) / input volume * 100, the input's
//               being SurfaceReport::volume (outer shells minus voids)
//   dist%       mean distance between the mesh boundary and the input, % of
//               the input's bounding-box diagonal
//   pieces      connected pieces of the mesh (vtm::connected_pieces: tets
//               joined through shared faces) / of the input
//               (SurfaceReport::components)
//   creases, corners   the crease edges and corners vtm used
//   warn        lines of stderr beginning with "warning" (any case, after an
//               optional "vtm: ")
//   time s      wall seconds of `vtm mesh`: reading, meshing, writing, report
//   status      the first that applies:
//                 crashed  a signal, the timeout, or a non-zero exit leaving
//                          neither a mesh nor a message on stderr
//                 failed   a non-zero exit (the message's first line shown)
//                 invalid  quality_report's problems, a mesh that cannot be
//                          read back, or pieces out != in
//                 count    |verts - N| > 1% of N
//                 slivers  <0.25 > 0 or dih min < 12 degrees
//                 volume   |vol err| > 2%
//                 ok
// Then a summary line: the statuses counted (and how many of the models
// that are not ok had the CLI warn about it), the mean over the measured
// meshes of rr mean and of rr min, and the worst rr min.
//
// --cgal: CGAL Mesh_3 as bench_mesh runs it (cgal_peer.h: make_mesh_3, odt,
// perturb, exude), with detect_features(20) on every model and uniform
// sizing (no analogue of K), its size s searched until its vertex count is
// within 1.5% of the vertices vtm produced (N when vtm made no mesh); the
// search passes and the final run are forked children (in_child), killed
// when the --timeout is spent. A line under vtm's row gives CGAL's figures
// (N err% against vtm's count; time: the final run, reading to exude, not
// the search) and the ratios vtm rr min / CGAL's, vtm rr mean / CGAL's and
// CGAL time / vtm time; vtm's time includes its writing and report, CGAL's
// does not. The summary adds on how many models vtm's min and mean radius
// ratio are both above CGAL's, of those CGAL meshed.
//
// How it runs: each model in a forked worker process (a crash while reading
// or measuring a mesh becomes that model's row, not the sweep's end), its row
// sent back through a pipe as plain data; --jobs workers at once, the rows
// printed in name order as soon as each next one is ready, so the output is
// deterministic apart from the times.
//
// Exit codes: 0 when it ran, whatever the statuses (it is not a test: it
// prints no pass/fail count); 64 for bad usage (an unknown option, no
// models, no vtm binary); 73 when its directory cannot be created.
//
// Build: `make sweep` (its rule is the bench rule: libvtm.a and -lgmpxx
// -lgmp -lmpfr); CGAL's headers make this file slow to compile.

// CGAL first: cgal_peer.h turns CGAL's assertions off before its headers.
#include "bench/cgal_peer.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "bench/bench_util.h"
#include "bench/run_command.h"
#include "vtm.h"
#include "vtm/io/io_read_mesh.h"
#include "vtm/report/quality.h"
#include "vtm/domain/repair.h"
#include "vtm/domain/surface_check.h"

namespace {

using namespace bench;

constexpr double kCgalFeatureAngle = 20.0;  // vtm's default crease angle
constexpr double kCountTolerance = 0.01;    // |verts - N| / N for "count"
constexpr double kMinDihedral = 12.0;       // degrees, for "slivers"
constexpr double kVolumeTolerance = 2.0;    // percent, for "volume"

struct Config {
  std::string models = "build/cgal-data/data/meshes";
  std::string vtm, keep, csv, tmp;
  size_t n = 5000;
  double k = 1;
  std::string k_text = "1";  // -k as given, passed on verbatim
  double timeout = 600;
  int jobs = 1;
  bool cgal = false;
  bool repair = false;
  std::vector<std::string> only, flags;
};

// One model's results: plain data, sent from its worker through a pipe.
struct Row {
  char name[128] = "";
  bool refused = false;
  bool skipped = false;       // --repair: a valid model
  char note[320] = "";        // the refusal, or the first line of stderr that is no warning
  char mesh_error[256] = "";  // why the mesh could not be read back
  // the CLI
  bool started = false, timed_out = false;
  int exit_code = -1, signal = 0;
  bool mesh_file = false;  // it left a mesh file
  bool has_mesh = false;   // which was read back and measured
  double seconds = 0;
  int warnings = 0;
  double crease_edges = -1, corners = -1;  // -1: not found
  // the input and the mesh
  double input_volume = 0, components = 0, pieces = 0;
  Run vtm;  // the quality figures of the mesh (fill_quality)
  bool has_cgal = false;
  Run cgal;
};
static_assert(std::is_trivially_copyable<Row>::value, "a Row goes through a pipe");
static_assert(sizeof(Row) < 32768, "a Row must fit in a pipe's buffer");

enum class Status { ok, slivers, volume, count, invalid, failed, crashed, refused };

const char* status_name(Status s) {
  switch (s) {
    case Status::ok:
      return "ok";
    case Status::slivers:
      return "slivers";
    case Status::volume:
      return "volume";
    case Status::count:
      return "count";
    case Status::invalid:
      return "invalid";
    case Status::failed:
      return "failed";
    case Status::crashed:
      return "crashed";
    case Status::refused:
      return "refused";
  }
  return "?";
}

double budget_error(const Row& r, size_t n) {
  return (r.vtm.vertices - double(n)) / double(n) * 100.0;
}

double volume_error(const Run& run, double input_volume) {
  return (run.volume - input_volume) / input_volume * 100.0;
}

Status status_of(const Row& r, size_t n) {
  if (r.refused) return Status::refused;
  const bool said_something = r.mesh_file || r.note[0];
  if (!r.started || r.timed_out || r.signal || (r.exit_code != 0 && !said_something))
    return Status::crashed;
  if (r.exit_code != 0) return Status::failed;
  if (!r.has_mesh || r.vtm.problems > 0 || r.pieces != r.components) return Status::invalid;
  if (std::fabs(r.vtm.vertices - double(n)) > kCountTolerance * double(n)) return Status::count;
  if (r.vtm.slivers > 0 || r.vtm.dih_min < kMinDihedral) return Status::slivers;
  if (std::fabs(volume_error(r.vtm, r.input_volume)) > kVolumeTolerance) return Status::volume;
  return Status::ok;
}

// ---- small helpers -----------------------------------------------------------

void copy_to(char* dst, size_t size, const std::string& s) {
  std::snprintf(dst, size, "%s", s.c_str());
}

std::string first_line(const std::string& s) {
  const size_t e = s.find('\n');
  return e == std::string::npos ? s : s.substr(0, e);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The number after "key": in a JSON text; false when the key is absent.
bool json_number(const std::string& json, const char* key, double& value) {
  const std::string k = std::string("\"") + key + "\":";
  const size_t at = json.find(k);
  if (at == std::string::npos) return false;
  const char* p = json.c_str() + at + k.size();
  char* end = nullptr;
  value = std::strtod(p, &end);
  return end != p;
}

// "  features  225 crease edges, 12 corners" in the CLI's text report.
bool report_features(const std::string& out, double& creases, double& corners) {
  const size_t at = out.find(" crease edges, ");
  if (at == std::string::npos) return false;
  size_t b = at;
  while (b > 0 && std::isdigit(static_cast<unsigned char>(out[b - 1]))) --b;
  if (b == at) return false;
  creases = std::atof(out.c_str() + b);
  corners = std::atof(out.c_str() + at + std::strlen(" crease edges, "));
  return true;
}

// Lines of stderr that are warnings, and the first line that is not.
void scan_stderr(const std::string& err, int& warnings, std::string& message) {
  std::istringstream in(err);
  std::string line;
  while (std::getline(in, line)) {
    size_t p = line.find_first_not_of(" \t");
    if (p == std::string::npos) continue;
    if (line.compare(p, 5, "vtm: ") == 0) p += 5;
    std::string head = line.substr(p, 7);
    for (char& c : head) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (head == "warning")
      ++warnings;
    else if (message.empty())
      message = line.substr(p);
  }
}

// ---- one model (in its worker process) ---------------------------------------

void run_cgal_peer(const Config& cfg, const std::string& path, Row& row) {
  row.has_cgal = true;
  const size_t target = row.has_mesh ? size_t(row.vtm.vertices) : cfg.n;
  const Clock::time_point t0 = Clock::now();
  if (!(row.input_volume > 0)) {
    copy_to(row.cgal.error, sizeof row.cgal.error, "the input's volume is not positive");
    return;
  }
  const Tuned tuned = tune_cgal(path, kCgalFeatureAngle, target, row.input_volume, cfg.timeout);
  if (!tuned.ok) {
    copy_to(row.cgal.error, sizeof row.cgal.error, tuned.error);
    return;
  }
  const double left = cfg.timeout - since(t0);
  if (!(left > 0)) {
    copy_to(row.cgal.error, sizeof row.cgal.error, "timeout (after the size search)");
    return;
  }
  row.cgal = in_child([&](Run& r) { run_cgal(path, kCgalFeatureAngle, tuned.size, r); }, left);
}

void measure(const Config& cfg, const std::string& name, const std::string& path, Row& row) {
  vtm::Surface input;
  vtm::SurfaceReport report;
  bool valid = false;
  try {
    input = vtm::read_surface(path);
    try {
      report = vtm::check_surface(input);
      valid = true;
    } catch (const vtm::Error&) {
      if (!cfg.repair) throw;
    }
    if (cfg.repair && !valid) {  // {w >= 1/2}, bounded by what the repair keeps
      const vtm::RepairedBoundary rb = vtm::repair_boundary(input);
      input = rb.boundary;
      report.volume = rb.report.volume;
      report.components = rb.report.components;
    }
  } catch (const std::exception& e) {
    row.refused = true;
    copy_to(row.note, sizeof row.note, first_line(e.what()));
    return;
  }
  if (cfg.repair && valid) {
    row.skipped = true;
    return;
  }
  row.input_volume = report.volume;
  row.components = double(report.components);

  const std::string base = cfg.tmp + "/" + name;
  const std::string mesh_path = base + ".mesh", json_path = base + ".json";
  std::remove(mesh_path.c_str());  // no stale output from an earlier --keep run
  std::remove(json_path.c_str());
  std::vector<std::string> args = {
      cfg.vtm, "mesh",     path,     "-o",     mesh_path, "-n", std::to_string(cfg.n),
      "-k",    cfg.k_text, "--json", json_path};
  if (cfg.repair) args.push_back("--repair");
  args.insert(args.end(), cfg.flags.begin(), cfg.flags.end());
  const CommandResult cmd = run_command(args, base + ".out", base + ".err", cfg.timeout);
  row.started = cmd.started;
  row.timed_out = cmd.timed_out;
  row.exit_code = cmd.exit_code;
  row.signal = cmd.signal;
  row.seconds = cmd.seconds;
  std::string message = cmd.error;
  if (cmd.started) scan_stderr(read_text(base + ".err"), row.warnings, message);
  copy_to(row.note, sizeof row.note, message);

  const std::string json = read_text(json_path);
  if (!(json_number(json, "crease_edges", row.crease_edges) &&
        json_number(json, "corners", row.corners))) {
    row.crease_edges = row.corners = -1;
    report_features(read_text(base + ".out"), row.crease_edges, row.corners);
  }

  row.mesh_file = file_exists(mesh_path);
  if (row.mesh_file) {
    try {
      const vtm::TetMesh mesh = vtm::read_mesh(mesh_path);
      fill_quality(mesh, input, row.vtm);
      row.pieces = double(vtm::connected_pieces(mesh));
      row.has_mesh = true;
    } catch (const std::exception& e) {
      copy_to(row.mesh_error, sizeof row.mesh_error,
              "cannot read the mesh back: " + first_line(e.what()));
    }
  }
  if (cfg.cgal) run_cgal_peer(cfg, path, row);
}

// ---- printing ------------------------------------------------------------------

int g_name_width = 8;

void print_header() {
  std::printf("%-*s %6s %7s %6s %7s %7s %6s %8s %6s %7s %7s %7s %4s %7s  %s\n", g_name_width,
              "model", "verts", "N err%", "rr min", "rr mean", "dih min", "<0.25", "vol err%",
              "dist%", "pieces", "creases", "corners", "warn", "time s", "status");
}

// Why a model has its status, printed after the status word: "crashed
// (timeout after 600 s)", "crashed (signal 11)", "failed (exit 70:
// message)", "refused: message", "invalid: what"; else what stderr said.
std::string describe(const Row& r, Status s) {
  if (s == Status::refused) return r.note;
  if (r.timed_out) return fmt("timeout after %.1f s", r.seconds);
  if (!r.started) return r.note;
  if (r.signal) return fmt("signal %.0f", r.signal);
  if (r.exit_code != 0) {
    const std::string head = fmt("exit %.0f", r.exit_code);
    if (r.note[0]) return head + ": " + r.note;
    // The CLI exits 70 silently when the mesh it wrote is invalid.
    if (r.has_mesh && r.vtm.problems > 0) return head + ", invalid mesh: " + r.vtm.first_problem;
    return head + ", no message";
  }
  if (s == Status::invalid) {
    if (!r.has_mesh) return r.mesh_error[0] ? r.mesh_error : "exit 0 but no mesh written";
    if (r.vtm.problems > 0) return r.vtm.first_problem;
    return fmt("%.0f pieces", r.pieces) + fmt(" for the input's %.0f", r.components);
  }
  return r.note;
}

// The status word and its reason: "failed (exit 70: ...)", "invalid: ...".
std::string status_text(const Row& r, Status s) {
  const std::string why = describe(r, s);
  if (why.empty()) return status_name(s);
  const bool paren = s == Status::crashed || s == Status::failed;
  return status_name(s) + (paren ? " (" + why + ")" : ": " + why);
}

void print_row(const Row& r, size_t n) {
  if (r.skipped) return;
  const Status s = status_of(r, n);
  const std::string what = status_text(r, s);
  if (s == Status::refused) {
    std::printf("%-*s %s\n", g_name_width, r.name, what.c_str());
    return;
  }
  auto num = [](const char* f, double v) { return v < 0 ? std::string("-") : fmt(f, v); };
  if (r.has_mesh) {
    const std::string pieces = fmt("%.0f", r.pieces) + "/" + fmt("%.0f", r.components);
    std::printf(
        "%-*s %6.0f %+7.2f %6.3f %7.3f %7.2f %6.0f %+8.3f %6.3f %7s %7s %7s %4d %7.2f  %s\n",
        g_name_width, r.name, r.vtm.vertices, budget_error(r, n), r.vtm.rr_min, r.vtm.rr_mean,
        r.vtm.dih_min, r.vtm.slivers, volume_error(r.vtm, r.input_volume), r.vtm.dist_mean,
        pieces.c_str(), num("%.0f", r.crease_edges).c_str(), num("%.0f", r.corners).c_str(),
        r.warnings, r.seconds, what.c_str());
  } else {
    std::printf("%-*s %6s %7s %6s %7s %7s %6s %8s %6s %7s %7s %7s %4d %7.2f  %s\n", g_name_width,
                r.name, "-", "-", "-", "-", "-", "-", "-", "-", "-",
                num("%.0f", r.crease_edges).c_str(), num("%.0f", r.corners).c_str(), r.warnings,
                r.seconds, what.c_str());
  }
  if (!r.has_cgal) return;
  const Run& c = r.cgal;
  if (!c.ok) {
    std::printf("%-*s CGAL failed: %s\n", g_name_width, "  CGAL", first_line(c.error).c_str());
    return;
  }
  const double target = r.has_mesh ? r.vtm.vertices : double(n);
  std::printf("%-*s %6.0f %+7.2f %6.3f %7.3f %7.2f %6.0f %+8.3f %6.3f %7s %7s %7s %4s %7.2f",
              g_name_width, "  CGAL", c.vertices, (c.vertices - target) / target * 100.0, c.rr_min,
              c.rr_mean, c.dih_min, c.slivers, volume_error(c, r.input_volume), c.dist_mean, "-",
              "-", "-", "-", c.total);
  if (r.has_mesh)
    std::printf("  vtm/CGAL rr min %.2f, rr mean %.3f; CGAL/vtm time %.2f", r.vtm.rr_min / c.rr_min,
                r.vtm.rr_mean / c.rr_mean, c.total / r.seconds);
  if (c.problems > 0) std::printf("  CGAL invalid: %s", c.first_problem);
  std::printf("\n");
}

void print_summary(const std::vector<Row>& rows, size_t n, bool cgal) {
  size_t models = 0, refused = 0, skipped = 0, count[8] = {};
  double sum_mean = 0, sum_min = 0, worst = 2;
  size_t measured = 0;
  std::string worst_name;
  size_t cgal_meshed = 0, vtm_above = 0, warned = 0;
  for (const Row& r : rows) {
    if (r.skipped) {
      ++skipped;
      continue;
    }
    const Status s = status_of(r, n);
    if (s == Status::refused) {
      ++refused;
      continue;
    }
    ++models;
    ++count[int(s)];
    warned += s != Status::ok && r.warnings > 0;
    if (r.has_mesh) {
      ++measured;
      sum_mean += r.vtm.rr_mean;
      sum_min += r.vtm.rr_min;
      if (r.vtm.rr_min < worst) {
        worst = r.vtm.rr_min;
        worst_name = r.name;
      }
    }
    if (r.has_cgal && r.cgal.ok) {
      ++cgal_meshed;
      if (r.has_mesh && r.vtm.rr_min > r.cgal.rr_min && r.vtm.rr_mean > r.cgal.rr_mean) ++vtm_above;
    }
  }
  auto C = [&](Status s) { return count[int(s)]; };
  std::printf("summary: %zu models (%zu refused", models, refused);
  if (skipped > 0) std::printf(", %zu valid ones skipped", skipped);
  std::printf(
      "): ok %zu, slivers %zu, volume %zu, count %zu, invalid %zu, "
      "failed %zu, "
      "crashed %zu",
      C(Status::ok), C(Status::slivers), C(Status::volume), C(Status::count), C(Status::invalid),
      C(Status::failed), C(Status::crashed));
  std::printf(" (not ok and warned: %zu)", warned);
  if (measured)
    std::printf("; mean rr mean %.3f, mean rr min %.3f, worst rr min %.3f (%s)",
                sum_mean / double(measured), sum_min / double(measured), worst, worst_name.c_str());
  std::printf("\n");
  if (cgal)
    std::printf(
        "summary against CGAL: vtm's min and mean radius ratio both above CGAL's on %zu of the %zu "
        "models CGAL "
        "meshed\n",
        vtm_above, cgal_meshed);
}

// ---- CSV -------------------------------------------------------------------------

std::string csv_text(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c == '\n' ? ' ' : c;
  }
  return q + "\"";
}

bool write_csv(const std::string& path, const std::vector<Row>& rows, size_t n, bool cgal) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  std::fprintf(
      f,
      "model,vertices,budget_error_percent,rr_min,rr_mean,dihedral_min,slivers,volume_error_"
      "percent,"
      "distance_mean_percent,pieces,input_pieces,crease_edges,corners,warnings,time_s,status,note");
  if (cgal)
    std::fprintf(f,
                 ",cgal_vertices,cgal_rr_min,cgal_rr_mean,cgal_dihedral_min,cgal_slivers,"
                 "cgal_volume_error_percent,cgal_distance_mean_percent,cgal_time_s,cgal_error");
  std::fprintf(f, "\n");
  auto g = [](double v) { return fmt("%.6g", v); };
  for (const Row& r : rows) {
    if (r.skipped) continue;
    const Status s = status_of(r, n);
    std::string line = csv_text(r.name);
    const bool m = r.has_mesh;
    const std::vector<std::string> cells = {m ? g(r.vtm.vertices) : "",
                                            m ? g(budget_error(r, n)) : "",
                                            m ? g(r.vtm.rr_min) : "",
                                            m ? g(r.vtm.rr_mean) : "",
                                            m ? g(r.vtm.dih_min) : "",
                                            m ? g(r.vtm.slivers) : "",
                                            m ? g(volume_error(r.vtm, r.input_volume)) : "",
                                            m ? g(r.vtm.dist_mean) : "",
                                            m ? g(r.pieces) : "",
                                            s != Status::refused ? g(r.components) : "",
                                            r.crease_edges >= 0 ? g(r.crease_edges) : "",
                                            r.corners >= 0 ? g(r.corners) : "",
                                            s != Status::refused ? g(r.warnings) : "",
                                            s != Status::refused ? fmt("%.3f", r.seconds) : "",
                                            status_name(s),
                                            csv_text(describe(r, s))};
    for (const std::string& c : cells) line += "," + c;
    if (cgal) {
      const Run& c = r.cgal;
      const bool ok = r.has_cgal && c.ok;
      const std::vector<std::string> more = {
          ok ? g(c.vertices) : "",
          ok ? g(c.rr_min) : "",
          ok ? g(c.rr_mean) : "",
          ok ? g(c.dih_min) : "",
          ok ? g(c.slivers) : "",
          ok ? g(volume_error(c, r.input_volume)) : "",
          ok ? g(c.dist_mean) : "",
          ok ? fmt("%.3f", c.total) : "",
          r.has_cgal && !c.ok ? csv_text(first_line(c.error)) : ""};
      for (const std::string& x : more) line += "," + x;
    }
    std::fprintf(f, "%s\n", line.c_str());
  }
  return std::fclose(f) == 0;
}

// ---- the workers ---------------------------------------------------------------------

struct Worker {
  size_t index;
  int fd;
};

// Forks the worker of model i; its row comes back through the pipe.
bool start_worker(const Config& cfg, const std::string& name, const Row& blank, size_t i,
                  std::map<pid_t, Worker>& running) {
  int fd[2];
  if (pipe2(fd, O_CLOEXEC) != 0) return false;
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(fd[0]);
    close(fd[1]);
    return false;
  }
  if (pid == 0) {
    close(fd[0]);
    Row row = blank;
    try {
      measure(cfg, name, cfg.models + "/" + name + ".off", row);
    } catch (const std::exception& e) {
      copy_to(row.note, sizeof row.note, std::string("sweep: ") + e.what());
    }
    bench::write_all(fd[1], &row, sizeof row);
    _exit(0);
  }
  close(fd[1]);
  running[pid] = Worker{i, fd[0]};
  return true;
}

// The row a finished worker wrote (its whole row is in the pipe: it is
// smaller than the pipe's buffer), or a "crashed" row when it died first.
Row collect(const Worker& w, int status, const Row& blank) {
  Row row;
  char* p = reinterpret_cast<char*>(&row);
  size_t got = 0;
  while (got < sizeof row) {
    const ssize_t k = read(w.fd, p + got, sizeof row - got);
    if (k <= 0) break;
    got += size_t(k);
  }
  close(w.fd);
  if (got == sizeof row) return row;
  row = blank;
  std::string why = WIFSIGNALED(status) ? fmt("signal %.0f", WTERMSIG(status)) : "no result";
  copy_to(row.note, sizeof row.note, "sweep's worker died: " + why);
  return row;
}

void run_all(const Config& cfg, const std::vector<std::string>& names, std::vector<Row>& rows) {
  rows.assign(names.size(), Row());
  for (size_t i = 0; i < names.size(); ++i) copy_to(rows[i].name, sizeof rows[i].name, names[i]);
  std::vector<char> done(names.size(), 0);
  std::map<pid_t, Worker> running;
  size_t next = 0, printed = 0;
  while (printed < names.size()) {
    while (int(running.size()) < cfg.jobs && next < names.size()) {
      if (!start_worker(cfg, names[next], rows[next], next, running)) {
        copy_to(rows[next].note, sizeof rows[next].note,
                std::string("sweep: fork: ") + std::strerror(errno));
        done[next] = 1;
      }
      ++next;
    }
    if (!running.empty()) {
      int status = 0;
      const pid_t pid = waitpid(-1, &status, 0);
      if (pid < 0) {
        if (errno == EINTR) continue;
        break;
      }
      const auto it = running.find(pid);
      if (it == running.end()) continue;
      const size_t i = it->second.index;
      rows[i] = collect(it->second, status, rows[i]);
      done[i] = 1;
      running.erase(it);
    }
    while (printed < names.size() && done[printed]) print_row(rows[printed++], cfg.n);
  }
}

// ---- setup ---------------------------------------------------------------------------

[[noreturn]] void usage(const std::string& msg) {
  std::fprintf(stderr,
               "sweep: %s\n"
               "usage: sweep [--models DIR] [-n N] [-k K] [--only A,B,...] [--cgal] [--timeout S]\n"
               "             [--jobs J] [--vtm PATH] [--keep DIR] [--csv FILE] [-- FLAGS...]\n",
               msg.c_str());
  std::exit(64);
}

double number(const std::string& opt, const std::string& v, double lo, double hi) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end || !(x >= lo && x <= hi))
    usage(opt + " wants a number in [" + fmt("%g", lo) + ", " + fmt("%g", hi) + "], not '" + v +
          "'");
  return x;
}

long integer(const std::string& opt, const std::string& v, double lo, double hi) {
  const double x = number(opt, v, lo, hi);
  if (x != std::floor(x)) usage(opt + " wants an integer, not '" + v + "'");
  return long(x);
}

std::string strip_off(std::string s) {
  if (s.size() > 4 && s.compare(s.size() - 4, 4, ".off") == 0) s.resize(s.size() - 4);
  return s;
}

// <directory of this program>/../vtm.
std::string default_vtm(const char* argv0) {
  std::string self = argv0;
  if (self.find('/') == std::string::npos) {
    char buf[4096];
    const ssize_t k = readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (k <= 0) return "vtm";
    self.assign(buf, size_t(k));
  }
  const size_t slash = self.rfind('/');
  return (slash == 0 ? std::string("") : self.substr(0, slash)) + "/../vtm";
}

Config parse(int argc, char** argv) {
  Config cfg;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--") {
      cfg.flags.assign(argv + i + 1, argv + argc);
      break;
    } else if (a == "--models") {
      cfg.models = value();
    } else if (a == "-n") {
      cfg.n = size_t(integer(a, value(), 1, 1e9));
    } else if (a == "-k") {
      cfg.k_text = value();
      cfg.k = number(a, cfg.k_text, 0, 1e6);
    } else if (a == "--only") {
      std::istringstream in(value());
      std::string name;
      while (std::getline(in, name, ','))
        if (!name.empty()) cfg.only.push_back(strip_off(name));
    } else if (a == "--cgal") {
      cfg.cgal = true;
    } else if (a == "--timeout") {
      cfg.timeout = number(a, value(), 1e-3, 1e7);
    } else if (a == "--jobs") {
      cfg.jobs = int(integer(a, value(), 1, 64));
    } else if (a == "--vtm") {
      cfg.vtm = value();
    } else if (a == "--keep") {
      cfg.keep = value();
    } else if (a == "--csv") {
      cfg.csv = value();
    } else if (a == "--repair") {
      cfg.repair = true;
    } else if (a == "-h" || a == "--help") {
      std::printf(
          "usage: sweep [--models DIR] [-n N] [-k K] [--only A,B,...] [--cgal] [--timeout S]\n"
          "             [--jobs J] [--vtm PATH] [--keep DIR] [--csv FILE] [--repair]\n"
          "             [-- FLAGS...]\n"
          "(details: the comment at the top of bench/sweep.cpp)\n");
      std::exit(0);
    } else {
      usage("unknown argument '" + a + "' (flags for vtm mesh go after --)");
    }
  }
  if (cfg.vtm.empty()) cfg.vtm = default_vtm(argv[0]);
  if (access(cfg.vtm.c_str(), X_OK) != 0)
    usage("no vtm binary at " + cfg.vtm + " (build it, or give --vtm PATH)");
  if (char* real = realpath(cfg.vtm.c_str(), nullptr)) {  // for the header line
    cfg.vtm = real;
    std::free(real);
  }
  return cfg;
}

// The *.off files of dir (names without .off), sorted; --only's if given.
std::vector<std::string> model_names(const Config& cfg) {
  DIR* d = opendir(cfg.models.c_str());
  if (!d) usage("--models: cannot read " + cfg.models + ": " + std::strerror(errno));
  std::vector<std::string> all;
  while (const dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".off") == 0 &&
        file_exists(cfg.models + "/" + name))
      all.push_back(strip_off(name));
  }
  closedir(d);
  std::sort(all.begin(), all.end());
  if (all.empty()) usage("no *.off file in " + cfg.models);
  if (cfg.only.empty()) return all;
  std::vector<std::string> picked;
  for (const std::string& o : cfg.only) {
    if (!std::binary_search(all.begin(), all.end(), o))
      usage("--only: no " + o + ".off in " + cfg.models);
    picked.push_back(o);
  }
  std::sort(picked.begin(), picked.end());
  picked.erase(std::unique(picked.begin(), picked.end()), picked.end());
  return picked;
}

// What `vtm --version` says, e.g. "vtm 0.1.0".
std::string vtm_version(const Config& cfg) {
  const std::string out = cfg.tmp + "/version.out", err = cfg.tmp + "/version.err";
  const CommandResult r = run_command({cfg.vtm, "--version"}, out, err, 30);
  std::string v = first_line(read_text(out));
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r.started && r.exit_code == 0 ? v : std::string();
}

// Removes the files of the temporary directory (all ours), then it.
void remove_dir(const std::string& dir) {
  if (DIR* d = opendir(dir.c_str())) {
    while (const dirent* e = readdir(d)) {
      const std::string name = e->d_name;
      if (name != "." && name != "..") std::remove((dir + "/" + name).c_str());
    }
    closedir(d);
  }
  rmdir(dir.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg = parse(argc, argv);
  const std::vector<std::string> names = model_names(cfg);
  if (!cfg.keep.empty()) {
    if (mkdir(cfg.keep.c_str(), 0755) != 0 && errno != EEXIST) {
      std::fprintf(stderr, "sweep: cannot create %s: %s\n", cfg.keep.c_str(), std::strerror(errno));
      return 73;
    }
    cfg.tmp = cfg.keep;
  } else {
    char tmpl[] = "/tmp/vtm_sweep_XXXXXX";
    if (!mkdtemp(tmpl)) {
      std::fprintf(stderr, "sweep: cannot create a temporary directory: %s\n",
                   std::strerror(errno));
      return 73;
    }
    cfg.tmp = tmpl;
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  for (const std::string& n : names) g_name_width = std::max(g_name_width, int(n.size()));

  const std::string version = vtm_version(cfg);
  if (version.empty()) {
    if (cfg.keep.empty()) remove_dir(cfg.tmp);
    usage("cannot run " + cfg.vtm + " --version");
  }
  std::string flags;
  if (cfg.repair) flags += " --repair (the refused models only)";
  for (const std::string& f : cfg.flags) flags += " " + f;
  std::printf(
      "sweep: %s (%s) on %zu model(s) of %s: vtm mesh -n %zu -k %g%s; timeout %g s, jobs %d%s\n",
      version.c_str(), cfg.vtm.c_str(), names.size(), cfg.models.c_str(), cfg.n, cfg.k,
      flags.c_str(), cfg.timeout, cfg.jobs,
      cfg.cgal ? ", CGAL " CGAL_VERSION_STR " Mesh_3 at vtm's vertex count" : "");
  print_header();
  const Clock::time_point t0 = Clock::now();
  std::vector<Row> rows;
  run_all(cfg, names, rows);
  print_summary(rows, cfg.n, cfg.cgal);
  std::printf(
      "(%.1f s in all; N err%%: (verts - N) / N; <0.25: tets of radius ratio below 0.25; vol "
      "err%%: against\n"
      " the input's enclosed volume; dist%%: mean distance to the input, %% of its box diagonal; "
      "pieces:\n"
      " connected pieces of the mesh / of the input; time: wall seconds of vtm mesh)\n",
      since(t0));
  if (!cfg.csv.empty() && !write_csv(cfg.csv, rows, cfg.n, cfg.cgal))
    std::fprintf(stderr, "sweep: cannot write %s: %s\n", cfg.csv.c_str(), std::strerror(errno));
  if (cfg.keep.empty()) remove_dir(cfg.tmp);
  return 0;
}
