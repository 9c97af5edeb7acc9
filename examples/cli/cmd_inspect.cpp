// `vtm inspect SURFACE [--json] [-n N | -l H] [--feature-angle A | --no-features]
//               [--allow-self-intersections] [--repair]`
//
// Reads a boundary surface, validates and repairs it, finds its sharp
// features and builds its local feature size, the same steps (and the same
// settings) as vtm::prepare_domain, and prints what it found: counts,
// topology, volume, bounding box, creases (those kept at the scale of a
// mesh of N vertices or of edge length H, as vtm mesh would judge them, and
// those dropped), corners, lfs, repairs and the time of each phase; as
// aligned text, or as one JSON object with --json. With --repair, instead:
// what the winding-number repair sees (vtm/domain/repair.h) in a surface
// that may be open, self-intersecting or non-manifold.
// Inputs:  SURFACE  an .off, .obj, .stl or .ply triangle surface
// Output:  on stdout; nothing is written to disk
// Errors:  64 for a bad option (or unknown extension), 65 for malformed or
//          invalid data (the message names the file and the line, byte or
//          element), 66 when the file cannot be read.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../../vtm/domain/features.h"
#include "../../vtm/domain/lfs.h"
#include "../../vtm/domain/repair.h"
#include "../../vtm/mesher.h"
#include "../../vtm/domain/surface_check.h"
#include "cli.h"

namespace vtm_cli {

namespace {

struct InspectArgs {
  std::string input;
  bool json = false;
  double feature_angle = 20.0;  // degrees; 0 turns feature detection off
  bool allow_self_intersections = false;
  bool repair = false;  // what --repair would see, instead of the validation
  vtm::Options scale;   // vertices / edge_length: the scale features are judged at
};

InspectArgs parse_inspect_args(Args& args) {
  InspectArgs a;
  bool angle_given = false, no_features = false;
  while (!args.done()) {
    const std::string s = args.next();
    if (s == "--json") {
      a.json = true;
    } else if (s == "--feature-angle") {
      a.feature_angle = args.number(s);
      if (!(a.feature_angle >= 0 && a.feature_angle < 180))
        throw UsageError{"inspect: --feature-angle must be in [0, 180) degrees"};
      angle_given = true;
    } else if (s == "--no-features") {
      no_features = true;
    } else if (s == "-n") {
      const double n = args.number(s);
      if (!(n >= 4 && n < 1e9)) throw UsageError{"inspect: -n must be at least 4"};
      a.scale.vertices = size_t(n);
    } else if (s == "-l") {
      a.scale.edge_length = args.number(s);
      if (!(a.scale.edge_length > 0) || !std::isfinite(a.scale.edge_length))
        throw UsageError{"inspect: -l must be a number > 0"};
    } else if (s == "--allow-self-intersections") {
      a.allow_self_intersections = true;
    } else if (s == "--repair") {
      a.repair = true;
    } else if (s.size() > 1 && s[0] == '-') {
      throw UsageError{"inspect: unknown option '" + s + "'"};
    } else if (a.input.empty()) {
      a.input = s;
    } else {
      throw UsageError{"inspect: more than one input file ('" + a.input + "', '" + s + "')"};
    }
  }
  if (a.input.empty()) throw UsageError{"inspect: no SURFACE file given"};
  if (angle_given && no_features)
    throw UsageError{"inspect: --feature-angle and --no-features exclude each other"};
  if (no_features) a.feature_angle = 0;
  return a;
}

// What inspect found, gathered before printing.
struct Inspection {
  std::string file;
  double feature_angle = 0;
  vtm::SurfaceReport report;
  size_t crease_edges = 0, crease_polylines = 0, corners = 0;
  size_t crease_candidates = 0, smooth_at_scale = 0, short_dropped = 0, crowded_dropped = 0;
  size_t crowded_keep_vertices = 0;  // about the budget that would keep the crowded ones
  double feature_scale = 0;
  size_t lfs_samples = 0, lfs_poles = 0;
  int lfs_rounds = 0;
  double lfs_min = 0, lfs_median = 0, lfs_max = 0;
  double t_read = 0, t_check = 0, t_features = 0, t_lfs = 0;
};

// The median as vtm::prepare_domain takes it: the element of rank n / 2.
double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Prefixes the file name to an error of a step that does not know it.
[[noreturn]] void rethrow_with_file(const vtm::Error& e, const std::string& file) {
  throw vtm::Error(e.code(), file + ": " + e.what());
}

Inspection inspect(const InspectArgs& a) {
  Inspection r;
  r.file = a.input;
  r.feature_angle = a.feature_angle;

  double t = now_seconds();
  vtm::Surface s = vtm::read_surface(a.input);  // names file and line itself
  r.t_read = now_seconds() - t;

  t = now_seconds();
  vtm::SurfaceCheckOptions check;
  check.allow_self_intersections = a.allow_self_intersections;
  try {
    r.report = vtm::check_surface(s, check);
  } catch (const vtm::Error& e) {
    rethrow_with_file(e, a.input);
  }
  r.t_check = now_seconds() - t;

  t = now_seconds();
  vtm::FeatureOptions fo;
  fo.angle_degrees = a.feature_angle;
  fo.scale = vtm::feature_scale(r.report, a.scale);
  const vtm::Features f = vtm::detect_features(s, fo);
  r.feature_scale = fo.scale;
  r.crease_candidates = f.candidate_edges;
  r.smooth_at_scale = f.smooth_at_scale;
  r.short_dropped = f.short_dropped;
  r.crowded_dropped = f.crowded_dropped;
  r.crowded_keep_vertices = vtm::vertices_for_scale(r.report, f.crowded_keep_scale);
  r.crease_edges = f.num_edges();
  r.crease_polylines = f.num_polylines();
  r.corners = f.corners.size();
  r.t_features = now_seconds() - t;

  // The lfs options vtm::prepare_domain (and so vtm mesh) uses.
  t = now_seconds();
  vtm::LocalFeatureSize lfs;
  try {
    vtm::LfsOptions lo;
    lo.feature_angle_degrees = a.feature_angle;
    lo.creases = &f.edges;
    lfs.build(s, lo);
  } catch (const vtm::Error& e) {
    rethrow_with_file(e, a.input);
  }
  const std::vector<double>& l = lfs.sample_lfs();
  r.lfs_samples = l.size();
  r.lfs_poles = lfs.num_poles();
  r.lfs_rounds = lfs.rounds();
  if (!l.empty()) {
    r.lfs_min = *std::min_element(l.begin(), l.end());
    r.lfs_max = *std::max_element(l.begin(), l.end());
    r.lfs_median = median_of(l);
  }
  r.t_lfs = now_seconds() - t;
  return r;
}

double diagonal(const vtm::SurfaceReport& rep) {
  const double dx = rep.hi[0] - rep.lo[0], dy = rep.hi[1] - rep.lo[1], dz = rep.hi[2] - rep.lo[2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// The genus of a closed orientable shell from its Euler characteristic
// 2 - 2g, or -1 when that does not give one (odd or > 2).
long long genus_of(long long euler) {
  if (euler > 2 || (2 - euler) % 2 != 0) return -1;
  return (2 - euler) / 2;
}

// ---- text -------------------------------------------------------------

// One aligned line: the label padded to a fixed column, then the value.
void line(const char* label, const std::string& value) {
  std::printf("%-22s %s\n", label, value.c_str());
}

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

std::string count(size_t n) { return std::to_string(n); }

void print_text(const Inspection& r) {
  const vtm::SurfaceReport& rep = r.report;
  line("file", r.file);
  line("vertices", count(rep.vertices));
  line("faces", count(rep.triangles));
  line("edges", count(rep.edges));
  line("shells", count(rep.shells));
  line("components", count(rep.components));
  line("voids", count(rep.voids));
  line("Euler characteristic", std::to_string(rep.euler));
  for (size_t i = 0; i < rep.shell.size(); ++i) {
    const vtm::SurfaceShell& sh = rep.shell[i];
    std::string v = count(sh.triangles) + " faces, " + count(sh.vertices) + " vertices, " +
                    (sh.depth % 2 ? "void" : "outer") + " (depth " + std::to_string(sh.depth) +
                    "), Euler " + std::to_string(sh.euler);
    const long long g = genus_of(sh.euler);
    if (g >= 0) v += ", genus " + std::to_string(g);
    v += ", volume " + fmt("%.9g", sh.volume);
    const std::string label = "  shell " + std::to_string(i);
    line(label.c_str(), v);
  }
  line("volume", fmt("%.9g", rep.volume));
  line("bounding box min",
       fmt("%.9g", rep.lo[0]) + " " + fmt("%.9g", rep.lo[1]) + " " + fmt("%.9g", rep.lo[2]));
  line("bounding box max",
       fmt("%.9g", rep.hi[0]) + " " + fmt("%.9g", rep.hi[1]) + " " + fmt("%.9g", rep.hi[2]));
  line("bounding box diagonal", fmt("%.9g", diagonal(rep)));
  line("feature angle",
       r.feature_angle > 0 ? fmt("%g", r.feature_angle) + " degrees" : std::string("off"));
  line("feature scale", fmt("%.9g", r.feature_scale) + " (target edge length)");
  line("crease edges", count(r.crease_edges) + " kept of " + count(r.crease_candidates) +
                           " sharp edges; dropped: " + count(r.smooth_at_scale) +
                           " not sharp at the scale, " + count(r.crowded_dropped) +
                           " crowded (closer to a longer crease than the tets can follow" +
                           (r.crowded_dropped ? ": about " + count(r.crowded_keep_vertices) +
                                                    " vertices would keep them"
                                              : std::string()) +
                           "), " + count(r.short_dropped) + " short and isolated");
  line("crease polylines", count(r.crease_polylines));
  line("corners", count(r.corners));
  line("lfs samples", count(r.lfs_samples) + " (" + std::to_string(r.lfs_rounds) + " round" +
                          (r.lfs_rounds == 1 ? "" : "s") + ", " + count(r.lfs_poles) + " poles)");
  line("lfs min", fmt("%.9g", r.lfs_min));
  line("lfs median", fmt("%.9g", r.lfs_median));
  line("lfs max", fmt("%.9g", r.lfs_max));
  if (rep.repairs.empty()) line("repairs", "none");
  for (size_t i = 0; i < rep.repairs.size(); ++i) line(i == 0 ? "repairs" : "", rep.repairs[i]);
  line("time read", fmt("%.3f s", r.t_read));
  line("time check", fmt("%.3f s", r.t_check));
  line("time features", fmt("%.3f s", r.t_features));
  line("time lfs", fmt("%.3f s", r.t_lfs));
  line("time total", fmt("%.3f s", r.t_read + r.t_check + r.t_features + r.t_lfs));
}

// ---- JSON -------------------------------------------------------------

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += char(c);
        }
    }
  }
  return out + "\"";
}

// %.17g (reads back bitwise equal); JSON has no inf or NaN: null.
std::string json_number(double x) {
  return std::isfinite(x) ? fmt("%.17g", x) : std::string("null");
}

std::string json_point(const double* p) {
  return "[" + json_number(p[0]) + ", " + json_number(p[1]) + ", " + json_number(p[2]) + "]";
}

void print_json(const Inspection& r) {
  const vtm::SurfaceReport& rep = r.report;
  std::string o = "{\n";
  auto key = [&o](const char* k, const std::string& v, bool last = false) {
    o += "  \"" + std::string(k) + "\": " + v + (last ? "\n" : ",\n");
  };
  key("file", json_string(r.file));
  key("vertices", count(rep.vertices));
  key("faces", count(rep.triangles));
  key("edges", count(rep.edges));
  key("shells", count(rep.shells));
  key("components", count(rep.components));
  key("voids", count(rep.voids));
  key("euler_characteristic", std::to_string(rep.euler));
  std::string shells = "[";
  for (size_t i = 0; i < rep.shell.size(); ++i) {
    const vtm::SurfaceShell& sh = rep.shell[i];
    const long long g = genus_of(sh.euler);
    shells += std::string(i ? ",\n    " : "\n    ") + "{\"faces\": " + count(sh.triangles) +
              ", \"vertices\": " + count(sh.vertices) + ", \"depth\": " + std::to_string(sh.depth) +
              ", \"void\": " + (sh.depth % 2 ? "true" : "false") +
              ", \"euler_characteristic\": " + std::to_string(sh.euler) +
              ", \"genus\": " + (g >= 0 ? std::to_string(g) : std::string("null")) +
              ", \"volume\": " + json_number(sh.volume) + "}";
  }
  shells += rep.shell.empty() ? "]" : "\n  ]";
  key("shell", shells);
  key("volume", json_number(rep.volume));
  key("bbox_min", json_point(rep.lo));
  key("bbox_max", json_point(rep.hi));
  key("bbox_diagonal", json_number(diagonal(rep)));
  key("feature_angle", json_number(r.feature_angle));
  key("feature_scale", json_number(r.feature_scale));
  key("crease_edges", count(r.crease_edges));
  key("crease_candidates", count(r.crease_candidates));
  key("creases_smooth_at_scale", count(r.smooth_at_scale));
  key("creases_crowded_dropped", count(r.crowded_dropped));
  key("creases_crowded_keep_vertices", count(r.crowded_keep_vertices));
  key("creases_short_dropped", count(r.short_dropped));
  key("crease_polylines", count(r.crease_polylines));
  key("corners", count(r.corners));
  key("lfs_samples", count(r.lfs_samples));
  key("lfs_poles", count(r.lfs_poles));
  key("lfs_rounds", std::to_string(r.lfs_rounds));
  key("lfs_min", json_number(r.lfs_min));
  key("lfs_median", json_number(r.lfs_median));
  key("lfs_max", json_number(r.lfs_max));
  std::string repairs = "[";
  for (size_t i = 0; i < rep.repairs.size(); ++i)
    repairs += (i ? ", " : "") + json_string(rep.repairs[i]);
  key("repairs", repairs + "]");
  key("seconds",
      "{\"read\": " + json_number(r.t_read) + ", \"check\": " + json_number(r.t_check) +
          ", \"features\": " + json_number(r.t_features) + ", \"lfs\": " + json_number(r.t_lfs) +
          "}",
      true);
  o += "}\n";
  std::fputs(o.c_str(), stdout);
}

}  // namespace

// ---- --repair ------------------------------------------------------------

// What the winding-number repair sees (vtm/domain/repair.h), as rows of
// (JSON key, text label, value), printed as text or as one JSON object.
void print_repair(const std::string& file, const vtm::RepairReport& r, double seconds, bool json) {
  const double area_kept = r.input_area > 0 ? 100 * r.kept_area / r.input_area : 0;
  const std::vector<std::array<std::string, 3>> rows = {
      {"file", "file", json ? json_string(file) : file},
      {"triangles", "triangles", count(r.input_triangles)},
      {"welded_vertices", "welded vertices", count(r.welded_vertices)},
      {"degenerate_triangles", "degenerate triangles", count(r.degenerate_triangles)},
      {"duplicate_triangles", "repeated triangles", count(r.duplicate_triangles)},
      {"pieces", "pieces", count(r.pieces)},
      {"flipped_triangles", "flipped to agree", count(r.flipped_triangles)},
      {"kept", "kept as boundary", count(r.kept)},
      {"kept_reversed", "kept, reversed", count(r.kept_reversed)},
      {"buried", "dropped, inside", count(r.buried)},
      {"outside", "dropped, outside", count(r.outside)},
      {"area_kept_percent", "area kept", json ? json_number(area_kept) : fmt("%.2f%%", area_kept)},
      {"holes", "open loops", count(r.holes)},
      {"hole_edges", "hole edges", count(r.hole_edges)},
      {"hole_length", "hole length",
       json ? json_number(r.hole_length) : fmt("%.6g", r.hole_length)},
      {"filled_holes", "holes capped", count(r.filled_holes)},
      {"fill_triangles", "cap triangles", count(r.fill_triangles)},
      {"nonmanifold_edges", "non-manifold edges", count(r.nonmanifold_edges)},
      {"volume", "winding volume", json ? json_number(r.volume) : fmt("%.6g", r.volume)},
      {"components", "pieces of the solid", count(r.components)},
      {"oriented_volume", "oriented volume",
       json ? json_number(r.oriented_volume) : fmt("%.6g", r.oriented_volume)},
      {"volume_grid", "volume grid", count(size_t(r.grid_cells))},
      {"seconds", "time", json ? json_number(seconds) : fmt("%.3f s", seconds)},
  };
  if (!json) {
    for (const auto& row : rows) line(row[1].c_str(), row[2]);
    if (r.volume == 0) line("note", "the winding number is nowhere 1/2 or more: an empty domain");
    return;
  }
  std::string o = "{\n";
  for (size_t i = 0; i < rows.size(); ++i)
    o += "  \"" + rows[i][0] + "\": " + rows[i][2] + (i + 1 < rows.size() ? ",\n" : "\n");
  std::fputs((o + "}\n").c_str(), stdout);
}

int run_inspect(Args& args) {
  const InspectArgs a = parse_inspect_args(args);
  if (a.repair) {
    const auto start = std::chrono::steady_clock::now();
    const vtm::RepairedBoundary repaired = vtm::repair_boundary(vtm::read_surface(a.input));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    print_repair(a.input, repaired.report, seconds, a.json);
    if (std::fflush(stdout) != 0 || std::ferror(stdout))
      throw vtm::Error(vtm::Error::Code::CannotCreate, "inspect: cannot write to standard output");
    return kOk;
  }
  const Inspection r = inspect(a);
  if (a.json) {
    print_json(r);
  } else {
    print_text(r);
  }
  if (std::fflush(stdout) != 0 || std::ferror(stdout))
    throw vtm::Error(vtm::Error::Code::CannotCreate, "inspect: cannot write to standard output");
  return kOk;
}

}  // namespace vtm_cli
