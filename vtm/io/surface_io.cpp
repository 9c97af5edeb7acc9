// Compiled as part of vtm.cpp. Readers of triangle surfaces (vtm.h,
// read_surface): OFF (and the positions of COFF/NOFF/CNOFF), OBJ, STL (ASCII
// and binary) and PLY (ASCII, binary little and big endian).
//
// The whole file is read into memory once and parsed with std::from_chars.
// Every count read from a file is checked against the bytes that remain
// before anything is reserved from it, so a malformed file ends in an
// Error(BadInput) naming the file, the line (text) or byte offset (binary)
// and the problem, never in a crash or a huge allocation. Only reading is
// done here: degenerate, repeated-vertex or misoriented triangles are kept
// as they are for the validator to name.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

#include "../../vtm.h"
#include "surface_io.h"
#include "text_scan.h"

namespace vtm {

// A named namespace, not an anonymous one: vtm.cpp is a single translation
// unit, and its included files would share an anonymous namespace.
namespace surface_io_detail {

// Triangles hold uint32_t indices.
constexpr uint64_t kMaxVertices = std::numeric_limits<uint32_t>::max();
constexpr uint64_t kNoItem = std::numeric_limits<uint64_t>::max();
const char* const kAxisWhat[3] = {"x coordinate of vertex", "y coordinate of vertex",
                                  "z coordinate of vertex"};

std::string num(uint64_t v) { return std::to_string(v); }
std::string snum(int64_t v) { return std::to_string(v); }

using text_scan::bom_length;
using text_scan::iequals;
using text_scan::parse_number;
using text_scan::quoted;

std::string label(const char* what, uint64_t item) {
  return item == kNoItem ? std::string(what) : std::string(what) + " " + num(item);
}

[[noreturn]] void fail_file(const std::string& name, const std::string& what) {
  throw Error(Error::Code::BadInput, name + ": " + what);
}
[[noreturn]] void fail_line(const std::string& name, size_t line, const std::string& what) {
  throw Error(Error::Code::BadInput, name + ":" + num(line) + ": " + what);
}
[[noreturn]] void fail_byte(const std::string& name, size_t offset, const std::string& what) {
  throw Error(Error::Code::BadInput, name + ": byte " + num(offset) + ": " + what);
}

// ---------------------------------------------------------------------------
// Text: the shared cursor, with the numbers and keywords of the surface
// formats worded as their messages have it.

class TextReader : public text_scan::TextCursor {
 public:
  TextReader(const std::string& bytes, size_t start, size_t line, const std::string& name,
             text_scan::TextSyntax syntax)
      : TextCursor(bytes, start, line, name, syntax) {}

  [[noreturn]] void fail_eof(const std::string& what) const {
    fail(end_line(), "unexpected end of file " + what);
  }

  // The token at the cursor as a finite double. what/item name the value
  // in messages ("x coordinate of vertex", 3).
  double real(const char* what, uint64_t item) {
    const std::string_view t = peek_token();
    double v = 0;
    std::errc ec{};
    if (text_scan::parse_token(t, v, &ec) && std::isfinite(v)) {
      token();
      return v;
    }
    if (ec == std::errc() || ec == std::errc::result_out_of_range)
      fail("the " + label(what, item) + " is not finite (" + quoted(t) + ")");
    fail_number(line(), label(what, item), t);
  }

  // The token at the cursor as an integer. With slash, the integer may be
  // followed by '/' and more (OBJ's v/vt/vn), skipped.
  int64_t integer(const char* what, uint64_t item, bool slash = false) {
    const std::string_view t = peek_token();
    const char* end = t.data() + t.size();
    int64_t v = 0;
    const std::from_chars_result r = parse_number(t.data(), end, v);
    const bool ends = r.ptr == end || (slash && *r.ptr == '/');
    if (ends && r.ec == std::errc()) {
      token();
      return v;
    }
    fail_integer(line(), label(what, item), t, ends ? r.ec : std::errc::invalid_argument);
  }

  // A non-negative count.
  uint64_t count(const char* what) {
    const int64_t v = integer(what, kNoItem);
    if (v < 0) fail("negative " + std::string(what) + " " + snum(v));
    return static_cast<uint64_t>(v);
  }

  // The next token (on any line) must be word (case-insensitive).
  void expect(const char* word, const std::string& where) {
    if (!skip_space()) fail_eof(where + ": expected \"" + std::string(word) + "\"");
    const std::string_view t = token().text;
    if (!iequals(t, word))
      fail("expected \"" + std::string(word) + "\" " + where + ", found " + quoted(t));
  }
};

// Appends the fan triangulation step (first, prev, v) once a polygon has
// three or more vertices.
struct Fan {
  uint32_t first = 0, prev = 0;
  size_t n = 0;
  void add(std::vector<uint32_t>& tris, uint32_t v) {
    if (n == 0) first = v;
    if (n >= 2) tris.insert(tris.end(), {first, prev, v});
    prev = v;
    ++n;
  }
};

// ---------------------------------------------------------------------------
// OFF

// The header keyword: [ST][C][N]OFF (positions only are read; the extra
// per-vertex fields are skipped with the rest of the line).
bool is_off_keyword(std::string_view t) {
  if (t.size() < 3 || t.substr(t.size() - 3) != "OFF") return false;
  std::string_view pre = t.substr(0, t.size() - 3);
  if (pre.substr(0, 2) == "ST") pre.remove_prefix(2);
  if (!pre.empty() && pre[0] == 'C') pre.remove_prefix(1);
  if (!pre.empty() && pre[0] == 'N') pre.remove_prefix(1);
  return pre.empty();
}

Surface read_off(const std::string& bytes, const std::string& name) {
  TextReader in(bytes, bom_length(bytes), 1, name, {'#'});
  if (!in.skip_space()) in.fail("no OFF header (the file holds only blanks and comments)");
  const std::string_view head = in.peek_token();
  // The keyword is optional: a file may start with the counts.
  if (head.find_first_not_of("0123456789") != std::string_view::npos) {
    if (!is_off_keyword(head)) {
      if (head.find("OFF") != std::string_view::npos)
        in.fail("unsupported OFF variant " + quoted(head) + " (known: OFF, COFF, NOFF, CNOFF)");
      in.fail("not an OFF file: expected the header \"OFF\", found " + quoted(head));
    }
    in.token();
    if (in.token_on_line() && iequals(in.peek_token(), "BINARY"))
      in.fail("binary OFF is not supported");
  }
  if (!in.skip_space()) in.fail_eof("before the vertex and face counts");
  const uint64_t nv = in.count("vertex count");
  if (nv > kMaxVertices) in.fail("too many vertices (" + num(nv) + ")");
  if (!in.skip_space()) in.fail_eof("before the face count");
  const uint64_t nf = in.count("face count");
  in.skip_line();  // and the edge count, unused

  // Reserve no more than the rest of the file can hold: a vertex line takes
  // at least "0 0 0\n", a face line "3 0 0 0\n". A count beyond that ends
  // in an "unexpected end of file" below.
  const uint64_t room = in.remaining() + 1;
  Surface s;
  s.points.reserve(3 * std::min(nv, room / 6));
  s.triangles.reserve(3 * std::min(nf, room / 8));

  for (uint64_t i = 0; i < nv; ++i) {
    if (!in.skip_space())
      in.fail_eof("after " + num(i) + " of " + num(nv) + " vertices (truncated?)");
    for (int k = 0; k < 3; ++k) {
      if (k > 0 && !in.token_on_line())
        in.fail("vertex " + num(i) + " has fewer than 3 coordinates");
      s.points.push_back(in.real(kAxisWhat[k], i));
    }
    in.skip_line();  // colours, normals, texture coordinates
  }
  for (uint64_t f = 0; f < nf; ++f) {
    if (!in.skip_space()) in.fail_eof("after " + num(f) + " of " + num(nf) + " faces (truncated?)");
    const int64_t n = in.integer("vertex count of face", f);
    if (n < 3) in.fail("face " + num(f) + " has " + snum(n) + " vertices (at least 3 needed)");
    Fan fan;
    for (int64_t k = 0; k < n; ++k) {
      if (!in.token_on_line())
        in.fail("face " + num(f) + " lists " + snum(k) + " of its " + snum(n) + " vertex indices");
      const int64_t v = in.integer("vertex index in face", f);
      if (v < 0 || static_cast<uint64_t>(v) >= nv)
        in.fail("vertex index " + snum(v) + " out of range (the file has " + num(nv) +
                " vertices)");
      fan.add(s.triangles, static_cast<uint32_t>(v));
    }
    in.skip_line();  // the face colour
  }
  return s;
}

// ---------------------------------------------------------------------------
// OBJ

Surface read_obj(const std::string& bytes, const std::string& name) {
  TextReader in(bytes, bom_length(bytes), 1, name, {'#', true});
  Surface s;
  // Positive indices may in principle refer to vertices defined further
  // down: the largest one is checked at the end.
  uint64_t max_index = 0;
  size_t max_line = 0;
  while (in.skip_space()) {
    const std::string_view key = in.token().text;
    const uint64_t nv = s.points.size() / 3;
    if (key == "v") {
      if (nv >= kMaxVertices) in.fail("too many vertices");
      for (int k = 0; k < 3; ++k) {
        if (!in.token_on_line()) in.fail("vertex " + num(nv + 1) + " has fewer than 3 coordinates");
        s.points.push_back(in.real(kAxisWhat[k], nv + 1));
      }
    } else if (key == "f" || key == "fo") {
      Fan fan;
      while (in.token_on_line()) {
        const int64_t v = in.integer("vertex index", kNoItem, true);
        uint64_t index = 0;
        if (v > 0) {
          if (static_cast<uint64_t>(v) > kMaxVertices)
            in.fail("vertex index " + snum(v) + " out of range");
          if (static_cast<uint64_t>(v) > max_index) {
            max_index = static_cast<uint64_t>(v);
            max_line = in.line();
          }
          index = static_cast<uint64_t>(v) - 1;
        } else if (v < 0) {
          const uint64_t back = static_cast<uint64_t>(-(v + 1)) + 1;  // no overflow
          if (back > nv)
            in.fail("relative vertex index " + snum(v) + " out of range (" + num(nv) +
                    " vertices so far)");
          index = nv - back;
        } else {
          in.fail("vertex index 0 is invalid (OBJ indices start at 1)");
        }
        fan.add(s.triangles, static_cast<uint32_t>(index));
      }
      if (fan.n < 3) in.fail("face with " + num(fan.n) + " vertices (at least 3 needed)");
    }
    // Anything else (vt, vn, vp, g, o, s, usemtl, mtllib, l, p, ...) is
    // ignored, as are the rest of a v line (w, colours) and comments.
    in.skip_line();
  }
  const uint64_t nv = s.points.size() / 3;
  if (max_index > nv)
    fail_line(
        name, max_line,
        "vertex index " + num(max_index) + " out of range (the file has " + num(nv) + " vertices)");
  return s;
}

// ---------------------------------------------------------------------------
// STL

bool host_is_little_endian() {
  const uint16_t one = 1;
  unsigned char b = 0;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

template <class T>
T load(const char* p, bool swap) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

// Welds vertices with exactly equal coordinates (-0 and +0 are equal) into
// one: an open-addressing hash table of indices into points.
class Welder {
 public:
  Welder(std::vector<double>& points, size_t expected) : points_(points) {
    size_t cap = 64;
    while (cap < 2 * expected) cap *= 2;
    slots_.assign(cap, 0);
  }

  uint32_t id(double x, double y, double z, const std::string& name) {
    if (x == 0) x = 0;  // -0 -> +0
    if (y == 0) y = 0;
    if (z == 0) z = 0;
    const size_t mask = slots_.size() - 1;
    for (size_t h = hash(x, y, z) & mask;; h = (h + 1) & mask) {
      const uint32_t s = slots_[h];
      if (s == 0) {
        const uint64_t n = points_.size() / 3;
        if (n >= kMaxVertices) fail_file(name, "too many vertices");
        points_.insert(points_.end(), {x, y, z});
        slots_[h] = static_cast<uint32_t>(n + 1);
        if (2 * (n + 1) > slots_.size()) grow();
        return static_cast<uint32_t>(n);
      }
      const double* p = &points_[3 * (s - 1)];
      if (p[0] == x && p[1] == y && p[2] == z) return s - 1;
    }
  }

 private:
  static uint64_t bits(double d) {
    uint64_t u;
    std::memcpy(&u, &d, sizeof u);
    return u;
  }
  static size_t hash(double x, double y, double z) {
    uint64_t h = bits(x) * 0x9E3779B97F4A7C15ull;
    h = (h ^ (h >> 29) ^ bits(y)) * 0xBF58476D1CE4E5B9ull;
    h = (h ^ (h >> 32) ^ bits(z)) * 0x94D049BB133111EBull;
    return static_cast<size_t>(h ^ (h >> 31));
  }
  void grow() {
    slots_.assign(slots_.size() * 2, 0);
    const size_t mask = slots_.size() - 1;
    const size_t n = points_.size() / 3;
    for (size_t i = 0; i < n; ++i) {
      const double* p = &points_[3 * i];
      size_t h = hash(p[0], p[1], p[2]) & mask;
      while (slots_[h] != 0) h = (h + 1) & mask;
      slots_[h] = static_cast<uint32_t>(i + 1);
    }
  }

  std::vector<double>& points_;
  std::vector<uint32_t> slots_;  // index + 1, 0 for empty
};

Surface read_stl_binary(const std::string& bytes, const std::string& name, uint32_t n) {
  const bool swap = !host_is_little_endian();
  Surface s;
  Welder weld(s.points, n / 2 + 16);
  s.triangles.reserve(3 * static_cast<size_t>(n));
  const char* data = bytes.data();
  for (uint32_t t = 0; t < n; ++t) {
    const size_t rec = 84 + 50 * static_cast<size_t>(t);
    for (int k = 0; k < 3; ++k) {
      const size_t at = rec + 12 + 12 * k;  // after the normal, unused
      double c[3];
      for (int a = 0; a < 3; ++a) {
        c[a] = load<float>(data + at + 4 * a, swap);
        if (!std::isfinite(c[a]))
          fail_byte(name, at + 4 * a,
                    "the " + std::string(kAxisWhat[a]) + " " + num(k) + " of triangle " + num(t) +
                        " is not finite");
      }
      s.triangles.push_back(weld.id(c[0], c[1], c[2], name));
    }
  }
  return s;
}

Surface read_stl_ascii(const std::string& bytes, const std::string& name) {
  TextReader in(bytes, bom_length(bytes), 1, name, {});
  in.expect("solid", "at the start of an ASCII STL");
  in.skip_line();  // the solid's name
  Surface s;
  Welder weld(s.points, bytes.size() / 600);  // ~ 250 bytes per facet
  uint64_t facet = 0;
  std::vector<uint32_t> loop;
  while (in.skip_space()) {
    const std::string_view key = in.token().text;
    if (iequals(key, "facet")) {
      const std::string where = "in facet " + num(facet);
      in.skip_line();  // "normal nx ny nz", unused
      in.expect("outer", where);
      in.expect("loop", where);
      loop.clear();
      for (;;) {
        if (!in.skip_space()) in.fail_eof(where);
        const std::string_view k = in.token().text;
        if (iequals(k, "endloop")) break;
        if (!iequals(k, "vertex"))
          in.fail("expected \"vertex\" or \"endloop\" " + where + ", found " + quoted(k));
        double c[3];
        for (int a = 0; a < 3; ++a) {
          if (!in.token_on_line()) in.fail("a vertex " + where + " has fewer than 3 coordinates");
          c[a] = in.real("coordinate of a vertex in facet", facet);
        }
        loop.push_back(weld.id(c[0], c[1], c[2], name));
      }
      if (loop.size() < 3)
        in.fail("facet " + num(facet) + " has " + num(loop.size()) +
                " vertices (at least 3 needed)");
      Fan fan;
      for (uint32_t v : loop) fan.add(s.triangles, v);
      in.expect("endfacet", where);
      ++facet;
    } else if (iequals(key, "endsolid") || iequals(key, "solid")) {
      in.skip_line();  // a name; several solids may follow one another
    } else {
      in.fail("expected \"facet\" or \"endsolid\", found " + quoted(key));
    }
  }
  return s;
}

// Whether the text starts with the keyword "solid" (an ASCII STL unless its
// size says binary).
bool starts_with_solid(const std::string& bytes) {
  size_t i = bom_length(bytes);
  while (i < bytes.size() &&
         (bytes[i] == ' ' || bytes[i] == '\t' || bytes[i] == '\r' || bytes[i] == '\n'))
    ++i;
  if (bytes.size() - i < 5 || !iequals(std::string_view(bytes).substr(i, 5), "solid")) return false;
  return i + 5 == bytes.size() || std::isspace(static_cast<unsigned char>(bytes[i + 5]));
}

Surface read_stl(const std::string& bytes, const std::string& name) {
  const uint64_t size = bytes.size();
  uint32_t n = 0;
  if (size >= 84) {
    n = load<uint32_t>(bytes.data() + 80, !host_is_little_endian());
    // Binary by its size, even when its header starts with "solid".
    if (84 + 50 * static_cast<uint64_t>(n) == size) return read_stl_binary(bytes, name, n);
  }
  if (starts_with_solid(bytes)) return read_stl_ascii(bytes, name);
  if (size < 84)
    fail_byte(name, 0,
              "not an STL file: too short for a binary STL (" + num(size) +
                  " bytes, its header alone takes 84) and no ASCII \"solid\" keyword");
  const uint64_t need = 84 + 50 * static_cast<uint64_t>(n);
  if (need > size)
    fail_byte(name, 80,
              "the binary STL header declares " + num(n) + " triangles, which take " + num(need) +
                  " bytes, but the file has only " + num(size) + " bytes (truncated?)");
  return read_stl_binary(bytes, name, n);  // trailing bytes ignored
}

// ---------------------------------------------------------------------------
// PLY

enum class PlyType : uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool parse_ply_type(std::string_view s, PlyType& t) {
  struct Name {
    const char* name;
    PlyType type;
  };
  static const Name names[] = {
      {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const Name& n : names)
    if (s == n.name) {
      t = n.type;
      return true;
    }
  return false;
}

bool ply_is_integer(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }

// Calls f with a value of the C++ type of t (its value unused): one switch
// for every reader of a PLY scalar.
template <class F>
auto ply_with_type(PlyType t, F f) {
  switch (t) {
    case PlyType::Int8:
      return f(int8_t());
    case PlyType::UInt8:
      return f(uint8_t());
    case PlyType::Int16:
      return f(int16_t());
    case PlyType::UInt16:
      return f(uint16_t());
    case PlyType::Int32:
      return f(int32_t());
    case PlyType::UInt32:
      return f(uint32_t());
    case PlyType::Float32:
      return f(float());
    case PlyType::Float64:
      break;
  }
  return f(double());
}

size_t ply_size(PlyType t) {
  return ply_with_type(t, [](auto type) { return sizeof(type); });
}

double ply_real(PlyType t, const char* p, bool swap) {
  return ply_with_type(t, [&](auto type) { return double(load<decltype(type)>(p, swap)); });
}

// For integer types only (0 for the others).
int64_t ply_integer(PlyType t, const char* p, bool swap) {
  return ply_with_type(t, [&](auto type) -> int64_t {
    using T = decltype(type);
    if constexpr (std::is_integral_v<T>)
      return load<T>(p, swap);
    else
      return 0;
  });
}

enum class PlyRole : uint8_t { Skip, X, Y, Z, Indices };

struct PlyProperty {
  std::string name;
  bool list = false;
  PlyType count_type = PlyType::UInt8, type = PlyType::Float32;
  PlyRole role = PlyRole::Skip;
  size_t line = 0;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  size_t line = 0;
  std::vector<PlyProperty> props;
  bool is_vertex = false, is_face = false;
};

enum class PlyFormat { Ascii, BinaryLittle, BinaryBig };

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  uint64_t num_vertices = 0;
  size_t data_start = 0, data_line = 0;
};

// The vertex and face elements of a header and the roles of their
// properties: x, y, z and the vertex indices. end_line: the end_header line.
void find_ply_roles(PlyHeader& h, const std::string& name, size_t end_line) {
  PlyElement* vertex = nullptr;
  PlyElement* face = nullptr;
  for (PlyElement& e : h.elements) {
    if (e.name != "vertex" && e.name != "face") continue;
    PlyElement*& slot = e.name == "vertex" ? vertex : face;
    if (slot != nullptr) fail_line(name, e.line, "a second " + e.name + " element");
    slot = &e;
  }
  if (vertex == nullptr) fail_line(name, end_line, "the PLY header declares no vertex element");
  if (face == nullptr) fail_line(name, end_line, "the PLY header declares no face element");
  vertex->is_vertex = true;
  face->is_face = true;
  if (vertex->count > kMaxVertices)
    fail_line(name, vertex->line, "too many vertices (" + num(vertex->count) + ")");
  h.num_vertices = vertex->count;
  bool axis[3] = {false, false, false};
  for (PlyProperty& p : vertex->props) {
    if (p.name.size() != 1 || p.name[0] < 'x' || p.name[0] > 'z') continue;
    const int a = p.name[0] - 'x';
    if (p.list) fail_line(name, p.line, "vertex property " + p.name + " is a list");
    if (axis[a]) fail_line(name, p.line, "a second vertex property " + p.name);
    axis[a] = true;
    p.role = a == 0 ? PlyRole::X : a == 1 ? PlyRole::Y : PlyRole::Z;
  }
  for (int a = 0; a < 3; ++a)
    if (!axis[a])
      fail_line(name, vertex->line,
                std::string("the vertex element has no ") + char('x' + a) + " property");
  bool indices = false;
  for (PlyProperty& p : face->props) {
    if (indices || (p.name != "vertex_indices" && p.name != "vertex_index")) continue;
    if (!p.list) fail_line(name, p.line, "face property " + p.name + " is not a list");
    if (!ply_is_integer(p.type))
      fail_line(name, p.line, "face property " + p.name + " must have an integer item type");
    p.role = PlyRole::Indices;
    indices = true;
  }
  if (!indices)
    fail_line(name, face->line,
              "the face element has no vertex_indices (or vertex_index) list property");
}

PlyHeader read_ply_header(const std::string& bytes, const std::string& name) {
  PlyHeader h;
  bool have_format = false, done = false;
  // The header is read line by line, blank lines included; no BOM.
  text_scan::TextCursor in(bytes, 0, 1, name, {});
  size_t line = 0;  // the last line read
  std::vector<text_scan::Token> w;
  while (!done) {
    if (in.at_end())
      fail_line(name, line, "unexpected end of file: the PLY header has no end_header line");
    line = in.line();
    in.line_tokens(w);
    if (line == 1) {
      if (w.size() != 1 || w[0].text != "ply")
        fail_line(name, 1, "not a PLY file: the first line is not \"ply\"");
      continue;
    }
    if (w.empty() || w[0].text == "comment" || w[0].text == "obj_info") continue;
    if (w[0].text == "format") {
      if (w.size() != 3) fail_line(name, line, "expected \"format <type> 1.0\"");
      if (w[1].text == "ascii")
        h.format = PlyFormat::Ascii;
      else if (w[1].text == "binary_little_endian")
        h.format = PlyFormat::BinaryLittle;
      else if (w[1].text == "binary_big_endian")
        h.format = PlyFormat::BinaryBig;
      else
        fail_line(name, line,
                  "unknown PLY format " + quoted(w[1].text) +
                      " (known: ascii, binary_little_endian, binary_big_endian)");
      have_format = true;
    } else if (w[0].text == "element") {
      if (w.size() != 3) fail_line(name, line, "expected \"element <name> <count>\"");
      PlyElement e;
      e.name = std::string(w[1].text);
      e.line = line;
      const std::from_chars_result r =
          std::from_chars(w[2].text.data(), w[2].text.data() + w[2].text.size(), e.count);
      if (r.ec != std::errc() || r.ptr != w[2].text.data() + w[2].text.size())
        fail_line(name, line,
                  "expected a non-negative integer count for element " + quoted(w[1].text) +
                      ", found " + quoted(w[2].text));
      h.elements.push_back(std::move(e));
    } else if (w[0].text == "property") {
      if (h.elements.empty()) fail_line(name, line, "a property before any element");
      PlyProperty p;
      p.line = line;
      if (w.size() >= 2 && w[1].text == "list") {
        if (w.size() != 5)
          fail_line(name, line, "expected \"property list <count type> <item type> <name>\"");
        if (!parse_ply_type(w[2].text, p.count_type))
          fail_line(name, line, "unknown property type " + quoted(w[2].text));
        if (!parse_ply_type(w[3].text, p.type))
          fail_line(name, line, "unknown property type " + quoted(w[3].text));
        if (!ply_is_integer(p.count_type))
          fail_line(name, line,
                    "the length type of list " + quoted(w[4].text) + " must be an integer type");
        p.list = true;
        p.name = std::string(w[4].text);
      } else {
        if (w.size() != 3) fail_line(name, line, "expected \"property <type> <name>\"");
        if (!parse_ply_type(w[1].text, p.type))
          fail_line(name, line, "unknown property type " + quoted(w[1].text));
        p.name = std::string(w[2].text);
      }
      h.elements.back().props.push_back(std::move(p));
    } else if (w[0].text == "end_header") {
      done = true;
    } else {
      fail_line(name, line, "unexpected PLY header line starting with " + quoted(w[0].text));
    }
  }
  if (!have_format) fail_line(name, line, "the PLY header has no format line");
  h.data_start = in.offset();
  h.data_line = line + 1;

  find_ply_roles(h, name, line);
  return h;
}

void read_ply_binary(const std::string& bytes, const std::string& name, const PlyHeader& h,
                     Surface& s) {
  const bool swap = (h.format == PlyFormat::BinaryBig) == host_is_little_endian();
  const char* data = bytes.data();
  const size_t size = bytes.size();
  const uint64_t nv = h.num_vertices;
  size_t pos = h.data_start;
  for (const PlyElement& e : h.elements) {
    if (e.props.empty() || e.count == 0) continue;
    size_t least = 0;  // bytes per item, with empty lists
    for (const PlyProperty& p : e.props) least += ply_size(p.list ? p.count_type : p.type);
    if (e.count > (size - pos) / least)
      fail_byte(name, pos,
                "element " + e.name + " declares " + num(e.count) + " items (at least " +
                    num(least) + " bytes each) but only " + num(size - pos) +
                    " bytes remain (truncated?)");
    if (e.is_vertex) s.points.resize(3 * e.count);
    if (e.is_face) s.triangles.reserve(3 * e.count);
    for (uint64_t i = 0; i < e.count; ++i) {
      for (const PlyProperty& p : e.props) {
        if (!p.list) {
          const size_t sz = ply_size(p.type);
          if (sz > size - pos)
            fail_byte(
                name, pos,
                "unexpected end of file in property " + p.name + " of " + e.name + " " + num(i));
          if (p.role != PlyRole::Skip) {
            const int a = static_cast<int>(p.role) - static_cast<int>(PlyRole::X);
            const double v = ply_real(p.type, data + pos, swap);
            if (!std::isfinite(v))
              fail_byte(name, pos, "the " + label(kAxisWhat[a], i) + " is not finite");
            s.points[3 * i + a] = v;
          }
          pos += sz;
          continue;
        }
        const size_t at = pos;
        const size_t csz = ply_size(p.count_type), isz = ply_size(p.type);
        if (csz > size - pos)
          fail_byte(name, pos,
                    "unexpected end of file in list " + p.name + " of " + e.name + " " + num(i));
        const int64_t len = ply_integer(p.count_type, data + pos, swap);
        pos += csz;
        if (len < 0)
          fail_byte(name, at,
                    "negative length " + snum(len) + " of list " + p.name + " of " + e.name + " " +
                        num(i));
        if (static_cast<uint64_t>(len) > (size - pos) / isz)
          fail_byte(name, at,
                    "list " + p.name + " of " + e.name + " " + num(i) + " declares " + snum(len) +
                        " items but only " + num(size - pos) + " bytes remain (truncated?)");
        if (p.role != PlyRole::Indices) {
          pos += static_cast<size_t>(len) * isz;
          continue;
        }
        if (len < 3)
          fail_byte(name, at,
                    "face " + num(i) + " has " + snum(len) + " vertices (at least 3 needed)");
        Fan fan;
        for (int64_t k = 0; k < len; ++k, pos += isz) {
          const int64_t v = ply_integer(p.type, data + pos, swap);
          if (v < 0 || static_cast<uint64_t>(v) >= nv)
            fail_byte(name, pos,
                      "vertex index " + snum(v) + " out of range (the file has " + num(nv) +
                          " vertices)");
          fan.add(s.triangles, static_cast<uint32_t>(v));
        }
      }
    }
  }
}

void read_ply_ascii(const std::string& bytes, const std::string& name, const PlyHeader& h,
                    Surface& s) {
  TextReader in(bytes, h.data_start, h.data_line, name, {});
  const uint64_t nv = h.num_vertices;
  for (const PlyElement& e : h.elements) {
    if (e.props.empty() || e.count == 0) continue;
    // Reserve no more than the rest of the file can hold (an item line takes
    // at least a digit and a blank per property); a count beyond that ends
    // in an "unexpected end of file" below.
    const uint64_t fits = std::min<uint64_t>(e.count, (in.remaining() + 1) / (2 * e.props.size()));
    if (e.is_vertex) s.points.resize(3 * fits);
    if (e.is_face) s.triangles.reserve(3 * fits);
    for (uint64_t i = 0; i < e.count; ++i) {
      if (!in.skip_space())
        in.fail_eof("after " + num(i) + " of " + num(e.count) + " " + e.name +
                    " items (truncated?)");
      if (e.is_vertex && 3 * i >= s.points.size())  // only if the bound above is wrong
        s.points.resize(3 * std::min<uint64_t>(e.count, 2 * i + 2));
      bool first = true;
      for (const PlyProperty& p : e.props) {
        if (!first && !in.token_on_line())
          in.fail("the line of " + e.name + " " + num(i) + " ends before its property " + p.name);
        first = false;
        if (!p.list) {
          if (p.role == PlyRole::Skip) {
            in.token();
          } else {
            const int a = static_cast<int>(p.role) - static_cast<int>(PlyRole::X);
            s.points[3 * i + a] = in.real(kAxisWhat[a], i);
          }
          continue;
        }
        const int64_t len = in.integer(
            p.role == PlyRole::Indices ? "vertex count of face" : "list length of item", i);
        if (len < 0)
          in.fail("negative length " + snum(len) + " of list " + p.name + " of " + e.name + " " +
                  num(i));
        if (p.role != PlyRole::Indices) {
          for (int64_t k = 0; k < len; ++k) {
            if (!in.token_on_line())
              in.fail("list " + p.name + " of " + e.name + " " + num(i) + " has " + snum(k) +
                      " of its " + snum(len) + " items");
            in.token();
          }
          continue;
        }
        if (len < 3)
          in.fail("face " + num(i) + " has " + snum(len) + " vertices (at least 3 needed)");
        Fan fan;
        for (int64_t k = 0; k < len; ++k) {
          if (!in.token_on_line())
            in.fail("face " + num(i) + " lists " + snum(k) + " of its " + snum(len) +
                    " vertex indices");
          const int64_t v = in.integer("vertex index in face", i);
          if (v < 0 || static_cast<uint64_t>(v) >= nv)
            in.fail("vertex index " + snum(v) + " out of range (the file has " + num(nv) +
                    " vertices)");
          fan.add(s.triangles, static_cast<uint32_t>(v));
        }
      }
      in.skip_line();
    }
  }
}

Surface read_ply(const std::string& bytes, const std::string& name) {
  const PlyHeader h = read_ply_header(bytes, name);
  Surface s;
  if (h.format == PlyFormat::Ascii)
    read_ply_ascii(bytes, name, h, s);
  else
    read_ply_binary(bytes, name, h, s);
  return s;
}

}  // namespace surface_io_detail

SurfaceFormat surface_format_from_path(const std::string& path) {
  const std::string ext = text_scan::lower_extension(path);
  if (ext == ".off") return SurfaceFormat::Off;
  if (ext == ".obj") return SurfaceFormat::Obj;
  if (ext == ".stl") return SurfaceFormat::Stl;
  if (ext == ".ply") return SurfaceFormat::Ply;
  throw Error(Error::Code::Usage,
              "unknown surface format for " + path + " (known extensions: .off, .obj, .stl, .ply)");
}

Surface read_surface_bytes(const std::string& bytes, const std::string& name,
                           SurfaceFormat format) {
  using namespace surface_io_detail;
  if (bytes.empty()) fail_file(name, "empty file");
  switch (format) {
    case SurfaceFormat::Off:
      return read_off(bytes, name);
    case SurfaceFormat::Obj:
      return read_obj(bytes, name);
    case SurfaceFormat::Stl:
      return read_stl(bytes, name);
    case SurfaceFormat::Ply:
      return read_ply(bytes, name);
  }
  throw Error(Error::Code::Internal, "read_surface_bytes: unknown format");
}

Surface read_surface(const std::string& path) {
  const SurfaceFormat format = surface_format_from_path(path);
  return read_surface_bytes(text_scan::read_file_bytes(path), path, format);
}

}  // namespace vtm
