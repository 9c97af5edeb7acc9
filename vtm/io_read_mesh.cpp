// Compiled as part of vtm.cpp. Readers of tetrahedral meshes (io_read_mesh.h):
// Medit .mesh, VTK legacy .vtk, Gmsh .msh 4.1 and 2.2, TetGen
// .node/.ele/.face, all ASCII.
//
// The whole file is read into memory and parsed with std::from_chars. Every
// count read from a file is checked against the bytes that remain before
// anything is reserved from it, every index against the vertices read, so a
// malformed file ends in Error(BadInput) "file:line: problem", never in a
// crash, a hang or a huge allocation. Meshes are only read here; check_mesh
// (quality.h) judges them.
#include "io_read_mesh.h"
#include "text_scan.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <vector>

namespace vtm {

// A named namespace: vtm.cpp is one translation unit.
namespace io_read_mesh_detail {

// TetMesh holds uint32_t indices.
constexpr uint64_t kMaxVertices = std::numeric_limits<uint32_t>::max();

using text_scan::iequals;
using text_scan::quoted;

[[noreturn]] void fail_line(const std::string& name, size_t line, const std::string& what) {
  throw Error(Error::Code::BadInput, name + ":" + std::to_string(line) + ": " + what);
}

inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}
// A word of the input and the line it is on.
struct Tok {
  std::string_view text;
  size_t line = 0;
};

// A cursor over the text: whitespace-separated tokens, or whole lines of
// them, counting lines. comment: a character starting a comment up to the
// end of the line ('\0' for none).
class Lexer {
 public:
  Lexer(const std::string& text, const std::string& name, char comment)
      : p_(text.data()), end_(text.data() + text.size()), name_(name), comment_(comment) {
    if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) p_ += 3;  // UTF-8 byte order mark
    // Text formats only: a NUL byte means a binary file.
    const void* nul = std::memchr(p_, '\0', size_t(end_ - p_));
    if (nul) {
      const char* q = static_cast<const char*>(nul);
      size_t line = 1;
      for (const char* r = p_; r < q; ++r) line += *r == '\n';
      fail(line, "binary data (a NUL byte): only ASCII files can be read");
    }
    last_line_ = 1;
    for (const char* r = p_; r < end_; ++r) last_line_ += *r == '\n';
    if (end_ > p_ && end_[-1] == '\n') --last_line_;
  }

  const std::string& name() const { return name_; }
  size_t line() const { return line_; }
  size_t remaining() const { return size_t(end_ - p_); }

  [[noreturn]] void fail(size_t line, const std::string& what) const {
    fail_line(name_, line, what);
  }
  [[noreturn]] void fail_eof(const std::string& expected) const {
    fail_line(name_, last_line_ ? last_line_ : 1, "unexpected end of file: expected " + expected);
  }

  // Skips blanks, line ends and comments; false at the end of the text.
  bool skip_space() {
    while (p_ != end_) {
      const char c = *p_;
      if (c == '\n') {
        ++line_;
        ++p_;
      } else if (is_space(c)) {
        ++p_;
      } else if (comment_ && c == comment_) {
        skip_to_line_end();
      } else {
        return true;
      }
    }
    return false;
  }

  // The next token on any line; fails at the end of the text.
  Tok next(std::string_view expected) {
    if (!skip_space()) fail_eof(std::string(expected));
    return word();
  }
  // The next token without consuming it (text empty at the end).
  Tok peek() {
    if (!skip_space()) return {};
    const char* save = p_;
    const Tok t = word();
    p_ = save;
    return t;
  }

  // The tokens of the next line holding any; false at the end of the text.
  bool next_line(std::vector<Tok>& out) {
    out.clear();
    while (p_ != end_) {
      // Tokens on the current line.
      while (p_ != end_ && *p_ != '\n') {
        if (is_space(*p_)) {
          ++p_;
        } else if (comment_ && *p_ == comment_) {
          skip_to_line_end();
        } else {
          out.push_back(word());
        }
      }
      if (p_ != end_) {  // the line end
        ++p_;
        ++line_;
      }
      if (!out.empty()) return true;
    }
    return false;
  }

  // The raw text of the next line (without its end), even when blank.
  std::string_view raw_line() {
    const char* b = p_;
    skip_to_line_end();
    std::string_view s(b, size_t(p_ - b));
    if (p_ != end_) {
      ++p_;
      ++line_;
    }
    if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
    return s;
  }

 private:
  Tok word() {
    const char* b = p_;
    while (p_ != end_ && !is_space(*p_) && !(comment_ && *p_ == comment_)) ++p_;
    return {std::string_view(b, size_t(p_ - b)), line_};
  }
  void skip_to_line_end() {
    const void* nl = std::memchr(p_, '\n', size_t(end_ - p_));
    p_ = nl ? static_cast<const char*>(nl) : end_;
  }

  const char* p_;
  const char* end_;
  size_t line_ = 1, last_line_ = 1;
  const std::string& name_;
  char comment_;
};

// std::from_chars over the whole token, also accepting a leading '+'. *ec
// is the error of a token that has a number's syntax (ok, or out of range),
// std::errc::invalid_argument otherwise.
template <class T>
bool parse_whole(std::string_view t, T& v, std::errc* ec = nullptr) {
  const char* p = t.data();
  const char* end = p + t.size();
  const std::from_chars_result r = text_scan::parse_number(p, end, v);
  const std::errc e = r.ptr == end ? r.ec : std::errc::invalid_argument;
  if (ec) *ec = e;
  return e == std::errc();
}

// What a value is, for messages, formatted only on failure: "TEXT",
// or "TEXT of KIND ID" with ID the text id if given, else the number item.
struct What {
  std::string_view text, kind;
  uint64_t item = 0;
  std::string_view id;
  What(std::string_view t) : text(t) {}
  What(const char* t) : text(t) {}
  What(const std::string& t) : text(t) {}
  What(std::string_view t, std::string_view k, uint64_t i) : text(t), kind(k), item(i) {}
  What(std::string_view t, std::string_view k, std::string_view i) : text(t), kind(k), id(i) {}
  std::string str() const {
    std::string s(text);
    if (!kind.empty())
      s += " of " + std::string(kind) + " " + (id.empty() ? std::to_string(item) : std::string(id));
    return s;
  }
};

// A token as a finite double.
double to_real(const Lexer& lx, const Tok& t, const What& what) {
  double v = 0;
  std::errc ec{};
  if (parse_whole(t.text, v, &ec)) {
    if (std::isfinite(v)) return v;
    lx.fail(t.line, "the " + what.str() + " is not a finite number (" + quoted(t.text) + ")");
  }
  if (ec == std::errc::result_out_of_range)
    lx.fail(t.line, "the " + what.str() + " " + quoted(t.text) +
                        " is out of the range of double precision");
  lx.fail(t.line, "expected a number for the " + what.str() + ", found " + quoted(t.text));
}

// A token as an integer.
int64_t to_int(const Lexer& lx, const Tok& t, const What& what) {
  int64_t v = 0;
  std::errc ec{};
  if (parse_whole(t.text, v, &ec)) return v;
  if (ec == std::errc::result_out_of_range)
    lx.fail(t.line, "the " + what.str() + " " + quoted(t.text) + " is out of range");
  lx.fail(t.line, "expected an integer for the " + what.str() + ", found " + quoted(t.text));
}

// A ref (an int).
int to_ref(const Lexer& lx, const Tok& t, const What& what) {
  const int64_t v = to_int(lx, t, what);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    lx.fail(t.line, "the " + what.str() + " " + quoted(t.text) + " is out of range");
  return int(v);
}

// A count of items that need at least min_bytes each in the rest of the
// file, so nothing large is reserved from a count the file cannot hold.
uint64_t to_count(const Lexer& lx, const Tok& t, const What& what, size_t min_bytes,
                  uint64_t max = kMaxVertices) {
  const int64_t v = to_int(lx, t, what);
  if (v < 0) lx.fail(t.line, "negative " + what.str() + " " + quoted(t.text));
  const uint64_t n = uint64_t(v);
  if (n > max) lx.fail(t.line, "the " + what.str() + " " + quoted(t.text) + " is too large");
  // Small counts are left to the parse, which names the precise place the
  // file ends; they cannot cause a large allocation.
  if (n > 1024 && n > lx.remaining() / min_bytes)
    lx.fail(t.line, "the " + what.str() + " " + std::to_string(n) +
                        " does not fit in the rest of the file (" + std::to_string(lx.remaining()) +
                        " bytes)");
  return n;
}

// A vertex index in [base, base + nv), returned 0-based.
uint32_t to_index(const Lexer& lx, const Tok& t, const What& what, int64_t base, size_t nv) {
  const int64_t v = to_int(lx, t, what);
  if (v < base || v - base >= int64_t(nv))
    lx.fail(t.line, what.str() + ": index " + std::to_string(v) + " is out of range (" +
                        (nv ? std::to_string(base) + ".." + std::to_string(base + int64_t(nv) - 1)
                            : std::string("there are no vertices")) +
                        ")");
  return uint32_t(v - base);
}

// The same on the next token of any line.
Tok next_of(Lexer& lx, const What& what) {
  if (!lx.skip_space()) lx.fail_eof("the " + what.str());
  return lx.next("");
}
double next_real(Lexer& lx, const What& w) { return to_real(lx, next_of(lx, w), w); }
int next_ref(Lexer& lx, const What& w) { return to_ref(lx, next_of(lx, w), w); }
uint32_t next_index(Lexer& lx, const What& w, int64_t base, size_t nv) {
  return to_index(lx, next_of(lx, w), w, base, nv);
}
uint64_t next_count(Lexer& lx, const What& w, size_t min_bytes, uint64_t max = kMaxVertices) {
  return to_count(lx, next_of(lx, w), w, min_bytes, max);
}

const char* const kAxis[3] = {"x coordinate", "y coordinate", "z coordinate"};

// Empty refs when every ref is 0 (TetMesh's convention).
void drop_zero_refs(std::vector<int>& refs) {
  for (int r : refs)
    if (r != 0) return;
  refs.clear();
}
void finish(TetMesh& m) {
  drop_zero_refs(m.tet_refs);
  drop_zero_refs(m.triangle_refs);
}

// ---------------------------------------------------------------------------
// Medit .mesh (ASCII): keyword sections, free format, '#' comments.

bool is_keyword(std::string_view t) {
  return !t.empty() && ((t[0] >= 'A' && t[0] <= 'Z') || (t[0] >= 'a' && t[0] <= 'z'));
}

TetMesh read_medit(const std::string& text, const std::string& name) {
  Lexer lx(text, name, '#');
  TetMesh m;
  Tok t = lx.next("MeshVersionFormatted");
  if (!iequals(t.text, "MeshVersionFormatted"))
    lx.fail(t.line,
            "expected \"MeshVersionFormatted\" (a Medit .mesh file), found " + quoted(t.text));
  t = lx.next("the version after MeshVersionFormatted");
  const int64_t version = to_int(lx, t, "MeshVersionFormatted version");
  if (version < 1 || version > 4)
    lx.fail(t.line, "unknown MeshVersionFormatted " + std::to_string(version) + " (1 to 4)");
  bool dimension = false, vertices = false, triangles = false, tets = false;
  for (;;) {
    if (!lx.skip_space()) break;  // End is optional at the end of the file
    const Tok k = lx.next("a keyword");
    if (!is_keyword(k.text))
      lx.fail(k.line, "expected a keyword (Vertices, Triangles, Tetrahedra, End, ...), found " +
                          quoted(k.text));
    if (iequals(k.text, "End")) break;
    if (iequals(k.text, "Dimension")) {
      const Tok d = lx.next("the dimension");
      const int64_t dim = to_int(lx, d, "dimension");
      if (dim != 3)
        lx.fail(d.line, "Dimension " + std::to_string(dim) + ": only 3D meshes can be read");
      dimension = true;
    } else if (iequals(k.text, "Vertices")) {
      if (!dimension) lx.fail(k.line, "Vertices before Dimension (Dimension 3 must come first)");
      if (vertices) lx.fail(k.line, "a second Vertices section");
      vertices = true;
      const uint64_t n = next_count(lx, "number of vertices", 8);
      m.points.resize(3 * n);
      for (uint64_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c)
          m.points[3 * i + c] = next_real(lx, What(kAxis[c], "vertex", i + 1));
        next_ref(lx, What("ref", "vertex", i + 1));
      }
    } else if (iequals(k.text, "Triangles") || iequals(k.text, "Tetrahedra")) {
      const bool is_tet = iequals(k.text, "Tetrahedra");
      const int nodes = is_tet ? 4 : 3;
      const char* kind = is_tet ? "tetrahedron" : "triangle";
      if (!vertices)
        lx.fail(k.line, std::string(k.text) + " before Vertices (Vertices must come first)");
      bool& seen = is_tet ? tets : triangles;
      if (seen) lx.fail(k.line, "a second " + std::string(k.text) + " section");
      seen = true;
      const uint64_t n =
          next_count(lx, is_tet ? "number of tetrahedra" : "number of triangles", 2 * (nodes + 1));
      std::vector<uint32_t>& elements = is_tet ? m.tets : m.triangles;
      std::vector<int>& refs = is_tet ? m.tet_refs : m.triangle_refs;
      elements.resize(nodes * n);
      refs.resize(n);
      for (uint64_t i = 0; i < n; ++i) {
        for (int c = 0; c < nodes; ++c)
          elements[nodes * i + c] =
              next_index(lx, What("vertex", kind, i + 1), 1, m.num_vertices());
        refs[i] = next_ref(lx, What("ref", kind, i + 1));
      }
    } else {
      // Another section (Edges, Corners, Ridges, Normals, ...): skipped up
      // to the next keyword.
      for (Tok p = lx.peek(); !p.text.empty() && !is_keyword(p.text); p = lx.peek()) lx.next("");
    }
  }
  if (!vertices) lx.fail_eof("a Vertices section");
  finish(m);
  return m;
}

// ---------------------------------------------------------------------------
// VTK legacy (ASCII UNSTRUCTURED_GRID).

TetMesh read_vtk(const std::string& text, const std::string& name) {
  Lexer lx(text, name, '\0');
  TetMesh m;
  const std::string_view head = lx.raw_line();
  if (head.size() < 5 || head[0] != '#' || head.find("vtk") == std::string_view::npos)
    lx.fail(1, "not a VTK legacy file (the first line must be \"# vtk DataFile Version x.x\")");
  lx.raw_line();  // the title
  const Tok format = lx.next("ASCII or BINARY");
  if (iequals(format.text, "BINARY"))
    lx.fail(format.line, "binary VTK files cannot be read (ASCII only)");
  if (!iequals(format.text, "ASCII"))
    lx.fail(format.line, "expected ASCII, found " + quoted(format.text));
  Tok t = lx.next("DATASET");
  if (!iequals(t.text, "DATASET")) lx.fail(t.line, "expected DATASET, found " + quoted(t.text));
  t = lx.next("the dataset type");
  if (!iequals(t.text, "UNSTRUCTURED_GRID"))
    lx.fail(t.line, "DATASET " + std::string(t.text) + ": only UNSTRUCTURED_GRID can be read");

  bool points = false, cells = false, types = false;
  std::vector<uint64_t> offsets;  // cell i: connectivity[offsets[i] .. offsets[i+1])
  std::vector<uint32_t> connectivity;
  // Skips the values of a FIELD block.
  auto skip_field = [&](const Tok& at) {
    lx.next("the field name");
    const uint64_t arrays = next_count(lx, "number of arrays", 8);
    for (uint64_t a = 0; a < arrays; ++a) {
      lx.next("an array name");
      const uint64_t comps = next_count(lx, "number of components", 2);
      const uint64_t tuples =
          next_count(lx, "number of tuples", 2, std::numeric_limits<uint64_t>::max());
      lx.next("the array type");
      if (comps && tuples > lx.remaining() / (2 * comps))
        lx.fail(at.line,
                "FIELD array " + std::to_string(a + 1) + " does not fit in the rest of the file");
      for (uint64_t i = 0; i < comps * tuples; ++i) lx.next("a FIELD value");
    }
  };
  for (;;) {
    if (!lx.skip_space()) break;
    const Tok k = lx.next("a keyword");
    if (iequals(k.text, "CELL_DATA") || iequals(k.text, "POINT_DATA")) break;  // data: ignored
    if (iequals(k.text, "FIELD")) {
      skip_field(k);
    } else if (iequals(k.text, "METADATA")) {
      // Up to a blank line (VTK 9 writes INFORMATION / COMPONENT_NAMES).
      lx.raw_line();
      for (;;) {
        const std::string_view l = lx.raw_line();
        bool blank = true;
        for (char c : l) blank = blank && is_space(c);
        if (blank) break;
      }
    } else if (iequals(k.text, "POINTS")) {
      if (points) lx.fail(k.line, "a second POINTS section");
      points = true;
      const uint64_t n = next_count(lx, "number of points", 6);
      lx.next("the point type");
      m.points.resize(3 * n);
      for (uint64_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) m.points[3 * i + c] = next_real(lx, What(kAxis[c], "point", i));
    } else if (iequals(k.text, "CELLS")) {
      if (!points) lx.fail(k.line, "CELLS before POINTS (POINTS must come first)");
      if (cells) lx.fail(k.line, "a second CELLS section");
      cells = true;
      const uint64_t a = next_count(lx, "number of cells", 2);
      const uint64_t b =
          next_count(lx, "size of the cell list", 2, std::numeric_limits<uint64_t>::max());
      const size_t nv = m.num_vertices();
      if (iequals(lx.peek().text, "OFFSETS")) {
        // VTK 5.x: a offsets, then b connectivity entries.
        lx.next("OFFSETS");
        lx.next("the offsets type");
        if (a == 0) lx.fail(k.line, "CELLS with OFFSETS must list at least one offset");
        offsets.resize(a);
        for (uint64_t i = 0; i < a; ++i) {
          const Tok o = lx.next("an offset");
          const int64_t v = to_int(lx, o, "offset " + std::to_string(i));
          if (v < 0 || uint64_t(v) > b || (i == 0 && v != 0) ||
              (i > 0 && uint64_t(v) < offsets[i - 1]))
            lx.fail(o.line, "offset " + std::to_string(i) + " (" + std::to_string(v) +
                                ") must be non-decreasing from 0 to the connectivity size " +
                                std::to_string(b));
          offsets[i] = uint64_t(v);
        }
        if (offsets.back() != b)
          lx.fail(k.line, "the last offset (" + std::to_string(offsets.back()) +
                              ") is not the connectivity size " + std::to_string(b));
        const Tok c = lx.next("CONNECTIVITY");
        if (!iequals(c.text, "CONNECTIVITY"))
          lx.fail(c.line, "expected CONNECTIVITY, found " + quoted(c.text));
        lx.next("the connectivity type");
        connectivity.resize(b);
        for (uint64_t i = 0; i < b; ++i)
          connectivity[i] = next_index(lx, What("point", "connectivity entry", i), 0, nv);
      } else {
        // Legacy: per cell, its point count then its points; b numbers in all.
        if (a > b)
          lx.fail(k.line,
                  "the cell list size " + std::to_string(b) + " is less than the number of cells");
        offsets.resize(a + 1);
        connectivity.reserve(b - a);
        uint64_t used = 0;
        for (uint64_t i = 0; i < a; ++i) {
          const What count("point count", "cell", i);
          const Tok c = next_of(lx, count);
          const int64_t np = to_int(lx, c, count);
          if (np < 0 || uint64_t(np) + 1 > b - used)
            lx.fail(c.line, "the " + count.str() + " (" + std::to_string(np) +
                                ") overflows the cell list size " + std::to_string(b));
          used += uint64_t(np) + 1;
          offsets[i] = connectivity.size();
          for (int64_t j = 0; j < np; ++j)
            connectivity.push_back(next_index(lx, What("point", "cell", i), 0, nv));
        }
        offsets[a] = connectivity.size();
        if (used != b)
          lx.fail(k.line, "the cell list size " + std::to_string(b) +
                              " does not match the cells (" + std::to_string(used) + " numbers)");
      }
    } else if (iequals(k.text, "CELL_TYPES")) {
      if (!cells) lx.fail(k.line, "CELL_TYPES before CELLS");
      if (types) lx.fail(k.line, "a second CELL_TYPES section");
      types = true;
      const Tok nt = lx.next("the number of cell types");
      const uint64_t n = to_count(lx, nt, "number of cell types", 2);
      if (n + 1 != offsets.size())
        lx.fail(nt.line, "CELL_TYPES lists " + std::to_string(n) + " cells, CELLS " +
                             std::to_string(offsets.size() - 1));
      for (uint64_t i = 0; i < n; ++i) {
        const What type_what("type", "cell", i);
        const Tok c = next_of(lx, type_what);
        const int64_t type = to_int(lx, c, type_what);
        if (type != 10) continue;  // not a tetrahedron: skipped
        const uint64_t np = offsets[i + 1] - offsets[i];
        if (np != 4)
          lx.fail(c.line, "cell " + std::to_string(i) + " is a tetrahedron (type 10) with " +
                              std::to_string(np) + " points");
        for (uint64_t j = 0; j < 4; ++j) m.tets.push_back(connectivity[offsets[i] + j]);
      }
    } else {
      lx.fail(k.line,
              "unexpected " + quoted(k.text) + " (expected POINTS, CELLS, CELL_TYPES or data)");
    }
  }
  if (!points) lx.fail_eof("POINTS");
  if (cells && !types) lx.fail_eof("CELL_TYPES");
  return m;
}

// ---------------------------------------------------------------------------
// Gmsh .msh, ASCII, 2.2 or 4.1: line oriented.

struct GmshNodes {
  std::unordered_map<uint64_t, uint32_t> index;  // node tag -> vertex
  uint32_t find(const Lexer& lx, const Tok& t, const What& what) const {
    const int64_t tag = to_int(lx, t, what);
    auto it = tag > 0 ? index.find(uint64_t(tag)) : index.end();
    if (it == index.end())
      lx.fail(t.line, what.str() + ": node tag " + std::to_string(tag) + " is not in $Nodes");
    return it->second;
  }
  void add(const Lexer& lx, const Tok& t, uint32_t v) {
    const int64_t tag = to_int(lx, t, "node tag");
    if (tag <= 0) lx.fail(t.line, "node tag " + std::to_string(tag) + " (tags are positive)");
    if (!index.emplace(uint64_t(tag), v).second)
      lx.fail(t.line, "node tag " + std::to_string(tag) + " appears twice");
  }
};

// The next line's tokens, of exactly n (or at least n if at_least) tokens.
void gmsh_line(Lexer& lx, std::vector<Tok>& l, size_t n, std::string_view what,
               bool at_least = false) {
  if (!lx.next_line(l)) lx.fail_eof(std::string(what));
  if (l.size() < n || (!at_least && l.size() != n))
    lx.fail(l[0].line, "expected " + std::string(at_least ? "at least " : "") + std::to_string(n) +
                           " numbers for " + std::string(what) + ", found " +
                           std::to_string(l.size()));
}

void expect_end(Lexer& lx, std::vector<Tok>& l, const char* section) {
  const std::string end = std::string("$End") + section;
  if (!lx.next_line(l)) lx.fail_eof(end);
  if (l.size() != 1 || l[0].text != end)
    lx.fail(l[0].line, "expected " + end + ", found " + quoted(l[0].text));
}

TetMesh read_gmsh(const std::string& text, const std::string& name) {
  Lexer lx(text, name, '\0');
  TetMesh m;
  std::vector<Tok> l;
  if (!lx.next_line(l) || l[0].text != "$MeshFormat")
    lx.fail(l.empty() ? 1 : l[0].line, "not a Gmsh file (expected $MeshFormat)");
  gmsh_line(lx, l, 3, "the format line (version, file type, data size)");
  const std::string_view version = l[0].text;
  const bool v2 = version == "2" || version == "2.0" || version == "2.1" || version == "2.2";
  const bool v41 = version == "4.1";
  if (!v2 && !v41)
    lx.fail(l[0].line, "MSH version " + std::string(version) + " cannot be read (4.1 or 2.2)");
  if (l[1].text != "0") lx.fail(l[1].line, "binary MSH files cannot be read (ASCII only)");
  expect_end(lx, l, "MeshFormat");

  // 4.1 entities: the first physical tag of each surface and volume.
  std::unordered_map<uint64_t, int> physical[4];
  GmshNodes nodes;
  bool have_nodes = false, have_elements = false;
  while (lx.next_line(l)) {
    const Tok head = l[0];
    if (head.text.empty() || head.text[0] != '$' || l.size() != 1)
      lx.fail(head.line, "expected a section ($Nodes, $Elements, ...), found " + quoted(head.text));
    const std::string section(head.text.substr(1));
    if (v41 && section == "Entities") {
      gmsh_line(lx, l, 4, "the entity counts");
      uint64_t count[4];
      for (int d = 0; d < 4; ++d) count[d] = to_count(lx, l[d], "number of entities", 8);
      for (int d = 0; d < 4; ++d)
        for (uint64_t e = 0; e < count[d]; ++e) {
          const std::string what = "an entity of dimension " + std::to_string(d);
          const size_t fixed = d == 0 ? 4 : 7;  // tag, point or box
          gmsh_line(lx, l, fixed + 1 + (d > 0), what, true);
          const int64_t tag = to_int(lx, l[0], "entity tag");
          for (size_t c = 1; c < fixed; ++c) to_real(lx, l[c], "entity coordinate");
          const uint64_t np = to_count(lx, l[fixed], "number of physical tags", 1);
          if (l.size() < fixed + 1 + np + (d > 0))
            lx.fail(l[0].line, "the entity lists fewer physical tags than " + std::to_string(np));
          int phys = 0;
          for (uint64_t p = 0; p < np; ++p) {
            const int r = to_ref(lx, l[fixed + 1 + p], "physical tag");
            if (p == 0) phys = r;
          }
          if (d > 0) {
            const size_t at = fixed + 1 + np;
            const uint64_t nb = to_count(lx, l[at], "number of bounding entities", 1);
            if (l.size() != at + 1 + nb)
              lx.fail(l[0].line, "the entity has " + std::to_string(l.size() - at - 1) +
                                     " bounding entities, not " + std::to_string(nb));
            for (uint64_t b = 0; b < nb; ++b) to_int(lx, l[at + 1 + b], "bounding entity tag");
          } else if (l.size() != fixed + 1 + np) {
            lx.fail(l[0].line, "extra numbers after the point entity's physical tags");
          }
          physical[d][uint64_t(tag)] = phys;
        }
      expect_end(lx, l, "Entities");
    } else if (section == "Nodes") {
      if (have_nodes) lx.fail(head.line, "a second $Nodes section");
      have_nodes = true;
      if (v2) {
        gmsh_line(lx, l, 1, "the number of nodes");
        const uint64_t n = to_count(lx, l[0], "number of nodes", 8);
        m.points.resize(3 * n);
        nodes.index.reserve(n);
        for (uint64_t i = 0; i < n; ++i) {
          gmsh_line(lx, l, 4, "a node (tag x y z)");
          nodes.add(lx, l[0], uint32_t(i));
          for (int c = 0; c < 3; ++c)
            m.points[3 * i + c] = to_real(lx, l[1 + c], What(kAxis[c], "node", l[0].text));
        }
      } else {
        gmsh_line(lx, l, 4, "the node counts (blocks, nodes, min tag, max tag)");
        const uint64_t blocks = to_count(lx, l[0], "number of node blocks", 8);
        const Tok total_tok = l[1];
        const uint64_t total = to_count(lx, l[1], "number of nodes", 8);
        m.points.reserve(3 * total);
        nodes.index.reserve(total);
        for (uint64_t b = 0; b < blocks; ++b) {
          gmsh_line(lx, l, 4, "a node block header (entity dim, entity tag, parametric, count)");
          const int64_t dim = to_int(lx, l[0], "entity dimension");
          if (dim < 0 || dim > 3)
            lx.fail(l[0].line, "entity dimension " + std::to_string(dim) + " (0 to 3)");
          const int64_t param = to_int(lx, l[2], "parametric flag");
          if (param != 0 && param != 1)
            lx.fail(l[2].line, "parametric flag " + std::to_string(param) + " (0 or 1)");
          const uint64_t n = to_count(lx, l[3], "number of nodes in the block", 8);
          const size_t first = m.num_vertices();
          if (first + n > total)
            lx.fail(l[3].line, "the node blocks hold more nodes than the " + std::to_string(total) +
                                   " announced");
          for (uint64_t i = 0; i < n; ++i) {
            gmsh_line(lx, l, 1, "a node tag");
            nodes.add(lx, l[0], uint32_t(first + i));
          }
          const size_t coords = 3 + (param ? size_t(dim) : 0);
          for (uint64_t i = 0; i < n; ++i) {
            gmsh_line(lx, l, coords, "node coordinates");
            for (int c = 0; c < 3; ++c)
              m.points.push_back(to_real(lx, l[c], What(kAxis[c], "node", first + i + 1)));
            for (size_t c = 3; c < coords; ++c) to_real(lx, l[c], "parametric coordinate");
          }
        }
        if (m.num_vertices() != total)
          lx.fail(total_tok.line, "the node blocks hold " + std::to_string(m.num_vertices()) +
                                      " nodes, not " + std::to_string(total));
      }
      expect_end(lx, l, "Nodes");
    } else if (section == "Elements") {
      if (!have_nodes) lx.fail(head.line, "$Elements before $Nodes");
      if (have_elements) lx.fail(head.line, "a second $Elements section");
      have_elements = true;
      // One element: its nodes from l[first..], of type 4 (tet) or 2 (triangle).
      auto add = [&](int64_t type, size_t first, int ref) {
        const size_t want = type == 4 ? 4 : 3;
        if (l.size() - first != want)
          lx.fail(l[0].line, "element " + std::string(l[0].text) + " of type " +
                                 std::to_string(type) + " has " + std::to_string(l.size() - first) +
                                 " nodes, not " + std::to_string(want));
        std::vector<uint32_t>& out = type == 4 ? m.tets : m.triangles;
        for (size_t c = 0; c < want; ++c)
          out.push_back(nodes.find(lx, l[first + c], What("node", "element", l[0].text)));
        (type == 4 ? m.tet_refs : m.triangle_refs).push_back(ref);
      };
      if (v2) {
        gmsh_line(lx, l, 1, "the number of elements");
        const uint64_t n =
            to_count(lx, l[0], "number of elements", 8, std::numeric_limits<uint64_t>::max());
        for (uint64_t i = 0; i < n; ++i) {
          gmsh_line(lx, l, 3, "an element (tag, type, tag count, tags, nodes)", true);
          to_int(lx, l[0], "element tag");
          const int64_t type = to_int(lx, l[1], What("type", "element", l[0].text));
          const uint64_t ntags =
              to_count(lx, l[2], What("number of tags", "element", l[0].text), 1);
          if (ntags > l.size() - 3)
            lx.fail(l[2].line, "element " + std::string(l[0].text) + " lists fewer tags than " +
                                   std::to_string(ntags));
          if (type != 4 && type != 2) continue;  // other element types are skipped
          const int ref =
              ntags > 0 ? to_ref(lx, l[3], What("physical tag", "element", l[0].text)) : 0;
          add(type, 3 + ntags, ref);
        }
      } else {
        gmsh_line(lx, l, 4, "the element counts (blocks, elements, min tag, max tag)");
        const uint64_t blocks = to_count(lx, l[0], "number of element blocks", 8);
        const Tok total_tok = l[1];
        const uint64_t total =
            to_count(lx, l[1], "number of elements", 4, std::numeric_limits<uint64_t>::max());
        uint64_t seen = 0;
        for (uint64_t b = 0; b < blocks; ++b) {
          gmsh_line(lx, l, 4, "an element block header (entity dim, entity tag, type, count)");
          const int64_t dim = to_int(lx, l[0], "entity dimension");
          if (dim < 0 || dim > 3)
            lx.fail(l[0].line, "entity dimension " + std::to_string(dim) + " (0 to 3)");
          const int64_t tag = to_int(lx, l[1], "entity tag");
          const int64_t type = to_int(lx, l[2], "element type");
          const uint64_t n = to_count(lx, l[3], "number of elements in the block", 4);
          seen += n;
          if (seen > total)
            lx.fail(l[3].line, "the element blocks hold more elements than the " +
                                   std::to_string(total) + " announced");
          const auto it = physical[dim].find(uint64_t(tag));
          const int ref = it == physical[dim].end() ? 0 : it->second;
          for (uint64_t i = 0; i < n; ++i) {
            gmsh_line(lx, l, 2, "an element (tag, nodes)", true);
            to_int(lx, l[0], "element tag");
            if (type == 4 || type == 2) add(type, 1, ref);
          }
        }
        if (seen != total)
          lx.fail(total_tok.line, "the element blocks hold " + std::to_string(seen) +
                                      " elements, not " + std::to_string(total));
      }
      expect_end(lx, l, "Elements");
    } else {
      // Another section ($PhysicalNames, $Periodic, $NodeData, ...): skipped.
      const std::string end = "$End" + section;
      for (;;) {
        if (!lx.next_line(l))
          lx.fail_eof(end + " (the end of the section opened on line " + std::to_string(head.line) +
                      ")");
        if (l[0].text == end) break;
      }
    }
  }
  if (!have_nodes) lx.fail_eof("a $Nodes section");
  finish(m);
  return m;
}

// ---------------------------------------------------------------------------
// TetGen .node / .ele / .face: line oriented, '#' comments.

TetMesh read_tetgen(const std::string& node_text, const std::string& node_name,
                    const std::string& ele_text, const std::string& ele_name,
                    const std::string& face_text, const std::string& face_name) {
  TetMesh m;
  std::vector<Tok> l;
  int64_t base = 0;
  {
    Lexer lx(node_text, node_name, '#');
    if (!lx.next_line(l))
      lx.fail_eof("the header (points, dimension, attributes, boundary markers)");
    if (l.size() < 2 || l.size() > 4)
      lx.fail(l[0].line,
              "expected the header \"points dimension [attributes [boundary markers]]\"");
    const uint64_t n = to_count(lx, l[0], "number of points", 8);
    const int64_t dim = to_int(lx, l[1], "dimension");
    if (dim != 3)
      lx.fail(l[1].line, "dimension " + std::to_string(dim) + ": only 3D points can be read");
    const uint64_t attrs = l.size() > 2 ? to_count(lx, l[2], "number of attributes", 1, 1000) : 0;
    const int64_t markers = l.size() > 3 ? to_int(lx, l[3], "boundary marker flag") : 0;
    if (markers != 0 && markers != 1)
      lx.fail(l[3].line, "boundary marker flag " + std::to_string(markers) + " (0 or 1)");
    const size_t columns = 4 + attrs + size_t(markers);
    m.points.resize(3 * n);
    for (uint64_t i = 0; i < n; ++i) {
      if (!lx.next_line(l))
        lx.fail_eof("point " + std::to_string(i + 1) + " of " + std::to_string(n));
      if (l.size() != columns)
        lx.fail(l[0].line, "expected " + std::to_string(columns) + " numbers for a point, found " +
                               std::to_string(l.size()));
      const int64_t index = to_int(lx, l[0], "point index");
      if (i == 0) {
        if (index != 0 && index != 1)
          lx.fail(l[0].line, "the first point index is " + std::to_string(index) + " (0 or 1)");
        base = index;
      } else if (index != base + int64_t(i)) {
        lx.fail(l[0].line, "point index " + std::to_string(index) + ", expected " +
                               std::to_string(base + int64_t(i)));
      }
      for (int c = 0; c < 3; ++c)
        m.points[3 * i + c] = to_real(lx, l[1 + c], What(kAxis[c], "point", l[0].text));
      for (size_t c = 4; c < columns; ++c)
        to_real(lx, l[c], "attribute of point " + std::to_string(index));
    }
  }
  const size_t nv = m.num_vertices();
  {
    Lexer lx(ele_text, ele_name, '#');
    if (!lx.next_line(l)) lx.fail_eof("the header (tetrahedra, nodes per tetrahedron, attributes)");
    if (l.size() < 2 || l.size() > 3)
      lx.fail(l[0].line, "expected the header \"tetrahedra nodes-per-tetrahedron [attributes]\"");
    const uint64_t n = to_count(lx, l[0], "number of tetrahedra", 10);
    const int64_t per = to_int(lx, l[1], "nodes per tetrahedron");
    if (per != 4 && per != 10)
      lx.fail(l[1].line, std::to_string(per) + " nodes per tetrahedron (4 or 10)");
    const uint64_t attrs = l.size() > 2 ? to_count(lx, l[2], "number of attributes", 1, 1000) : 0;
    const size_t columns = 1 + size_t(per) + attrs;
    m.tets.resize(4 * n);
    if (attrs) m.tet_refs.resize(n);
    for (uint64_t i = 0; i < n; ++i) {
      if (!lx.next_line(l))
        lx.fail_eof("tetrahedron " + std::to_string(i + 1) + " of " + std::to_string(n));
      if (l.size() < columns)
        lx.fail(l[0].line, "expected " + std::to_string(columns) +
                               " numbers for a tetrahedron, found " + std::to_string(l.size()));
      to_int(lx, l[0], "tetrahedron index");
      for (int c = 0; c < per; ++c) {
        const uint32_t v =
            to_index(lx, l[1 + c], What("vertex", "tetrahedron", l[0].text), base, nv);
        if (c < 4) m.tets[4 * i + c] = v;  // the corners; the rest are edge midpoints
      }
      if (attrs) {
        const Tok& a = l[1 + size_t(per)];
        const double r = to_real(lx, a, What("region attribute", "tetrahedron", l[0].text));
        if (r != std::floor(r) || std::fabs(r) > double(std::numeric_limits<int>::max()))
          lx.fail(a.line, "the region attribute of tetrahedron " + std::string(l[0].text) +
                              " is not an integer (" + quoted(a.text) + ")");
        m.tet_refs[i] = int(r);
      }
    }
  }
  if (!face_text.empty()) {
    Lexer lx(face_text, face_name, '#');
    if (lx.next_line(l)) {
      if (l.size() < 1 || l.size() > 2)
        lx.fail(l[0].line, "expected the header \"faces [boundary markers]\"");
      const uint64_t n = to_count(lx, l[0], "number of faces", 8);
      const int64_t markers = l.size() > 1 ? to_int(lx, l[1], "boundary marker flag") : 0;
      if (markers != 0 && markers != 1)
        lx.fail(l[1].line, "boundary marker flag " + std::to_string(markers) + " (0 or 1)");
      const size_t columns = 4 + size_t(markers);
      m.triangles.resize(3 * n);
      if (markers) m.triangle_refs.resize(n);
      for (uint64_t i = 0; i < n; ++i) {
        if (!lx.next_line(l))
          lx.fail_eof("face " + std::to_string(i + 1) + " of " + std::to_string(n));
        if (l.size() < columns)
          lx.fail(l[0].line, "expected " + std::to_string(columns) + " numbers for a face, found " +
                                 std::to_string(l.size()));
        to_int(lx, l[0], "face index");
        for (int c = 0; c < 3; ++c)
          m.triangles[3 * i + c] =
              to_index(lx, l[1 + c], What("vertex", "face", l[0].text), base, nv);
        if (markers)
          m.triangle_refs[i] = to_ref(lx, l[4], What("boundary marker", "face", l[0].text));
      }
    }
  }
  finish(m);
  return m;
}

std::string lower_extension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot);
  for (char& c : e) c = text_scan::lower(c);
  return e;
}

// The bytes of a file; Error(CannotOpen) when it cannot be read.
std::string file_bytes(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) {
    const int e = errno;
    throw Error(Error::Code::CannotOpen, "cannot open " + path + ": " + std::strerror(e));
  }
  std::string data;
  char buf[1 << 16];
  for (;;) {
    const size_t got = std::fread(buf, 1, sizeof buf, f.get());
    data.append(buf, got);
    if (got < sizeof buf) break;
  }
  if (std::ferror(f.get())) {
    const int e = errno;
    throw Error(Error::Code::CannotOpen, "cannot read " + path + ": " + std::strerror(e));
  }
  return data;
}

}  // namespace io_read_mesh_detail

MeshFormat mesh_format_from_path(const std::string& path) {
  const std::string ext = io_read_mesh_detail::lower_extension(path);
  if (ext == ".mesh") return MeshFormat::Medit;
  if (ext == ".vtk") return MeshFormat::Vtk;
  if (ext == ".msh") return MeshFormat::Msh;
  if (ext == ".ele" || ext == ".node") return MeshFormat::TetGen;
  throw Error(Error::Code::Usage,
              "unknown mesh format for " + path +
                  " (known extensions: .mesh, .vtk, .msh, .ele or .node for TetGen)");
}

TetMesh read_mesh_text(const std::string& text, const std::string& name, MeshFormat format) {
  using namespace io_read_mesh_detail;
  switch (format) {
    case MeshFormat::Medit:
      return read_medit(text, name);
    case MeshFormat::Vtk:
      return read_vtk(text, name);
    case MeshFormat::Msh:
      return read_gmsh(text, name);
    case MeshFormat::TetGen:
      throw Error(Error::Code::Usage,
                  "read_mesh_text: TetGen meshes span several files (use read_tetgen_text)");
  }
  throw Error(Error::Code::Internal, "read_mesh_text: unknown format");
}

TetMesh read_tetgen_text(const std::string& node_text, const std::string& node_name,
                         const std::string& ele_text, const std::string& ele_name,
                         const std::string& face_text, const std::string& face_name) {
  return io_read_mesh_detail::read_tetgen(node_text, node_name, ele_text, ele_name, face_text,
                                          face_name);
}

TetMesh read_mesh(const std::string& path) {
  using namespace io_read_mesh_detail;
  const MeshFormat format = mesh_format_from_path(path);
  if (format != MeshFormat::TetGen) return read_mesh_text(file_bytes(path), path, format);
  const std::string base = path.substr(0, path.size() - lower_extension(path).size());
  const std::string node = base + ".node", ele = base + ".ele", face = base + ".face";
  const std::string node_text = file_bytes(node), ele_text = file_bytes(ele);
  std::error_code ec;
  const std::string face_text =
      std::filesystem::exists(face, ec) ? file_bytes(face) : std::string();
  return read_tetgen_text(node_text, node, ele_text, ele, face_text, face);
}

}  // namespace vtm
