// `vtm sizing` and the pictures behind it: the SVG writer, the PNG writer
// (checked with Python's xml and zlib, independent of our code), the slice
// of the sizing field and its surface trace, and the command's exit codes.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.h"
#include "surface_text.h"
#include "vtm.h"
#include "vtm/mesher.h"
#include "examples/pictures/png.h"
#include "examples/pictures/slice_picture.h"
#include "examples/pictures/svg.h"

using vtm_test::off_text;
using vtm_test::run_vtm;

namespace {

// Runs a shell command, returns its stdout and sets the exit code.
std::string shell(const std::string& cmd, int* code = nullptr) {
  std::string out;
  FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
  if (!pipe) return out;
  char buf[4096];
  size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, got);
  const int status = pclose(pipe);
  if (code) *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

// The torus of the issue's pictures: R = 1, r = 0.4.
std::string write_torus(const std::string& dir) {
  const std::string path = dir + "/torus.off";
  vtm_test::write_file(path, off_text(vtm::make_torus(1.0, 0.4, 96, 48)));
  return path;
}

// A number after `"key": ` in the JSON output.
double json_number(const std::string& text, const std::string& key) {
  const size_t at = text.find("\"" + key + "\": ");
  REQUIRE(at != std::string::npos);
  return std::strtod(text.c_str() + at + key.size() + 4, nullptr);
}

// Parses an SVG with Python's ElementTree and prints: the number of rects in
// <g id="cells">, their distinct fills, the polylines in <g id="trace">,
// the fewest points of a polyline, how many are closed, whether there is a
// legend group.
const char* kSvgInfo = R"PY(
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
assert root.tag == '{http://www.w3.org/2000/svg}svg', root.tag
groups = {g.get('id'): g for g in root.iter('{http://www.w3.org/2000/svg}g')}
cells = [r for r in groups['cells'] if r.tag.endswith('rect')]
fills = set(r.get('fill') for r in cells)
lines = [p.get('points').split() for p in groups['trace'] if p.tag.endswith('polyline')]
closed = sum(1 for p in lines if p[0] == p[-1])
fewest = min(len(p) for p in lines) if lines else 0
print(len(cells), len(fills), len(lines), fewest, closed, int('legend' in groups))
)PY";

struct SvgInfo {
  int cells = -1, fills = -1, polylines = -1, fewest = -1, closed = -1, legend = -1;
};

SvgInfo svg_info(const std::string& dir, const std::string& svg) {
  vtm_test::write_file(dir + "/svg_info.py", kSvgInfo);
  int code = -1;
  const std::string out = shell("/usr/bin/python3 " + dir + "/svg_info.py " + svg, &code);
  INFO(out);
  REQUIRE(code == 0);
  SvgInfo s;
  std::istringstream in(out);
  in >> s.cells >> s.fills >> s.polylines >> s.fewest >> s.closed >> s.legend;
  return s;
}

// Checks a PNG with Python: signature, chunk CRCs (zlib.crc32), IHDR, the
// IDAT stream decoded by zlib.decompress, filter bytes; writes the pixels
// (RGB, rows top down) to OUT and prints "width height".
const char* kPngCheck = R"PY(
import sys, struct, zlib
data = open(sys.argv[1], 'rb').read()
assert data[:8] == b'\x89PNG\r\n\x1a\n', 'signature'
pos, chunks = 8, []
while pos < len(data):
    n, = struct.unpack('>I', data[pos:pos+4])
    kind = data[pos+4:pos+8]
    body = data[pos+8:pos+8+n]
    crc, = struct.unpack('>I', data[pos+8+n:pos+12+n])
    assert zlib.crc32(kind + body) & 0xffffffff == crc, 'crc of ' + kind.decode()
    chunks.append((kind, body))
    pos += 12 + n
assert pos == len(data), 'trailing bytes'
assert chunks[0][0] == b'IHDR' and chunks[-1][0] == b'IEND', 'chunk order'
w, h, depth, colour, comp, filt, interlace = struct.unpack('>IIBBBBB', chunks[0][1])
assert (depth, colour, comp, filt, interlace) == (8, 2, 0, 0, 0), 'IHDR fields'
raw = zlib.decompress(b''.join(b for k, b in chunks if k == b'IDAT'))
assert len(raw) == h * (3 * w + 1), 'data size'
rows = [raw[y * (3 * w + 1):(y + 1) * (3 * w + 1)] for y in range(h)]
assert all(r[0] == 0 for r in rows), 'filter bytes'
open(sys.argv[2], 'wb').write(b''.join(r[1:] for r in rows))
print(w, h)
)PY";

// Runs kPngCheck; returns the pixels and sets width and height.
std::string png_pixels(const std::string& dir, const std::string& png, int& w, int& h) {
  vtm_test::write_file(dir + "/png_check.py", kPngCheck);
  int code = -1;
  const std::string out =
      shell("/usr/bin/python3 " + dir + "/png_check.py " + png + " " + dir + "/pixels.rgb", &code);
  INFO(out);
  REQUIRE(code == 0);
  std::istringstream in(out);
  in >> w >> h;
  return vtm_test::read_file(dir + "/pixels.rgb");
}

}  // namespace

TEST_CASE("crc32 and adler32: the standard check values") {
  const std::string digits = "123456789";
  const auto* d = reinterpret_cast<const uint8_t*>(digits.data());
  CHECK(vtm::crc32(d, digits.size()) == 0xCBF43926u);
  CHECK(vtm::crc32(d + 4, 5, vtm::crc32(d, 4)) == 0xCBF43926u);  // continued
  const std::string wiki = "Wikipedia";
  CHECK(vtm::adler32(reinterpret_cast<const uint8_t*>(wiki.data()), wiki.size()) == 0x11E60398u);
  CHECK(vtm::crc32(nullptr, 0) == 0);
  CHECK(vtm::adler32(nullptr, 0) == 1);
  // Adler-32 over more than the 5552-byte overflow block, against a direct sum.
  std::vector<uint8_t> big(100000);
  for (size_t i = 0; i < big.size(); ++i) big[i] = uint8_t((i * 7919) >> 3);
  uint64_t a = 1, b = 0;
  for (uint8_t x : big) {
    a = (a + x) % 65521;
    b = (b + a) % 65521;
  }
  CHECK(vtm::adler32(big.data(), big.size()) == uint32_t((b << 16) | a));
}

TEST_CASE("encode_png: several stored blocks, decoded by Python's zlib to the same pixels") {
  const std::string dir = vtm_test::temp_dir("png");
  // 203 x 117 x 3 bytes = 71 kB: two stored blocks; odd sizes catch
  // row-stride mistakes.
  vtm::RgbImage im(203, 117);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      uint8_t* p = im.at(x, y);
      p[0] = uint8_t(x);
      p[1] = uint8_t(y * 2);
      p[2] = uint8_t((x * y) ^ 0x5A);
    }
  vtm::write_png(dir + "/a.png", im);
  int w = 0, h = 0;
  const std::string pixels = png_pixels(dir, dir + "/a.png", w, h);
  CHECK(w == 203);
  CHECK(h == 117);
  CHECK(pixels == std::string(im.rgb.begin(), im.rgb.end()));
  CHECK_THROWS_AS(vtm::encode_png(vtm::RgbImage()), vtm::Error);
  CHECK_THROWS_AS(vtm::write_png("/nonexistent-dir/a.png", im), vtm::Error);
}

TEST_CASE("svg writer: fixed-precision numbers, escaping, groups, parses as XML") {
  vtm::SvgWriter svg(100, 50, 2);
  CHECK(svg.number(1.0) == "1");
  CHECK(svg.number(-0.001) == "0");
  CHECK(svg.number(2.345678) == "2.35");
  CHECK(svg.number(-12.5) == "-12.5");
  svg.begin_group("g1");
  svg.rect(1, 2, 3, 4, vtm::SvgStyle::filled({255, 0, 16}));
  const double xy[6] = {0, 0, 10, 0, 5, 8};
  svg.polygon(xy, 3, vtm::SvgStyle::stroked({0, 0, 0}, 0.5));
  svg.polyline(xy, 3, vtm::SvgStyle::stroked({1, 2, 3}, 1));
  svg.line(0, 0, 1, 1, vtm::SvgStyle::stroked({0, 0, 0}, 1));
  svg.text(5, 5, "a < b & \"c\"", 10);
  svg.end_group();
  svg.colour_scale(80, 5, 10, 40, 8, "max", "min", "mu");
  const std::string doc = svg.str();
  CHECK(doc.find("fill=\"#ff0010\"") != std::string::npos);
  CHECK(doc.find("a &lt; b &amp; &quot;c&quot;") != std::string::npos);
  CHECK(doc.find("points=\"0,0 10,0 5,8\"") != std::string::npos);
  const std::string dir = vtm_test::temp_dir("svg");
  svg.save(dir + "/a.svg");
  CHECK(vtm_test::read_file(dir + "/a.svg") == doc);
  int code = -1;
  const std::string out = shell(
      "/usr/bin/python3 -c \"import sys, xml.etree.ElementTree as ET; r = "
      "ET.parse(sys.argv[1]).getroot(); "
      "print(sum(1 for e in r.iter() if e.tag.endswith('rect')))\" " +
          dir + "/a.svg",
      &code);
  CHECK(code == 0);
  CHECK(std::atoi(out.c_str()) == 1 + 8 + 1);  // the rect, 8 legend bands, the legend frame
  CHECK_THROWS_AS(svg.end_group(), vtm::Error);
}

TEST_CASE("colour map: the viridis-like ends, clamped, monotone in lightness") {
  CHECK(vtm::colour_map(0) == vtm::Rgb{68, 1, 84});
  CHECK(vtm::colour_map(1) == vtm::Rgb{253, 231, 37});
  CHECK(vtm::colour_map(-3) == vtm::colour_map(0));
  CHECK(vtm::colour_map(7) == vtm::colour_map(1));
  CHECK(vtm::colour_map(std::nan("")) == vtm::colour_map(0));
  double last = -1;
  for (int i = 0; i <= 100; ++i) {
    const vtm::Rgb c = vtm::colour_map(i / 100.0);
    const double luma = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
    CHECK(luma >= last - 0.5);  // never darker (up to rounding)
    last = luma;
  }
}

TEST_CASE("plane_trace: closed loops on the torus's circles, also through vertices on the plane") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 96, 48);
  // z = 0 passes exactly through a ring of vertices (the tube's equators);
  // z = 0.123 through none.
  for (double z : {0.0, 0.123}) {
    const auto loops = vtm::plane_trace(torus, 2, z);
    REQUIRE(loops.size() == 2);
    const double tube = std::sqrt(0.16 - z * z);
    int inner = 0, outer = 0;
    for (const std::vector<double>& line : loops) {
      REQUIRE(line.size() >= 2 * 96);
      CHECK(line[0] == line[line.size() - 2]);  // closed
      CHECK(line[1] == line.back());
      const double r0 = std::hypot(line[0], line[1]);
      const bool is_inner = r0 < 1;
      (is_inner ? inner : outer)++;
      const double want = is_inner ? 1 - tube : 1 + tube;
      for (size_t k = 0; k < line.size(); k += 2) {
        // A facetted circle: within the chord sag of the 96 and 48 segments.
        CHECK(std::abs(std::hypot(line[k], line[k + 1]) - want) < 0.02);
      }
    }
    CHECK(inner == 1);
    CHECK(outer == 1);
  }
  // A plane missing the surface gives nothing.
  CHECK(vtm::plane_trace(torus, 2, 0.5).empty());
  CHECK_THROWS_AS(vtm::plane_trace(torus, 3, 0.0), vtm::Error);
}

TEST_CASE("make_slice: mu largest on the torus's core circle, smallest at the boundary") {
  const vtm::Surface torus = vtm::make_torus(1.0, 0.4, 96, 48);
  vtm::Options options;
  options.gradation = 0.5;
  vtm::MeshInfo info;
  const vtm::Domain domain = vtm::prepare_domain(torus, options, info);
  const vtm::SizingGrid field = vtm::build_sizing(domain, options, 1000, info);
  const vtm::SliceField sl = vtm::make_slice(field, domain.surface, 2, 0.0);
  REQUIRE(sl.inside_cells > 0);
  double r_max = 0, r_min = 0;
  size_t counted = 0;
  for (int j = 0; j < sl.nv; ++j)
    for (int i = 0; i < sl.nu; ++i) {
      const size_t c = size_t(j) * size_t(sl.nu) + size_t(i);
      const double u = sl.u0 + sl.h * i, v = sl.v0 + sl.h * j, r = std::hypot(u, v);
      // Inside flags are the exact point-in-torus answers (away from the
      // facets' sag).
      if (std::abs(r - 1) < 0.38) CHECK(sl.inside[c] == 1);
      if (std::abs(r - 1) > 0.42) CHECK(sl.inside[c] == 0);
      if (!sl.inside[c]) continue;
      ++counted;
      if (sl.mu[c] == float(sl.mu_max)) r_max = r;
      if (sl.mu[c] == float(sl.mu_min)) r_min = r;
      CHECK(sl.mu[c] >= sl.mu_min);
      CHECK(sl.mu[c] <= sl.mu_max);
    }
  CHECK(counted == sl.inside_cells);
  CHECK(std::abs(r_max - 1) < 2 * sl.h);                  // the core circle
  CHECK(std::abs(std::abs(r_min - 1) - 0.4) < 2 * sl.h);  // next to the boundary
  // mu = lfs + K d with lfs = r = 0.4 here: 0.4 .. 0.6.
  CHECK(sl.mu_min == doctest::Approx(0.4).epsilon(0.06));
  CHECK(sl.mu_max == doctest::Approx(0.6).epsilon(0.03));
  CHECK(vtm::slice_colour(sl, sl.mu_max) == vtm::colour_map(1));
  CHECK(vtm::slice_colour(sl, sl.mu_min) == vtm::colour_map(0));
}

TEST_CASE("vtm sizing: SVG with one coloured cell per inside cell, a closed trace, deterministic") {
  const std::string dir = vtm_test::temp_dir("sizing");
  const std::string torus = write_torus(dir);
  auto r = run_vtm("sizing " + torus + " -k 0.5 --slice z=0 -o " + dir + "/a.svg --json");
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  const double h = json_number(r.out, "cell");
  const double inside_cells = json_number(r.out, "inside_cells");
  const SvgInfo s = svg_info(dir, dir + "/a.svg");
  CHECK(s.cells == int(inside_cells));
  // The cells cover the torus's cross-section: the annulus 0.6 < r < 1.4
  // (area 1.6 pi), less the facets' sag.
  const double area = s.cells * h * h;
  CHECK(area == doctest::Approx(1.6 * M_PI).epsilon(0.03));
  CHECK(s.fills > 10);  // graded
  CHECK(s.polylines == 2);
  CHECK(s.closed == 2);
  CHECK(s.fewest > 96);
  CHECK(s.legend == 1);
  // Same input, same bytes.
  r = run_vtm("sizing " + torus + " -k 0.5 --slice z=0 -o " + dir + "/b.svg");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("grid") != std::string::npos);
  CHECK(r.out.find("mu inside") != std::string::npos);
  CHECK(vtm_test::read_file(dir + "/a.svg") == vtm_test::read_file(dir + "/b.svg"));
  // K = 0: a uniform field, every inside cell the same colour.
  r = run_vtm("sizing " + torus + " -k 0 --slice z=0 -o " + dir + "/k0.svg --json");
  REQUIRE(r.exit_code == 0);
  CHECK(json_number(r.out, "mu_min") == json_number(r.out, "mu_max"));
  const SvgInfo k0 = svg_info(dir, dir + "/k0.svg");
  CHECK(k0.cells == s.cells);
  CHECK(k0.fills == 1);
  // A fixed colour scale wider than the field: fewer distinct colours.
  r = run_vtm("sizing " + torus + " -k 0.5 --range 0.4:1.2 --slice z=0 -o " + dir + "/range.svg");
  REQUIRE(r.exit_code == 0);
  const SvgInfo ranged = svg_info(dir, dir + "/range.svg");
  CHECK(ranged.cells == s.cells);
  CHECK(ranged.fills < s.fills);
  CHECK(vtm_test::read_file(dir + "/range.svg") != vtm_test::read_file(dir + "/a.svg"));
  // Another axis.
  r = run_vtm("sizing " + torus + " --slice x=1.0 -o " + dir + "/x.svg");
  CHECK(r.exit_code == 0);
  CHECK(svg_info(dir, dir + "/x.svg").polylines == 1);  // the tube's circle around (1, 0)
}

TEST_CASE("vtm sizing: PNG output is valid, decodes with zlib, shows the field") {
  const std::string dir = vtm_test::temp_dir("sizingpng");
  const std::string torus = write_torus(dir);
  auto r = run_vtm("sizing " + torus + " -k 0.5 --slice z=0 -o " + dir + "/a.PNG --json");
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  int w = 0, h = 0;
  const std::string pixels = png_pixels(dir, dir + "/a.PNG", w, h);
  REQUIRE(w > 100);
  REQUIRE(h > 100);
  REQUIRE(pixels.size() == size_t(3 * w * h));
  // The picture holds the colours of mu_min and mu_max and plenty between.
  std::set<uint32_t> colours;
  for (size_t i = 0; i < pixels.size(); i += 3)
    colours.insert(uint32_t(uint8_t(pixels[i])) << 16 | uint32_t(uint8_t(pixels[i + 1])) << 8 |
                   uint8_t(pixels[i + 2]));
  auto has = [&](vtm::Rgb c) {
    return colours.count(uint32_t(c.r) << 16 | uint32_t(c.g) << 8 | c.b) > 0;
  };
  CHECK(has(vtm::colour_map(0)));
  CHECK(has(vtm::colour_map(1)));
  CHECK(has({0, 0, 0}));  // the trace
  CHECK(colours.size() > 20);
  // Deterministic.
  r = run_vtm("sizing " + torus + " -k 0.5 --slice z=0 -o " + dir + "/b.png");
  REQUIRE(r.exit_code == 0);
  CHECK(vtm_test::read_file(dir + "/a.PNG") == vtm_test::read_file(dir + "/b.png"));
}

TEST_CASE("vtm sizing: exit codes") {
  const std::string dir = vtm_test::temp_dir("sizingerr");
  const std::string torus = write_torus(dir);
  const std::string out = " -o " + dir + "/o.svg";
  CHECK(run_vtm("sizing").exit_code == 64);
  CHECK(run_vtm("sizing " + torus + out).exit_code == 64);                   // no --slice
  CHECK(run_vtm("sizing " + torus + " --slice z=0").exit_code == 64);        // no -o
  CHECK(run_vtm("sizing " + torus + " --slice w=0" + out).exit_code == 64);  // bad axis
  CHECK(run_vtm("sizing " + torus + " --slice z" + out).exit_code == 64);
  CHECK(run_vtm("sizing " + torus + " --slice z=abc" + out).exit_code == 64);
  auto r = run_vtm("sizing " + torus + " --slice z=0.9" + out);  // outside the box
  CHECK(r.exit_code == 64);
  CHECK(r.out.find("bounding box") != std::string::npos);
  CHECK(run_vtm("sizing " + torus + " --slice x=-2" + out).exit_code == 64);
  CHECK(run_vtm("sizing " + torus + " --slice z=0 -o " + dir + "/o.jpg").exit_code == 64);
  CHECK(run_vtm("sizing " + torus + " -k -1 --slice z=0" + out).exit_code == 64);
  CHECK(run_vtm("sizing " + torus + " -n 2 --slice z=0" + out).exit_code == 64);
  CHECK(run_vtm("sizing " + torus + " --range 1:0 --slice z=0" + out).exit_code == 64);
  CHECK(run_vtm("sizing " + torus + " --range 0.4 --slice z=0" + out).exit_code == 64);
  CHECK(run_vtm("sizing " + torus + " --range a:b --slice z=0" + out).exit_code == 64);
  CHECK(run_vtm("sizing " + torus + " --frobnicate --slice z=0" + out).exit_code == 64);
  // Bad surface data: 65, naming the file.
  vtm_test::write_file(dir + "/bad.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 one\n3 0 1 2\n");
  r = run_vtm("sizing " + dir + "/bad.off --slice z=0" + out);
  CHECK(r.exit_code == 65);
  CHECK(r.out.find("bad.off") != std::string::npos);
  // An open surface (one triangle missing from a tetrahedron).
  vtm_test::write_file(dir + "/open.off",
                       "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n");
  CHECK(run_vtm("sizing " + dir + "/open.off --slice z=0.1" + out).exit_code == 65);
  CHECK(run_vtm("sizing " + dir + "/missing.off --slice z=0" + out).exit_code == 66);
  // Unwritable output: 73, and no file left behind.
  r = run_vtm("sizing " + torus + " --slice z=0 -o " + dir + "/no/such/dir/o.svg");
  CHECK(r.exit_code == 73);
  r = run_vtm("sizing " + torus + " --slice z=0 -o " + dir + "/no/such/dir/o.png");
  CHECK(r.exit_code == 73);
  int code = -1;
  CHECK(shell("ls " + dir, &code).find("tmp") == std::string::npos);
  CHECK(run_vtm("sizing --help").exit_code == 0);
}
