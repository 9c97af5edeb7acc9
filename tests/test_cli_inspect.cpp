// `vtm inspect`: counts, topology, volume, features, lfs and repairs of
// surfaces written here (cube, torus, sphere with a void), as text and as
// JSON; the exit codes of bad input, missing files and bad options; and,
// when the Debian libcgal-demo models are at hand, fandisk, joint and
// bunny00 against counts computed here from the files themselves.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <sys/stat.h>

#include "cli_run.h"

using vtm_test::run_vtm;

namespace {

const double kPi = 3.14159265358979323846;

// ---- surfaces written by the tests -------------------------------------

// Polygons (0-based vertex indices), counterclockwise seen from outside.
struct Poly {
  std::vector<double> p;            // 3 per vertex
  std::vector<std::vector<int>> f;  // one polygon each
  int add(double x, double y, double z) {
    p.insert(p.end(), {x, y, z});
    return int(p.size() / 3 - 1);
  }
};

// The triangles of the polygons, fan-triangulated as the readers do.
std::vector<int> fan_triangles(const Poly& m) {
  std::vector<int> t;
  for (const auto& f : m.f)
    for (size_t k = 1; k + 1 < f.size(); ++k) t.insert(t.end(), {f[0], f[k], f[k + 1]});
  return t;
}

// Splits every polygon into a fan of triangles.
Poly triangulated(const Poly& m) {
  Poly out;
  out.p = m.p;
  const std::vector<int> t = fan_triangles(m);
  for (size_t i = 0; i < t.size(); i += 3) out.f.push_back({t[i], t[i + 1], t[i + 2]});
  return out;
}

std::string off_text(const Poly& m) {
  std::ostringstream s;
  s.precision(17);
  s << "OFF\n" << m.p.size() / 3 << " " << m.f.size() << " 0\n";
  for (size_t i = 0; i < m.p.size(); i += 3)
    s << m.p[i] << " " << m.p[i + 1] << " " << m.p[i + 2] << "\n";
  for (const auto& f : m.f) {
    s << f.size();
    for (int v : f) s << " " << v;
    s << "\n";
  }
  return s.str();
}

std::string obj_text(const Poly& m) {
  std::ostringstream s;
  s.precision(17);
  s << "# written by test_cli_inspect\n";
  for (size_t i = 0; i < m.p.size(); i += 3)
    s << "v " << m.p[i] << " " << m.p[i + 1] << " " << m.p[i + 2] << "\n";
  for (const auto& f : m.f) {
    s << "f";
    for (int v : f) s << " " << v + 1;
    s << "\n";
  }
  return s.str();
}

// The box [lo, hi]^3, two triangles per face, outward.
Poly cube(double lo, double hi) {
  Poly m;
  for (int i = 0; i < 8; ++i) m.add(i & 1 ? hi : lo, i & 2 ? hi : lo, i & 4 ? hi : lo);
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.f.push_back({q[0], q[1], q[2]});
    m.f.push_back({q[0], q[2], q[3]});
  }
  return m;
}

// A torus around z: major radius R, minor r, nu x nv quads, outward.
Poly torus(double R, double r, int nu, int nv) {
  Poly m;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * kPi * i / nu, v = 2 * kPi * j / nv;
      m.add((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u),
            r * std::sin(v));
    }
  auto id = [&](int i, int j) { return (i % nu) * nv + (j % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j)
      m.f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return m;
}

// A latitude-longitude sphere of radius rad centred at c: triangle fans at
// the poles, quads between, outward (inward when `inward`), added to m.
void add_sphere(Poly& m, double rad, double cz, int nu, int nv, bool inward) {
  const int north = m.add(0, 0, cz + rad);
  std::vector<int> ring((nv - 1) * nu);
  for (int j = 1; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double th = kPi * j / nv, ph = 2 * kPi * i / nu;
      ring[(j - 1) * nu + i] = m.add(rad * std::sin(th) * std::cos(ph),
                                     rad * std::sin(th) * std::sin(ph), cz + rad * std::cos(th));
    }
  const int south = m.add(0, 0, cz - rad);
  auto at = [&](int j, int i) { return ring[(j - 1) * nu + (i % nu)]; };
  std::vector<std::vector<int>> f;
  for (int i = 0; i < nu; ++i) f.push_back({north, at(1, i), at(1, i + 1)});
  for (int j = 1; j + 1 < nv; ++j)
    for (int i = 0; i < nu; ++i)
      f.push_back({at(j, i), at(j + 1, i), at(j + 1, i + 1), at(j, i + 1)});
  for (int i = 0; i < nu; ++i) f.push_back({south, at(nv - 1, i + 1), at(nv - 1, i)});
  for (auto& g : f) {
    if (inward) std::reverse(g.begin(), g.end());
    m.f.push_back(g);
  }
}

// The signed volume enclosed by triangles (divergence theorem).
double signed_volume(const std::vector<double>& p, const std::vector<int>& t) {
  double v = 0;
  for (size_t i = 0; i < t.size(); i += 3) {
    const double* a = &p[3 * size_t(t[i])];
    const double* b = &p[3 * size_t(t[i + 1])];
    const double* c = &p[3 * size_t(t[i + 2])];
    v += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return v / 6;
}

// The number of distinct undirected edges of triangles.
size_t count_edges(const std::vector<int>& t) {
  std::set<std::pair<int, int>> e;
  for (size_t i = 0; i < t.size(); i += 3)
    for (int k = 0; k < 3; ++k) {
      const int a = t[i + k], b = t[i + (k + 1) % 3];
      e.insert({std::min(a, b), std::max(a, b)});
    }
  return e.size();
}

// ---- reading the output -------------------------------------------------

// The value of the text line `label   value` (label at column 0, padded with
// spaces); fails the test and returns "" when there is no such line.
std::string text_value(const std::string& out, const std::string& label) {
  std::istringstream in(out);
  std::string l;
  while (std::getline(in, l)) {
    if (l.compare(0, label.size(), label) != 0 || l.size() <= label.size() ||
        l[label.size()] != ' ')
      continue;
    const size_t v = l.find_first_not_of(' ', label.size());
    if (v == std::string::npos) continue;
    return l.substr(v);
  }
  FAIL_CHECK("no line '" << label << "' in:\n" << out);
  return "";
}

double text_number(const std::string& out, const std::string& label) {
  const std::string v = text_value(out, label);
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  CHECK_MESSAGE(end != v.c_str(), "'" << label << "' is not a number: " << v);
  return x;
}

// A small strict JSON parser: enough to check that the output is one valid
// JSON object and to read its members.
struct Json {
  enum Type { Null, Bool, Number, String, Array, Object } type = Null;
  bool boolean = false;
  double number = 0;
  std::string string;
  std::vector<Json> items;
  std::vector<std::pair<std::string, Json>> members;

  const Json* get(const std::string& key) const {
    for (const auto& m : members)
      if (m.first == key) return &m.second;
    return nullptr;
  }
};

class JsonParser {
 public:
  explicit JsonParser(const std::string& s) : s_(s) {}

  Json parse_document() {
    Json v = value();
    skip();
    if (i_ != s_.size()) fail("trailing characters");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("JSON: " + what + " at offset " + std::to_string(i_));
  }
  void skip() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\t' || s_[i_] == '\r'))
      ++i_;
  }
  bool eat(char c) {
    skip();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!eat(c)) fail(std::string("expected '") + c + "'");
  }
  bool word(const char* w) {
    const size_t n = std::char_traits<char>::length(w);
    if (s_.compare(i_, n, w) != 0) return false;
    i_ += n;
    return true;
  }
  std::string str() {
    expect('"');
    std::string out;
    while (true) {
      if (i_ >= s_.size()) fail("unterminated string");
      const unsigned char c = static_cast<unsigned char>(s_[i_++]);
      if (c == '"') return out;
      if (c < 0x20) fail("raw control character in a string");
      if (c != '\\') {
        out += char(c);
        continue;
      }
      if (i_ >= s_.size()) fail("unterminated escape");
      const char e = s_[i_++];
      switch (e) {
        case '"':
          out += '"';
          break;
        case '\\':
          out += '\\';
          break;
        case '/':
          out += '/';
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          if (i_ + 4 > s_.size()) fail("short \\u escape");
          const std::string hex = s_.substr(i_, 4);
          if (hex.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos)
            fail("bad \\u escape");
          const long code = std::strtol(hex.c_str(), nullptr, 16);
          out += code < 0x80 ? char(code) : '?';
          i_ += 4;
          break;
        }
        default:
          fail("bad escape");
      }
    }
  }
  double num() {
    const size_t start = i_;
    auto digits = [&]() {
      const size_t d = i_;
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
      if (i_ == d) fail("expected a digit");
    };
    if (i_ < s_.size() && s_[i_] == '-') ++i_;
    if (i_ < s_.size() && s_[i_] == '0') {
      ++i_;
    } else {
      digits();
    }
    if (i_ < s_.size() && s_[i_] == '.') {
      ++i_;
      digits();
    }
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      ++i_;
      if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      digits();
    }
    return std::strtod(s_.substr(start, i_ - start).c_str(), nullptr);
  }
  Json value() {
    skip();
    Json v;
    if (i_ >= s_.size()) fail("unexpected end");
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      v.type = Json::Object;
      if (eat('}')) return v;
      do {
        skip();
        std::string k = str();
        for (const auto& m : v.members)
          if (m.first == k) fail("duplicate key " + k);
        expect(':');
        v.members.emplace_back(k, value());
      } while (eat(','));
      expect('}');
    } else if (c == '[') {
      ++i_;
      v.type = Json::Array;
      if (eat(']')) return v;
      do v.items.push_back(value());
      while (eat(','));
      expect(']');
    } else if (c == '"') {
      v.type = Json::String;
      v.string = str();
    } else if (word("true")) {
      v.type = Json::Bool;
      v.boolean = true;
    } else if (word("false")) {
      v.type = Json::Bool;
    } else if (word("null")) {
      v.type = Json::Null;
    } else {
      v.type = Json::Number;
      v.number = num();
    }
    return v;
  }

  const std::string& s_;
  size_t i_ = 0;
};

// Parses the whole output of `vtm inspect --json`; fails the test when it is
// not one JSON object.
Json parse_json_object(const std::string& out) {
  Json j;
  try {
    j = JsonParser(out).parse_document();
  } catch (const std::exception& e) {
    FAIL_CHECK(e.what() << " in:\n" << out);
  }
  CHECK_MESSAGE(j.type == Json::Object, "not a JSON object:\n" << out);
  return j;
}

// The number at key; fails the test when it is missing or not a number.
double jnum(const Json& j, const std::string& key) {
  const Json* v = j.get(key);
  CHECK_MESSAGE(v != nullptr, "missing key " << key);
  if (!v) return NAN;
  CHECK_MESSAGE(v->type == Json::Number, "key " << key << " is not a number");
  return v->number;
}

// The keys every --json output must have.
void check_keys(const Json& j) {
  for (const char* k :
       {"vertices", "faces", "edges", "shells", "components", "voids", "euler_characteristic",
        "volume", "crease_edges", "corners", "lfs_min", "lfs_median", "lfs_max"})
    jnum(j, k);
  for (const char* k : {"bbox_min", "bbox_max", "repairs"}) {
    const Json* v = j.get(k);
    REQUIRE_MESSAGE(v != nullptr, "missing key " << k);
    CHECK(v->type == Json::Array);
  }
  const Json* box = j.get("bbox_min");
  CHECK(box->items.size() == 3);
  for (const Json& r : j.get("repairs")->items) CHECK(r.type == Json::String);
  const Json* sec = j.get("seconds");
  REQUIRE_MESSAGE(sec != nullptr, "missing key seconds");
  REQUIRE(sec->type == Json::Object);
  for (const char* k : {"read", "check", "features", "lfs"}) CHECK(jnum(*sec, k) >= 0);
}

std::vector<std::string> repairs_of(const Json& j) {
  std::vector<std::string> r;
  if (const Json* v = j.get("repairs"))
    for (const Json& s : v->items) r.push_back(s.string);
  return r;
}

bool has_prefix_in(const std::vector<std::string>& v, const std::string& prefix) {
  for (const std::string& s : v)
    if (s.rfind(prefix, 0) == 0) return true;
  return false;
}

// The output without the lines that depend on the clock.
std::string without_times(const std::string& out) {
  std::istringstream in(out);
  std::string l, kept;
  while (std::getline(in, l))
    if (l.rfind("time ", 0) != 0) kept += l + "\n";
  return kept;
}

std::string quoted(const std::string& path) { return "'" + path + "'"; }

bool file_exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

}  // namespace

TEST_CASE("inspect a cube: counts, Euler characteristic, volume, box, 12 creases and 8 corners") {
  const std::string dir = vtm_test::temp_dir("inspect");
  const std::string path = dir + "/cube.off";
  vtm_test::write_file(path, off_text(cube(-1, 1)));

  const auto text = run_vtm("inspect " + quoted(path));
  REQUIRE_MESSAGE(text.exit_code == 0, text.out);
  CHECK(text_value(text.out, "file") == path);
  CHECK(text_number(text.out, "vertices") == 8);
  CHECK(text_number(text.out, "faces") == 12);
  CHECK(text_number(text.out, "edges") == 18);
  CHECK(text_number(text.out, "shells") == 1);
  CHECK(text_number(text.out, "components") == 1);
  CHECK(text_number(text.out, "voids") == 0);
  CHECK(text_number(text.out, "Euler characteristic") == 2);
  CHECK(text_value(text.out, "  shell 0").find("genus 0") != std::string::npos);
  CHECK(text_number(text.out, "volume") == 8);
  CHECK(text_value(text.out, "bounding box min") == "-1 -1 -1");
  CHECK(text_value(text.out, "bounding box max") == "1 1 1");
  CHECK(text_number(text.out, "bounding box diagonal") ==
        doctest::Approx(2 * std::sqrt(3.0)).epsilon(1e-8));
  CHECK(text_number(text.out, "crease edges") == 12);
  CHECK(text_number(text.out, "crease polylines") == 12);
  CHECK(text_number(text.out, "corners") == 8);
  CHECK(text_value(text.out, "repairs") == "none");
  const double lmin = text_number(text.out, "lfs min"), lmed = text_number(text.out, "lfs median"),
               lmax = text_number(text.out, "lfs max");
  CHECK(lmin > 0);
  CHECK(lmin <= lmed);
  CHECK(lmed <= lmax);
  CHECK(lmax <= 2 * std::sqrt(3.0));
  for (const char* t : {"time read", "time check", "time features", "time lfs"})
    CHECK(text_value(text.out, t).find(" s") != std::string::npos);

  const auto js = run_vtm("inspect --json " + quoted(path));
  REQUIRE_MESSAGE(js.exit_code == 0, js.out);
  const Json j = parse_json_object(js.out);
  check_keys(j);
  CHECK(jnum(j, "vertices") == 8);
  CHECK(jnum(j, "faces") == 12);
  CHECK(jnum(j, "edges") == 18);
  CHECK(jnum(j, "shells") == 1);
  CHECK(jnum(j, "components") == 1);
  CHECK(jnum(j, "voids") == 0);
  CHECK(jnum(j, "euler_characteristic") == 2);
  CHECK(jnum(j, "volume") == 8);
  CHECK(jnum(j, "crease_edges") == 12);
  CHECK(jnum(j, "crease_polylines") == 12);
  CHECK(jnum(j, "corners") == 8);
  CHECK(repairs_of(j).empty());
  for (int k = 0; k < 3; ++k) {
    CHECK(j.get("bbox_min")->items[size_t(k)].number == -1);
    CHECK(j.get("bbox_max")->items[size_t(k)].number == 1);
  }
  // The JSON and the text tell the same lfs (%.17g against %.9g).
  CHECK(jnum(j, "lfs_min") == doctest::Approx(lmin).epsilon(1e-8));
  CHECK(jnum(j, "lfs_median") == doctest::Approx(lmed).epsilon(1e-8));
  CHECK(jnum(j, "lfs_max") == doctest::Approx(lmax).epsilon(1e-8));

  // Deterministic: the same output again, up to the clock.
  const auto again = run_vtm("inspect " + quoted(path));
  CHECK(without_times(again.out) == without_times(text.out));
}

TEST_CASE("inspect: --feature-angle and --no-features") {
  const std::string dir = vtm_test::temp_dir("inspect");
  const std::string path = dir + "/cube.obj";
  vtm_test::write_file(path, obj_text(cube(0, 3)));
  // The faces of the cube meet at 90 degrees between normals.
  const auto below = run_vtm("inspect --json --feature-angle 89 " + quoted(path));
  REQUIRE_MESSAGE(below.exit_code == 0, below.out);
  const Json jb = parse_json_object(below.out);
  CHECK(jnum(jb, "crease_edges") == 12);
  CHECK(jnum(jb, "corners") == 8);
  CHECK(jnum(jb, "volume") == 27);
  for (const char* opt : {"--feature-angle 91", "--feature-angle 0", "--no-features"}) {
    CAPTURE(opt);
    const auto r = run_vtm(std::string("inspect --json ") + opt + " " + quoted(path));
    REQUIRE_MESSAGE(r.exit_code == 0, r.out);
    const Json j = parse_json_object(r.out);
    CHECK(jnum(j, "crease_edges") == 0);
    CHECK(jnum(j, "crease_polylines") == 0);
    CHECK(jnum(j, "corners") == 0);
    CHECK(jnum(j, "vertices") == 8);
  }
  const auto off = run_vtm("inspect --no-features " + quoted(path));
  REQUIRE(off.exit_code == 0);
  CHECK(text_value(off.out, "feature angle") == "off");
  CHECK(text_number(off.out, "crease edges") == 0);
}

TEST_CASE(
    "inspect a torus: Euler characteristic 0, genus 1, no creases, lfs about the tube radius") {
  const std::string dir = vtm_test::temp_dir("inspect");
  const std::string path = dir + "/torus.off";
  const double R = 2, r = 0.5;
  const Poly t = triangulated(torus(R, r, 64, 32));
  vtm_test::write_file(path, off_text(t));
  const std::vector<int> tri = fan_triangles(t);

  const auto text = run_vtm("inspect " + quoted(path));
  REQUIRE_MESSAGE(text.exit_code == 0, text.out);
  CHECK(text_number(text.out, "vertices") == 64 * 32);
  CHECK(text_number(text.out, "faces") == 2 * 64 * 32);
  CHECK(text_number(text.out, "edges") == 3 * 64 * 32);
  CHECK(text_number(text.out, "Euler characteristic") == 0);
  CHECK(text_value(text.out, "  shell 0").find("genus 1") != std::string::npos);
  CHECK(text_number(text.out, "crease edges") == 0);
  CHECK(text_number(text.out, "corners") == 0);

  const auto js = run_vtm("inspect --json " + quoted(path));
  REQUIRE_MESSAGE(js.exit_code == 0, js.out);
  const Json j = parse_json_object(js.out);
  check_keys(j);
  CHECK(jnum(j, "components") == 1);
  CHECK(jnum(j, "euler_characteristic") == 0);
  CHECK(jnum(j, "volume") == doctest::Approx(signed_volume(t.p, tri)).epsilon(1e-12));
  const Json* hi = j.get("bbox_max");
  REQUIRE(hi != nullptr);
  double zmax = -INFINITY;
  for (size_t v = 0; v < t.p.size(); v += 3) zmax = std::max(zmax, t.p[v + 2]);
  CHECK(hi->items[2].number == zmax);
  const Json* shells = j.get("shell");
  REQUIRE(shells != nullptr);
  REQUIRE(shells->items.size() == 1);
  CHECK(jnum(shells->items[0], "genus") == 1);
  // The medial axis of a solid torus (R > 2r) is its core circle: lfs = r
  // all over the surface, up to the faceting.
  CHECK(jnum(j, "lfs_median") == doctest::Approx(r).epsilon(0.05));
  CHECK(jnum(j, "lfs_min") > 0.5 * r);
  CHECK(jnum(j, "lfs_max") < 1.5 * r);
}

TEST_CASE("inspect a sphere with a spherical void (OBJ, inner shell wrongly oriented)") {
  const std::string dir = vtm_test::temp_dir("inspect");
  const std::string path = dir + "/shell.obj";
  Poly m;
  add_sphere(m, 2, 0, 48, 24, false);
  add_sphere(m, 1, 0, 48, 24, false);  // outward like the outer one: must be reoriented
  vtm_test::write_file(path, obj_text(m));
  const std::vector<int> tri = fan_triangles(m);
  const size_t nv = m.p.size() / 3, nt = tri.size() / 3;
  // The volume between the two polyhedra, computed here.
  Poly outer, inner;
  add_sphere(outer, 2, 0, 48, 24, false);
  add_sphere(inner, 1, 0, 48, 24, false);
  const double want =
      signed_volume(outer.p, fan_triangles(outer)) - signed_volume(inner.p, fan_triangles(inner));

  const auto js = run_vtm("inspect --json " + quoted(path));
  REQUIRE_MESSAGE(js.exit_code == 0, js.out);
  const Json j = parse_json_object(js.out);
  check_keys(j);
  CHECK(jnum(j, "vertices") == double(nv));
  CHECK(jnum(j, "faces") == double(nt));
  CHECK(jnum(j, "edges") == double(count_edges(tri)));
  CHECK(jnum(j, "shells") == 2);
  CHECK(jnum(j, "components") == 1);
  CHECK(jnum(j, "voids") == 1);
  CHECK(jnum(j, "euler_characteristic") == 4);
  CHECK(jnum(j, "volume") == doctest::Approx(want).epsilon(1e-12));
  CHECK(want == doctest::Approx(4.0 / 3.0 * kPi * 7).epsilon(0.03));
  CHECK(jnum(j, "crease_edges") == 0);
  CHECK(jnum(j, "corners") == 0);
  const std::vector<std::string> rep = repairs_of(j);
  CHECK_MESSAGE(has_prefix_in(rep, "reoriented shell 1"), js.out);
  const Json* shells = j.get("shell");
  REQUIRE(shells != nullptr);
  REQUIRE(shells->items.size() == 2);
  CHECK(shells->items[1].get("void")->boolean);
  CHECK(jnum(shells->items[1], "volume") < 0);
  // Between the spheres of radii 1 and 2 the medial axis is the sphere of
  // radius 1.5: lfs = 0.5 on both shells.
  CHECK(jnum(j, "lfs_median") == doctest::Approx(0.5).epsilon(0.05));

  const auto text = run_vtm("inspect " + quoted(path));
  REQUIRE_MESSAGE(text.exit_code == 0, text.out);
  CHECK(text_number(text.out, "voids") == 1);
  CHECK(text_value(text.out, "  shell 1").find("void") != std::string::npos);
  CHECK(text_value(text.out, "repairs").rfind("reoriented shell 1", 0) == 0);
}

TEST_CASE("inspect two disjoint spheres: two components; lfs min, median and max apart") {
  const std::string dir = vtm_test::temp_dir("inspect");
  const std::string path = dir + "/two.off";
  // A coarse small sphere (radius 1, 266 vertices) and a fine large one
  // (radius 3, 1106 vertices) far apart: lfs is the radius on each, so the
  // minimum comes from the small one and the median from the large one.
  Poly m;
  add_sphere(m, 1, 0, 24, 12, false);
  add_sphere(m, 3, 20, 48, 24, false);
  vtm_test::write_file(path, off_text(triangulated(m)));
  const auto js = run_vtm("inspect --json " + quoted(path));
  REQUIRE_MESSAGE(js.exit_code == 0, js.out);
  const Json j = parse_json_object(js.out);
  check_keys(j);
  CHECK(jnum(j, "vertices") == 266 + 1106);
  CHECK(jnum(j, "shells") == 2);
  CHECK(jnum(j, "components") == 2);
  CHECK(jnum(j, "voids") == 0);
  CHECK(jnum(j, "euler_characteristic") == 4);
  CHECK(jnum(j, "volume") == doctest::Approx(signed_volume(m.p, fan_triangles(m))).epsilon(1e-12));
  CHECK(jnum(j, "lfs_min") == doctest::Approx(1).epsilon(0.1));
  CHECK(jnum(j, "lfs_median") == doctest::Approx(3).epsilon(0.05));
  CHECK(jnum(j, "lfs_max") == doctest::Approx(3).epsilon(0.1));
}

TEST_CASE("inspect reports welded and dropped vertices; the box ignores dropped ones") {
  const std::string dir = vtm_test::temp_dir("inspect");
  Poly m = cube(0, 1);
  const int twin = m.add(0, 0, 0);  // a copy of vertex 0
  m.add(5, 5, 5);                   // used by no face
  bool used = false;
  for (auto& f : m.f)
    for (int& v : f)
      if (v == 0 && !used) {
        v = twin;
        used = true;
      }
  REQUIRE(used);
  // Also, a file name that needs escaping in JSON.
  const std::string path = dir + "/cube \"twin\" \\ tab\t.off";
  vtm_test::write_file(path, off_text(m));
  const auto js = run_vtm("inspect --json " + quoted(path));
  REQUIRE_MESSAGE(js.exit_code == 0, js.out);
  const Json j = parse_json_object(js.out);
  check_keys(j);
  REQUIRE(j.get("file") != nullptr);
  CHECK(j.get("file")->string == path);
  CHECK(jnum(j, "vertices") == 8);
  CHECK(jnum(j, "euler_characteristic") == 2);
  CHECK(jnum(j, "volume") == 1);
  for (int k = 0; k < 3; ++k) CHECK(j.get("bbox_max")->items[size_t(k)].number == 1);
  const std::vector<std::string> rep = repairs_of(j);
  CHECK_MESSAGE(has_prefix_in(rep, "welded 1 duplicate"), js.out);
  CHECK_MESSAGE(has_prefix_in(rep, "dropped 1 unreferenced"), js.out);

  // An inside-out cube is reoriented, its volume reported positive.
  Poly inv = cube(0, 2);
  for (auto& f : inv.f) std::reverse(f.begin(), f.end());
  const std::string ipath = dir + "/inverted.off";
  vtm_test::write_file(ipath, off_text(inv));
  const auto ij = run_vtm("inspect --json " + quoted(ipath));
  REQUIRE_MESSAGE(ij.exit_code == 0, ij.out);
  const Json jj = parse_json_object(ij.out);
  CHECK(jnum(jj, "volume") == 8);
  CHECK_MESSAGE(has_prefix_in(repairs_of(jj), "reoriented shell 0"), ij.out);
}

TEST_CASE("inspect --repair: a cube with a face missing, and a box through its floor") {
  // The cube [-1, 1]^3 without its face z = 1 (two triangles), and a box
  // [-0.5, 0.5]^2 x [-1.5, -0.5] through its floor: refused by the
  // validation, seen by the repair as the union, its top closed over.
  Poly m = cube(-1, 1);
  m.f.erase(m.f.begin() + 2, m.f.begin() + 4);
  const Poly box = cube(-0.5, 0.5);
  const int first = int(m.p.size() / 3);
  for (size_t i = 0; i < box.p.size(); i += 3) m.add(box.p[i], box.p[i + 1], box.p[i + 2] - 1);
  for (const auto& f : box.f) m.f.push_back({f[0] + first, f[1] + first, f[2] + first});
  const std::string dir = vtm_test::temp_dir("inspect_repair");
  const std::string path = dir + "/open.off";
  vtm_test::write_file(path, off_text(m));
  CHECK(run_vtm("inspect " + quoted(path)).exit_code == 65);

  const auto text = run_vtm("inspect --repair " + quoted(path));
  REQUIRE_MESSAGE(text.exit_code == 0, text.out);
  CHECK(text_number(text.out, "triangles") == 22);
  CHECK(text_number(text.out, "pieces") == 2);
  // Inside the other: the box's top, the cube's floor (its two triangles'
  // centroids are over the box) and the box's sides' upper halves.
  CHECK(text_number(text.out, "dropped, inside") >= 4);
  CHECK(text_number(text.out, "open loops") >= 1);
  CHECK(text_number(text.out, "winding volume") == doctest::Approx(8.5).epsilon(0.05));

  const auto js = run_vtm("inspect --repair --json " + quoted(path));
  REQUIRE_MESSAGE(js.exit_code == 0, js.out);
  const Json j = parse_json_object(js.out);
  CHECK(jnum(j, "triangles") == 22);
  CHECK(jnum(j, "kept") + jnum(j, "kept_reversed") + jnum(j, "buried") + jnum(j, "outside") == 22);
  CHECK(jnum(j, "buried") == text_number(text.out, "dropped, inside"));
  CHECK(jnum(j, "area_kept_percent") < 100);
  CHECK(jnum(j, "volume") ==
        doctest::Approx(text_number(text.out, "winding volume")).epsilon(1e-5));
}

TEST_CASE("inspect: bad input 65 with file and line, missing file 66, bad options 64") {
  const std::string dir = vtm_test::temp_dir("inspect");
  // A non-numeric coordinate on line 5.
  const std::string bad = dir + "/bad.off";
  vtm_test::write_file(
      bad, "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 zero\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  auto r = run_vtm("inspect " + quoted(bad));
  CHECK(r.exit_code == 65);
  CHECK_MESSAGE(r.out.find("vtm: " + bad + ":5:") != std::string::npos, r.out);
  // Truncated: fewer vertices than the header says.
  const std::string cut = dir + "/cut.off";
  vtm_test::write_file(cut, "OFF\n4 4 0\n0 0 0\n1 0 0\n");
  r = run_vtm("inspect --json " + quoted(cut));
  CHECK(r.exit_code == 65);
  CHECK_MESSAGE(r.out.find(cut + ":") != std::string::npos, r.out);
  CHECK(r.out.find('{') == std::string::npos);  // no partial JSON
  // Valid syntax, invalid surface: an open tetrahedron (one face missing).
  const std::string open = dir + "/open.off";
  vtm_test::write_file(open, "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n");
  r = run_vtm("inspect " + quoted(open));
  CHECK(r.exit_code == 65);
  CHECK_MESSAGE(r.out.find("vtm: " + open + ": open boundary") != std::string::npos, r.out);
  CHECK(r.out.find("Euler characteristic") == std::string::npos);  // no partial report
  // Two cubes crossing each other: refused, accepted with the option.
  Poly two = cube(0, 2);
  const Poly c2 = cube(1, 3);
  const int base = int(two.p.size() / 3);
  two.p.insert(two.p.end(), c2.p.begin(), c2.p.end());
  for (auto f : c2.f) {
    for (int& v : f) v += base;
    two.f.push_back(f);
  }
  const std::string cross = dir + "/cross.off";
  vtm_test::write_file(cross, off_text(two));
  r = run_vtm("inspect " + quoted(cross));
  CHECK(r.exit_code == 65);
  CHECK_MESSAGE(r.out.find("vtm: " + cross + ": ") != std::string::npos, r.out);
  r = run_vtm("inspect --json --allow-self-intersections " + quoted(cross));
  CHECK_MESSAGE(r.exit_code == 0, r.out);
  if (r.exit_code == 0) CHECK(jnum(parse_json_object(r.out), "shells") == 2);

  // Cannot open: 66, naming the file.
  const std::string missing = dir + "/no_such_file.off";
  r = run_vtm("inspect " + quoted(missing));
  CHECK(r.exit_code == 66);
  CHECK(r.out.find(missing) != std::string::npos);
  CHECK(run_vtm("inspect " + quoted(dir + "/")).exit_code != 0);
  const std::string sub = dir + "/a_directory.off";
  REQUIRE(::mkdir(sub.c_str(), 0700) == 0);
  CHECK(run_vtm("inspect " + quoted(sub)).exit_code == 66);

  // Usage: 64.
  const std::string good = dir + "/good.off";
  vtm_test::write_file(good, off_text(cube(0, 1)));
  CHECK(run_vtm("inspect").exit_code == 64);
  CHECK(run_vtm("inspect --json").exit_code == 64);
  CHECK(run_vtm("inspect --frobnicate " + quoted(good)).exit_code == 64);
  CHECK(run_vtm("inspect " + quoted(good) + " " + quoted(good)).exit_code == 64);
  CHECK(run_vtm("inspect --feature-angle " + quoted(good)).exit_code == 64);
  CHECK(run_vtm("inspect " + quoted(good) + " --feature-angle").exit_code == 64);
  CHECK(run_vtm("inspect --feature-angle banana " + quoted(good)).exit_code == 64);
  CHECK(run_vtm("inspect --feature-angle 180 " + quoted(good)).exit_code == 64);
  CHECK(run_vtm("inspect --feature-angle -5 " + quoted(good)).exit_code == 64);
  CHECK(run_vtm("inspect --feature-angle 30 --no-features " + quoted(good)).exit_code == 64);
  CHECK(run_vtm("inspect " + quoted(dir + "/cube.xyz")).exit_code == 64);
  CHECK(run_vtm("inspect " + quoted(good)).exit_code == 0);
}

namespace {

// A Debian libcgal-demo model: /tmp/models/NAME, else extracted from the
// package's data.tarball into dir; "" when neither is there.
std::string find_model(const std::string& name, const std::string& dir) {
  const std::string local = "/tmp/models/" + name;
  if (file_exists(local)) return local;
  const std::string tarball = "/usr/share/doc/libcgal-dev/data.tar.gz";
  if (!file_exists(tarball)) return "";
  const std::string cmd =
      "tar xzf " + tarball + " -C " + quoted(dir) + " data/meshes/" + name + " 2>/dev/null";
  if (std::system(cmd.c_str()) != 0) return "";
  const std::string got = dir + "/data/meshes/" + name;
  return file_exists(got) ? got : "";
}

// A plain OFF file (no comments), read here to know what inspect must say.
struct OffFacts {
  size_t vertices = 0, faces = 0, edges = 0;
  double volume = 0;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
};

OffFacts read_off_facts(const std::string& path) {
  std::ifstream in(path);
  std::string magic;
  size_t nv = 0, nf = 0, ne = 0;
  in >> magic >> nv >> nf >> ne;
  REQUIRE(magic == "OFF");
  std::vector<double> p(3 * nv);
  for (double& x : p) in >> x;
  std::vector<int> t;
  for (size_t f = 0; f < nf; ++f) {
    int n = 0;
    in >> n;
    std::vector<int> poly(size_t(std::max(n, 0)));
    for (int& v : poly) in >> v;
    for (size_t k = 1; k + 1 < poly.size(); ++k) t.insert(t.end(), {poly[0], poly[k], poly[k + 1]});
  }
  REQUIRE(in);
  OffFacts o;
  o.vertices = nv;
  o.faces = t.size() / 3;
  o.edges = count_edges(t);
  o.volume = std::fabs(signed_volume(p, t));
  for (size_t v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k) {
      o.lo[k] = std::min(o.lo[k], p[3 * v + size_t(k)]);
      o.hi[k] = std::max(o.hi[k], p[3 * v + size_t(k)]);
    }
  return o;
}

}  // namespace

TEST_CASE("inspect fandisk, joint and bunny00 from libcgal-demo (skipped when absent)") {
  const std::string dir = vtm_test::temp_dir("inspect_models");
  for (const std::string name : {"fandisk.off", "joint.off", "bunny00.off"}) {
    CAPTURE(name);
    const std::string path = find_model(name, dir);
    if (path.empty()) {
      MESSAGE("skipped: " << name
                          << " is neither in /tmp/models nor in libcgal-demo's data.tar.gz");
      continue;
    }
    const OffFacts want = read_off_facts(path);
    const auto r = run_vtm("inspect --json " + quoted(path));
    REQUIRE_MESSAGE(r.exit_code == 0, r.out);
    const Json j = parse_json_object(r.out);
    check_keys(j);
    // Clean closed manifolds: nothing to weld or drop, the counts of the file.
    CHECK(jnum(j, "vertices") == double(want.vertices));
    CHECK(jnum(j, "faces") == double(want.faces));
    CHECK(jnum(j, "edges") == double(want.edges));
    CHECK(jnum(j, "euler_characteristic") ==
          double(want.vertices) - double(want.edges) + double(want.faces));
    CHECK(jnum(j, "components") == 1);
    CHECK(jnum(j, "voids") == 0);
    CHECK(jnum(j, "volume") == doctest::Approx(want.volume).epsilon(1e-9));
    for (int k = 0; k < 3; ++k) {
      CHECK(j.get("bbox_min")->items[size_t(k)].number == want.lo[k]);
      CHECK(j.get("bbox_max")->items[size_t(k)].number == want.hi[k]);
    }
    const double diag = jnum(j, "bbox_diagonal");
    CHECK(jnum(j, "lfs_min") > 0);
    CHECK(jnum(j, "lfs_min") <= jnum(j, "lfs_median"));
    CHECK(jnum(j, "lfs_median") <= jnum(j, "lfs_max"));
    CHECK(jnum(j, "lfs_max") < diag);
    // Models with sharp creases (fandisk, joint) have creases and corners.
    if (name != "bunny00.off") {
      CHECK(jnum(j, "crease_edges") > 0);
      CHECK(jnum(j, "corners") > 0);
    }
    MESSAGE(name << ": " << jnum(j, "vertices") << " vertices, " << jnum(j, "crease_edges")
                 << " crease edges, " << jnum(j, "corners") << " corners, lfs "
                 << jnum(j, "lfs_min") << " / " << jnum(j, "lfs_median") << " / "
                 << jnum(j, "lfs_max"));
  }
}
