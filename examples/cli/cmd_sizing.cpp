// `vtm sizing SURFACE [-k K] [-n N] [--feature-angle A] --slice x|y|z=VALUE
//  -o SLICE.svg|SLICE.png [--json]`: a colour-mapped cross-section of the
// sizing field (paper Figs. 1 and 9), to see what K does before meshing.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "../../vtm/mesher.h"
#include "../pictures/slice_picture.h"
#include "cli.h"

namespace vtm_cli {

namespace {

const char* kSizingHelp =
    "usage: vtm sizing SURFACE --slice x|y|z=VALUE -o SLICE.svg|SLICE.png [options]\n"
    "\n"
    "Computes the sizing field mu(x) = min_s [K |x - s| + lfs(s)] on the grid\n"
    "that 'vtm mesh' would use, and draws it on the plane x, y or z = VALUE:\n"
    "mu colour-mapped inside the domain (grey outside), the boundary's trace in\n"
    "black, a colour scale with the slice's min and max.\n"
    "\n"
    "options:\n"
    "  -k, --gradation K      the gradation K >= 0 (default 1; 0: uniform)\n"
    "  -n, --vertices N       the vertex budget the grid is sized for (default 1000)\n"
    "  --feature-angle A      crease angle in degrees (default 20; 0: no features)\n"
    "  --slice AXIS=VALUE     the plane, e.g. z=0 (VALUE inside the bounding box)\n"
    "  -o, --output FILE      .svg or .png\n"
    "  --range LO:HI          a fixed colour scale (to compare pictures; values\n"
    "                         beyond it get the end colours); default: the\n"
    "                         slice's min and max\n"
    "  --json                 print the figures as JSON\n";

std::string lower_extension(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return "";
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = char(std::tolower((unsigned char)c));
  return ext;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if ((unsigned char)c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// "LO:HI" with finite LO < HI.
bool parse_range(const std::string& r, double& lo, double& hi) {
  const size_t colon = r.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == r.size()) return false;
  const std::string a = r.substr(0, colon), b = r.substr(colon + 1);
  char* ea = nullptr;
  char* eb = nullptr;
  lo = std::strtod(a.c_str(), &ea);
  hi = std::strtod(b.c_str(), &eb);
  return *ea == '\0' && *eb == '\0' && std::isfinite(lo) && std::isfinite(hi) && lo < hi;
}

}  // namespace

int run_sizing(Args& args) {
  std::string input, output, slice_arg;
  vtm::Options options;
  bool json = false;
  double range_lo = 0, range_hi = 0;
  while (!args.done()) {
    std::string a = args.next();
    if (a == "-h" || a == "--help") {
      std::printf("%s", kSizingHelp);
      return kOk;
    } else if (a == "-k" || a == "--gradation") {
      options.gradation = args.number(a);
      if (!(options.gradation >= 0) || !std::isfinite(options.gradation))
        throw UsageError{"sizing: the gradation K must be a finite number >= 0"};
    } else if (a == "-n" || a == "--vertices") {
      options.vertices = size_t(args.integer(a, 4, 1000000000));
    } else if (a == "--feature-angle") {
      options.feature_angle = args.number(a);
      if (!(options.feature_angle >= 0 && options.feature_angle < 180))
        throw UsageError{"sizing: the feature angle must be in [0, 180) degrees"};
    } else if (a == "--slice") {
      slice_arg = args.value(a);
    } else if (a == "-o" || a == "--output") {
      output = args.value(a);
    } else if (a == "--range") {
      const std::string r = args.value(a);
      if (!parse_range(r, range_lo, range_hi))
        throw UsageError{"sizing: --range must be LO:HI with LO < HI: '" + r + "'"};
    } else if (a == "--json") {
      json = true;
    } else if (a.size() > 1 && a[0] == '-') {
      throw UsageError{"sizing: unknown option '" + a + "'"};
    } else if (input.empty()) {
      input = a;
    } else {
      throw UsageError{"sizing: more than one input file ('" + input + "', '" + a + "')"};
    }
  }
  if (input.empty()) throw UsageError{"sizing: no SURFACE file given"};
  if (slice_arg.empty()) throw UsageError{"sizing: --slice x|y|z=VALUE is required"};
  if (output.empty()) throw UsageError{"sizing: -o SLICE.svg or SLICE.png is required"};
  const std::string ext = lower_extension(output);
  if (ext != "svg" && ext != "png")
    throw UsageError{"sizing: the output must end in .svg or .png: " + output};
  // --slice AXIS=VALUE
  int axis = -1;
  if (slice_arg.size() >= 3 && slice_arg[1] == '=') {
    const char c = char(std::tolower((unsigned char)slice_arg[0]));
    axis = c == 'x' ? 0 : c == 'y' ? 1 : c == 'z' ? 2 : -1;
  }
  if (axis < 0)
    throw UsageError{"sizing: --slice must be x=VALUE, y=VALUE or z=VALUE: '" + slice_arg + "'"};
  const std::string value_text = slice_arg.substr(2);
  char* end = nullptr;
  const double value = std::strtod(value_text.c_str(), &end);
  if (*end != '\0' || !std::isfinite(value))
    throw UsageError{"sizing: --slice: not a number: '" + value_text + "'"};

  const double t0 = now_seconds();
  const vtm::Surface surface = vtm::read_surface(input);
  vtm::MeshInfo info;
  const vtm::Domain domain = vtm::prepare_domain(surface, options, info);
  const double t1 = now_seconds();
  const double lo = domain.report.lo[axis], hi = domain.report.hi[axis];
  if (!(value >= lo && value <= hi)) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "sizing: --slice %c=%g is outside the bounding box [%g, %g] of %s", "xyz"[axis],
                  value, lo, hi, input.c_str());
    throw UsageError{buf};
  }
  const vtm::SizingGrid field = vtm::build_sizing(domain, options, options.vertices, info);
  const double t2 = now_seconds();
  double mu_lo = INFINITY, mu_hi = -INFINITY;
  size_t inside_nodes = 0;
  for (size_t node = 0; node < field.mu.size(); ++node)
    if (field.inside[node]) {
      ++inside_nodes;
      mu_lo = std::min(mu_lo, double(field.mu[node]));
      mu_hi = std::max(mu_hi, double(field.mu[node]));
    }
  if (inside_nodes == 0) mu_lo = mu_hi = 0;
  vtm::SliceField slice = vtm::make_slice(field, domain.surface, axis, value);
  slice.scale_lo = range_lo;
  slice.scale_hi = range_hi;
  char title[160];
  std::snprintf(title, sizeof title, "mu on %c = %g, K = %g", "xyz"[axis], value,
                options.gradation);
  vtm::write_slice_picture(output, slice, title);
  const double t3 = now_seconds();

  const vtm::GridSpec& g = field.grid;
  if (json) {
    std::printf("{\"input\": %s, \"output\": %s, \"gradation\": %.17g, \"vertices\": %zu,\n",
                json_string(input).c_str(), json_string(output).c_str(), options.gradation,
                options.vertices);
    std::printf(" \"grid\": [%d, %d, %d], \"cell\": %.17g, \"inside_nodes\": %zu,\n", g.n[0],
                g.n[1], g.n[2], g.h, inside_nodes);
    std::printf(" \"mu_min\": %.9g, \"mu_max\": %.9g, \"lfs_min\": %.9g, \"lfs_max\": %.9g,\n",
                mu_lo, mu_hi, info.lfs_min, info.lfs_max);
    std::printf(
        " \"slice\": {\"axis\": \"%c\", \"value\": %.17g, \"cells\": [%d, %d], \"inside_cells\": "
        "%zu, "
        "\"mu_min\": %.9g, \"mu_max\": %.9g, \"trace_polylines\": %zu},\n",
        "xyz"[axis], value, slice.nu, slice.nv, slice.inside_cells, slice.mu_min, slice.mu_max,
        slice.trace.size());
    std::printf(" \"seconds\": {\"surface\": %.6f, \"sizing\": %.6f, \"picture\": %.6f}}\n",
                t1 - t0, t2 - t1, t3 - t2);
    return kOk;
  }
  std::printf("grid        %d x %d x %d nodes, cell %.6g, %zu inside\n", g.n[0], g.n[1], g.n[2],
              g.h, inside_nodes);
  std::printf("mu inside   min %.6g, max %.6g (K = %g; lfs %.6g .. %.6g)\n", mu_lo, mu_hi,
              options.gradation, info.lfs_min, info.lfs_max);
  std::printf(
      "slice       %c = %g: %d x %d cells, %zu inside, mu %.6g .. %.6g, %zu trace polylines\n",
      "xyz"[axis], value, slice.nu, slice.nv, slice.inside_cells, slice.mu_min, slice.mu_max,
      slice.trace.size());
  std::printf("time        surface %.3f s, sizing %.3f s, picture %.3f s\n", t1 - t0, t2 - t1,
              t3 - t2);
  std::printf("wrote       %s\n", output.c_str());
  return kOk;
}

}  // namespace vtm_cli
