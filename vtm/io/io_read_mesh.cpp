// Compiled as part of vtm.cpp. Readers of tetrahedral meshes (io_read_mesh.h):
// Medit .mesh, VTK legacy .vtk, Gmsh .msh 4.1 and 2.2, TetGen
// .node/.ele/.face, all ASCII (VTK XML .vtu: io_read_vtu.cpp).
//
// The whole file is read into memory and parsed with std::from_chars. Every
// count read from a file is checked against the bytes that remain before
// anything is reserved from it, every index against the vertices read, so a
// malformed file ends in Error(BadInput) "file:line: problem", never in a
// crash, a hang or a huge allocation. Meshes are only read here; check_mesh
// (quality.h) judges them.
#include "io_read_mesh.h"
#include "text_scan.h"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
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
using text_scan::lower_extension;
using text_scan::quoted;
using text_scan::read_file_bytes;
using text_scan::Token;
// What the value helpers below need of a cursor: its messages.
using Cursor = text_scan::TextCursor;

// The shared cursor as the mesh readers use it: the whole text after a
// byte order mark, line 1 first, refused when it holds a NUL byte;
// messages about its end name its last line.
class Lexer : public text_scan::TextCursor {
 public:
  Lexer(const std::string& text, const std::string& name, char comment)
      : TextCursor(text, text_scan::bom_length(text), 1, name, {comment}) {
    // Text formats only: a NUL byte means a binary file.
    if (const size_t line = line_of_nul())
      fail(line, "binary data (a NUL byte): only ASCII files can be read");
  }

  [[noreturn]] void fail_eof(const std::string& expected) const {
    fail(end_line(), "unexpected end of file: expected " + expected);
  }

  // The next token on any line; fails at the end of the text.
  Token next(std::string_view expected) {
    if (!skip_space()) fail_eof(std::string(expected));
    return token();
  }
  // The next token without consuming it (text empty at the end).
  Token peek() {
    if (!skip_space()) return {};
    return {peek_token(), line()};
  }
};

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
double to_real(const Cursor& lx, const Token& t, const What& what) {
  double v = 0;
  std::errc ec{};
  if (text_scan::parse_token(t.text, v, &ec)) {
    if (std::isfinite(v)) return v;
    lx.fail(t.line, "the " + what.str() + " is not a finite number (" + quoted(t.text) + ")");
  }
  if (ec == std::errc::result_out_of_range)
    lx.fail(t.line, "the " + what.str() + " " + quoted(t.text) +
                        " is out of the range of double precision");
  lx.fail_number(t.line, what.str(), t.text);
}

// A token as an integer.
int64_t to_int(const Cursor& lx, const Token& t, const What& what) {
  int64_t v = 0;
  std::errc ec{};
  if (text_scan::parse_token(t.text, v, &ec)) return v;
  lx.fail_integer(t.line, what.str(), t.text, ec);
}

// A ref (an int).
int to_ref(const Cursor& lx, const Token& t, const What& what) {
  const int64_t v = to_int(lx, t, what);
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
    lx.fail_integer(t.line, what.str(), t.text, std::errc::result_out_of_range);
  return int(v);
}

// A ref written as a number that must be an integer ("3" or "3.0": TetGen
// attributes and floating-point ref arrays hold them so).
int to_integral_ref(const Cursor& lx, const Token& t, const What& what) {
  const double r = to_real(lx, t, what);
  if (r != std::floor(r) || std::fabs(r) > double(std::numeric_limits<int>::max()))
    lx.fail(t.line, "the " + what.str() + " is not an integer (" + quoted(t.text) + ")");
  return int(r);
}

// A count of items that need at least min_bytes each in the rest of the
// file, so nothing large is reserved from a count the file cannot hold.
uint64_t to_count(const Cursor& lx, const Token& t, const What& what, size_t min_bytes,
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
uint32_t to_index(const Cursor& lx, const Token& t, const What& what, int64_t base, size_t nv) {
  const int64_t v = to_int(lx, t, what);
  if (v < base || v - base >= int64_t(nv))
    lx.fail(t.line, what.str() + ": index " + std::to_string(v) + " is out of range (" +
                        (nv ? std::to_string(base) + ".." + std::to_string(base + int64_t(nv) - 1)
                            : std::string("there are no vertices")) +
                        ")");
  return uint32_t(v - base);
}

// The same on the next token of any line.
Token next_of(Lexer& lx, const What& what) {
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
  Token t = lx.next("MeshVersionFormatted");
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
    const Token k = lx.next("a keyword");
    if (!is_keyword(k.text))
      lx.fail(k.line, "expected a keyword (Vertices, Triangles, Tetrahedra, End, ...), found " +
                          quoted(k.text));
    if (iequals(k.text, "End")) break;
    if (iequals(k.text, "Dimension")) {
      const Token d = lx.next("the dimension");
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
      for (Token p = lx.peek(); !p.text.empty() && !is_keyword(p.text); p = lx.peek()) lx.next("");
    }
  }
  if (!vertices) lx.fail_eof("a Vertices section");
  finish(m);
  return m;
}

// ---------------------------------------------------------------------------
// VTK legacy (ASCII UNSTRUCTURED_GRID).

// The first lines up to "DATASET UNSTRUCTURED_GRID".
void read_vtk_header(Lexer& lx) {
  const std::string_view head = lx.raw_line();
  if (head.size() < 5 || head[0] != '#' || head.find("vtk") == std::string_view::npos)
    lx.fail(1, "not a VTK legacy file (the first line must be \"# vtk DataFile Version x.x\")");
  lx.raw_line();  // the title
  const Token format = lx.next("ASCII or BINARY");
  if (iequals(format.text, "BINARY"))
    lx.fail(format.line, "binary VTK files cannot be read (ASCII only)");
  if (!iequals(format.text, "ASCII"))
    lx.fail(format.line, "expected ASCII, found " + quoted(format.text));
  Token t = lx.next("DATASET");
  if (!iequals(t.text, "DATASET")) lx.fail(t.line, "expected DATASET, found " + quoted(t.text));
  t = lx.next("the dataset type");
  if (!iequals(t.text, "UNSTRUCTURED_GRID"))
    lx.fail(t.line, "DATASET " + std::string(t.text) + ": only UNSTRUCTURED_GRID can be read");
}

// Skips the values of a FIELD block whose keyword is at.
void skip_vtk_field(Lexer& lx, const Token& at) {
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
}

// Skips a METADATA block: up to a blank line (VTK 9 writes INFORMATION /
// COMPONENT_NAMES).
void skip_vtk_metadata(Lexer& lx) {
  lx.raw_line();
  for (;;) {
    const std::string_view l = lx.raw_line();
    bool blank = true;
    for (char c : l) blank = blank && text_scan::TextCursor::is_blank(c);
    if (blank) break;
  }
}

// The cells of CELLS: cell i is connectivity[offsets[i] .. offsets[i+1]).
struct VtkCells {
  std::vector<uint64_t> offsets;
  std::vector<uint32_t> connectivity;
  size_t count() const { return offsets.size() - 1; }
};

// VTK 5.x, after "CELLS a b" (keyword k): a offsets, then b connectivity
// entries.
void read_vtk_offsets(Lexer& lx, const Token& k, uint64_t a, uint64_t b, size_t nv,
                      VtkCells& cells) {
  lx.next("OFFSETS");
  lx.next("the offsets type");
  if (a == 0) lx.fail(k.line, "CELLS with OFFSETS must list at least one offset");
  std::vector<uint64_t>& offsets = cells.offsets;
  offsets.resize(a);
  for (uint64_t i = 0; i < a; ++i) {
    const Token o = lx.next("an offset");
    const int64_t v = to_int(lx, o, "offset " + std::to_string(i));
    if (v < 0 || uint64_t(v) > b || (i == 0 && v != 0) || (i > 0 && uint64_t(v) < offsets[i - 1]))
      lx.fail(o.line, "offset " + std::to_string(i) + " (" + std::to_string(v) +
                          ") must be non-decreasing from 0 to the connectivity size " +
                          std::to_string(b));
    offsets[i] = uint64_t(v);
  }
  if (offsets.back() != b)
    lx.fail(k.line, "the last offset (" + std::to_string(offsets.back()) +
                        ") is not the connectivity size " + std::to_string(b));
  const Token c = lx.next("CONNECTIVITY");
  if (!iequals(c.text, "CONNECTIVITY"))
    lx.fail(c.line, "expected CONNECTIVITY, found " + quoted(c.text));
  lx.next("the connectivity type");
  cells.connectivity.resize(b);
  for (uint64_t i = 0; i < b; ++i)
    cells.connectivity[i] = next_index(lx, What("point", "connectivity entry", i), 0, nv);
}

// Legacy, after "CELLS a b" (keyword k): per cell, its point count then its
// points; b numbers in all.
void read_vtk_cell_list(Lexer& lx, const Token& k, uint64_t a, uint64_t b, size_t nv,
                        VtkCells& cells) {
  if (a > b)
    lx.fail(k.line,
            "the cell list size " + std::to_string(b) + " is less than the number of cells");
  cells.offsets.resize(a + 1);
  cells.connectivity.reserve(b - a);
  uint64_t used = 0;
  for (uint64_t i = 0; i < a; ++i) {
    const What count("point count", "cell", i);
    const Token c = next_of(lx, count);
    const int64_t np = to_int(lx, c, count);
    if (np < 0 || uint64_t(np) + 1 > b - used)
      lx.fail(c.line, "the " + count.str() + " (" + std::to_string(np) +
                          ") overflows the cell list size " + std::to_string(b));
    used += uint64_t(np) + 1;
    cells.offsets[i] = cells.connectivity.size();
    for (int64_t j = 0; j < np; ++j)
      cells.connectivity.push_back(next_index(lx, What("point", "cell", i), 0, nv));
  }
  cells.offsets[a] = cells.connectivity.size();
  if (used != b)
    lx.fail(k.line, "the cell list size " + std::to_string(b) + " does not match the cells (" +
                        std::to_string(used) + " numbers)");
}

// After CELL_TYPES: the types of the cells; those of type 10 are the tets,
// those of type 5 the triangles. kept receives, per tet and then per
// triangle, the cell it is.
void read_vtk_cell_types(Lexer& lx, const VtkCells& cells, TetMesh& m,
                         std::vector<uint64_t>& tet_cells, std::vector<uint64_t>& tri_cells) {
  const Token nt = lx.next("the number of cell types");
  const uint64_t n = to_count(lx, nt, "number of cell types", 2);
  if (n != cells.count())
    lx.fail(nt.line, "CELL_TYPES lists " + std::to_string(n) + " cells, CELLS " +
                         std::to_string(cells.count()));
  for (uint64_t i = 0; i < n; ++i) {
    const What type_what("type", "cell", i);
    const Token c = next_of(lx, type_what);
    const int64_t type = to_int(lx, c, type_what);
    if (type != 10 && type != 5) continue;  // not a tetrahedron or a triangle: skipped
    const uint64_t np = cells.offsets[i + 1] - cells.offsets[i], want = type == 10 ? 4 : 3;
    if (np != want)
      lx.fail(c.line, "cell " + std::to_string(i) + " is a " +
                          (type == 10 ? "tetrahedron (type 10)" : "triangle (type 5)") + " with " +
                          std::to_string(np) + " points");
    std::vector<uint32_t>& out = type == 10 ? m.tets : m.triangles;
    for (uint64_t j = 0; j < want; ++j) out.push_back(cells.connectivity[cells.offsets[i] + j]);
    (type == 10 ? tet_cells : tri_cells).push_back(i);
  }
}

// The names of the cell data arrays read as refs (.vtk and .vtu).
bool is_ref_name(std::string_view n) {
  return n == "region" || n == "ref" || n == "medit:ref" || n == "gmsh:physical";
}

// Reads (into refs, unless already read) or skips the values of a cell
// data array: count tuples of comps components. It gives the refs when it
// is the first of one component and n (the cells') tuples named as refs.
void read_vtk_cell_array(Lexer& lx, std::string_view name, uint64_t comps, uint64_t count,
                         uint64_t n, std::vector<int>& refs, bool& have_refs) {
  const bool take = !have_refs && comps == 1 && count == n && is_ref_name(name);
  // Small arrays are left to the parse, which names the place the file ends.
  if (comps && count > 1024 && count > lx.remaining() / (2 * comps))
    lx.fail(lx.line(),
            "the cell data array " + quoted(name) + " does not fit in the rest of the file");
  if (take) refs.reserve(n);
  for (uint64_t i = 0; i < comps * count; ++i) {
    const What what(name, "cell", i);
    const Token t = next_of(lx, what);
    if (take) refs.push_back(to_integral_ref(lx, t, what));
  }
  have_refs = have_refs || take;
}

// After "CELL_DATA n": the arrays up to POINT_DATA or the end. The first
// one named region, ref, medit:ref or gmsh:physical (SCALARS with one
// component, or a FIELD array) gives the refs of the cells; the others are
// skipped (SCALARS and FIELD arrays by their sizes, other attributes up to
// the next keyword).
void read_vtk_cell_data(Lexer& lx, uint64_t n, std::vector<int>& refs, bool& have_refs) {
  for (;;) {
    const Token k = lx.peek();
    if (k.text.empty() || iequals(k.text, "POINT_DATA") || iequals(k.text, "CELL_DATA")) return;
    lx.next("");
    if (iequals(k.text, "SCALARS")) {
      const Token name = lx.next("the array name");
      lx.next("the array type");
      uint64_t comps = 1;
      if (!iequals(lx.peek().text, "LOOKUP_TABLE")) {
        const Token c = lx.peek();
        if (!c.text.empty() && c.text[0] >= '0' && c.text[0] <= '9') {
          lx.next("");
          comps = to_count(lx, c, "number of components", 1, 4);
        }
      }
      if (iequals(lx.peek().text, "LOOKUP_TABLE")) {
        lx.next("");
        lx.next("the lookup table name");
      }
      read_vtk_cell_array(lx, name.text, comps, n, n, refs, have_refs);
    } else if (iequals(k.text, "FIELD")) {
      lx.next("the field name");
      const uint64_t arrays = next_count(lx, "number of arrays", 8);
      for (uint64_t a = 0; a < arrays; ++a) {
        const Token name = lx.next("an array name");
        const uint64_t comps = next_count(lx, "number of components", 2);
        const uint64_t tuples =
            next_count(lx, "number of tuples", 2, std::numeric_limits<uint64_t>::max());
        lx.next("the array type");
        read_vtk_cell_array(lx, name.text, comps, tuples, n, refs, have_refs);
        if (iequals(lx.peek().text, "METADATA")) {
          lx.next("");
          skip_vtk_metadata(lx);
        }
      }
    } else if (iequals(k.text, "METADATA")) {
      skip_vtk_metadata(lx);
    }
    // Any other token (the values of VECTORS, NORMALS, ...): skipped.
  }
}

TetMesh read_vtk(const std::string& text, const std::string& name) {
  Lexer lx(text, name, '\0');
  TetMesh m;
  read_vtk_header(lx);
  bool points = false, have_cells = false, types = false, have_refs = false;
  VtkCells cells;
  std::vector<uint64_t> tet_cells, tri_cells;
  std::vector<int> refs;
  for (;;) {
    if (!lx.skip_space()) break;
    const Token k = lx.next("a keyword");
    if (iequals(k.text, "POINT_DATA")) break;  // point data: ignored
    if (iequals(k.text, "CELL_DATA")) {
      const Token c = lx.next("the number of cells");
      const uint64_t n =
          to_count(lx, c, "number of cells", 2, std::numeric_limits<uint64_t>::max());
      if (types && n != cells.count())
        lx.fail(c.line, "CELL_DATA for " + std::to_string(n) + " cells, CELLS lists " +
                            std::to_string(cells.count()));
      read_vtk_cell_data(lx, n, refs, have_refs);
      continue;
    }
    if (iequals(k.text, "FIELD")) {
      skip_vtk_field(lx, k);
    } else if (iequals(k.text, "METADATA")) {
      skip_vtk_metadata(lx);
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
      if (have_cells) lx.fail(k.line, "a second CELLS section");
      have_cells = true;
      const uint64_t a = next_count(lx, "number of cells", 2);
      const uint64_t b =
          next_count(lx, "size of the cell list", 2, std::numeric_limits<uint64_t>::max());
      if (iequals(lx.peek().text, "OFFSETS"))
        read_vtk_offsets(lx, k, a, b, m.num_vertices(), cells);
      else
        read_vtk_cell_list(lx, k, a, b, m.num_vertices(), cells);
    } else if (iequals(k.text, "CELL_TYPES")) {
      if (!have_cells) lx.fail(k.line, "CELL_TYPES before CELLS");
      if (types) lx.fail(k.line, "a second CELL_TYPES section");
      types = true;
      read_vtk_cell_types(lx, cells, m, tet_cells, tri_cells);
    } else {
      lx.fail(k.line,
              "unexpected " + quoted(k.text) + " (expected POINTS, CELLS, CELL_TYPES or data)");
    }
  }
  if (!points) lx.fail_eof("POINTS");
  if (have_cells && !types) lx.fail_eof("CELL_TYPES");
  if (have_refs && types && refs.size() == cells.count()) {
    for (uint64_t c : tet_cells) m.tet_refs.push_back(refs[c]);
    for (uint64_t c : tri_cells) m.triangle_refs.push_back(refs[c]);
  }
  finish(m);
  return m;
}

// ---------------------------------------------------------------------------
// Gmsh .msh, ASCII, 2.2 or 4.1: line oriented.

struct GmshNodes {
  std::unordered_map<uint64_t, uint32_t> index;  // node tag -> vertex
  uint32_t find(const Lexer& lx, const Token& t, const What& what) const {
    const int64_t tag = to_int(lx, t, what);
    auto it = tag > 0 ? index.find(uint64_t(tag)) : index.end();
    if (it == index.end())
      lx.fail(t.line, what.str() + ": node tag " + std::to_string(tag) + " is not in $Nodes");
    return it->second;
  }
  void add(const Lexer& lx, const Token& t, uint32_t v) {
    const int64_t tag = to_int(lx, t, "node tag");
    if (tag <= 0) lx.fail(t.line, "node tag " + std::to_string(tag) + " (tags are positive)");
    if (!index.emplace(uint64_t(tag), v).second)
      lx.fail(t.line, "node tag " + std::to_string(tag) + " appears twice");
  }
};

// The next line's tokens, of exactly n (or at least n if at_least) tokens.
void gmsh_line(Lexer& lx, std::vector<Token>& l, size_t n, std::string_view what,
               bool at_least = false) {
  if (!lx.next_line(l)) lx.fail_eof(std::string(what));
  if (l.size() < n || (!at_least && l.size() != n))
    lx.fail(l[0].line, "expected " + std::string(at_least ? "at least " : "") + std::to_string(n) +
                           " numbers for " + std::string(what) + ", found " +
                           std::to_string(l.size()));
}

void expect_end(Lexer& lx, std::vector<Token>& l, const char* section) {
  const std::string end = std::string("$End") + section;
  if (!lx.next_line(l)) lx.fail_eof(end);
  if (l.size() != 1 || l[0].text != end)
    lx.fail(l[0].line, "expected " + end + ", found " + quoted(l[0].text));
}

// One read of a Gmsh file: the cursor, the tokens of the current line, the
// mesh so far and what the sections before tell the later ones.
class GmshReader {
 public:
  GmshReader(const std::string& text, const std::string& name) : lx_(text, name, '\0') {}

  TetMesh read() {
    read_format();
    bool have_nodes = false, have_elements = false;
    while (lx_.next_line(l_)) {
      const Token head = l_[0];
      if (head.text.empty() || head.text[0] != '$' || l_.size() != 1)
        lx_.fail(head.line,
                 "expected a section ($Nodes, $Elements, ...), found " + quoted(head.text));
      const std::string section(head.text.substr(1));
      if (!v2_ && section == "Entities") {
        read_entities();
        expect_end(lx_, l_, "Entities");
      } else if (section == "Nodes") {
        if (have_nodes) lx_.fail(head.line, "a second $Nodes section");
        have_nodes = true;
        v2_ ? read_nodes_v2() : read_nodes_v41();
        expect_end(lx_, l_, "Nodes");
      } else if (section == "Elements") {
        if (!have_nodes) lx_.fail(head.line, "$Elements before $Nodes");
        if (have_elements) lx_.fail(head.line, "a second $Elements section");
        have_elements = true;
        v2_ ? read_elements_v2() : read_elements_v41();
        expect_end(lx_, l_, "Elements");
      } else {
        // Another section ($PhysicalNames, $Periodic, $NodeData, ...): skipped.
        skip_section(section, head.line);
      }
    }
    if (!have_nodes) lx_.fail_eof("a $Nodes section");
    finish(m_);
    return std::move(m_);
  }

 private:
  // $MeshFormat: version 4.1 or 2.2 (2, 2.0, 2.1 read as 2.2), ASCII.
  void read_format() {
    if (!lx_.next_line(l_) || l_[0].text != "$MeshFormat")
      lx_.fail(l_.empty() ? 1 : l_[0].line, "not a Gmsh file (expected $MeshFormat)");
    line(3, "the format line (version, file type, data size)");
    const std::string_view version = l_[0].text;
    v2_ = version == "2" || version == "2.0" || version == "2.1" || version == "2.2";
    if (!v2_ && version != "4.1")
      lx_.fail(l_[0].line, "MSH version " + std::string(version) + " cannot be read (4.1 or 2.2)");
    if (l_[1].text != "0") lx_.fail(l_[1].line, "binary MSH files cannot be read (ASCII only)");
    expect_end(lx_, l_, "MeshFormat");
  }

  // 4.1 $Entities: the first physical tag of each entity, the ref of its
  // elements.
  void read_entities() {
    line(4, "the entity counts");
    uint64_t count[4];
    for (int d = 0; d < 4; ++d) count[d] = to_count(lx_, l_[d], "number of entities", 8);
    for (int d = 0; d < 4; ++d)
      for (uint64_t e = 0; e < count[d]; ++e) read_entity(d);
  }
  void read_entity(int d) {
    const std::string what = "an entity of dimension " + std::to_string(d);
    const size_t fixed = d == 0 ? 4 : 7;  // tag, point or box
    line(fixed + 1 + (d > 0), what, true);
    const int64_t tag = to_int(lx_, l_[0], "entity tag");
    for (size_t c = 1; c < fixed; ++c) to_real(lx_, l_[c], "entity coordinate");
    const uint64_t np = to_count(lx_, l_[fixed], "number of physical tags", 1);
    if (l_.size() < fixed + 1 + np + (d > 0))
      lx_.fail(l_[0].line, "the entity lists fewer physical tags than " + std::to_string(np));
    int phys = 0;
    for (uint64_t p = 0; p < np; ++p) {
      const int r = to_ref(lx_, l_[fixed + 1 + p], "physical tag");
      if (p == 0) phys = r;
    }
    if (d > 0) {
      const size_t at = fixed + 1 + np;
      const uint64_t nb = to_count(lx_, l_[at], "number of bounding entities", 1);
      if (l_.size() != at + 1 + nb)
        lx_.fail(l_[0].line, "the entity has " + std::to_string(l_.size() - at - 1) +
                                 " bounding entities, not " + std::to_string(nb));
      for (uint64_t b = 0; b < nb; ++b) to_int(lx_, l_[at + 1 + b], "bounding entity tag");
    } else if (l_.size() != fixed + 1 + np) {
      lx_.fail(l_[0].line, "extra numbers after the point entity's physical tags");
    }
    physical_[d][uint64_t(tag)] = phys;
  }

  // 2.2 $Nodes: the count, then a line "tag x y z" per node.
  void read_nodes_v2() {
    line(1, "the number of nodes");
    const uint64_t n = to_count(lx_, l_[0], "number of nodes", 8);
    m_.points.resize(3 * n);
    nodes_.index.reserve(n);
    for (uint64_t i = 0; i < n; ++i) {
      line(4, "a node (tag x y z)");
      nodes_.add(lx_, l_[0], uint32_t(i));
      for (int c = 0; c < 3; ++c)
        m_.points[3 * i + c] = to_real(lx_, l_[1 + c], What(kAxis[c], "node", l_[0].text));
    }
  }

  // 4.1 $Nodes: blocks of node tags, then their coordinates.
  void read_nodes_v41() {
    line(4, "the node counts (blocks, nodes, min tag, max tag)");
    const uint64_t blocks = to_count(lx_, l_[0], "number of node blocks", 8);
    const Token total_tok = l_[1];
    const uint64_t total = to_count(lx_, l_[1], "number of nodes", 8);
    m_.points.reserve(3 * total);
    nodes_.index.reserve(total);
    for (uint64_t b = 0; b < blocks; ++b) {
      const int64_t dim =
          block_header("a node block header (entity dim, entity tag, parametric, count)");
      const int64_t param = to_int(lx_, l_[2], "parametric flag");
      if (param != 0 && param != 1)
        lx_.fail(l_[2].line, "parametric flag " + std::to_string(param) + " (0 or 1)");
      const uint64_t n = to_count(lx_, l_[3], "number of nodes in the block", 8);
      const size_t first = m_.num_vertices();
      if (first + n > total)
        lx_.fail(l_[3].line, "the node blocks hold more nodes than the " + std::to_string(total) +
                                 " announced");
      for (uint64_t i = 0; i < n; ++i) {
        line(1, "a node tag");
        nodes_.add(lx_, l_[0], uint32_t(first + i));
      }
      const size_t coords = 3 + (param ? size_t(dim) : 0);
      for (uint64_t i = 0; i < n; ++i) {
        line(coords, "node coordinates");
        for (int c = 0; c < 3; ++c)
          m_.points.push_back(to_real(lx_, l_[c], What(kAxis[c], "node", first + i + 1)));
        for (size_t c = 3; c < coords; ++c) to_real(lx_, l_[c], "parametric coordinate");
      }
    }
    if (m_.num_vertices() != total)
      lx_.fail(total_tok.line, "the node blocks hold " + std::to_string(m_.num_vertices()) +
                                   " nodes, not " + std::to_string(total));
  }

  // 2.2 $Elements: a line "tag type tag-count tags... nodes..." each.
  void read_elements_v2() {
    line(1, "the number of elements");
    const uint64_t n =
        to_count(lx_, l_[0], "number of elements", 8, std::numeric_limits<uint64_t>::max());
    for (uint64_t i = 0; i < n; ++i) {
      line(3, "an element (tag, type, tag count, tags, nodes)", true);
      to_int(lx_, l_[0], "element tag");
      const int64_t type = to_int(lx_, l_[1], What("type", "element", l_[0].text));
      const uint64_t ntags = to_count(lx_, l_[2], What("number of tags", "element", l_[0].text), 1);
      if (ntags > l_.size() - 3)
        lx_.fail(l_[2].line, "element " + std::string(l_[0].text) + " lists fewer tags than " +
                                 std::to_string(ntags));
      if (type != 4 && type != 2) continue;  // other element types are skipped
      const int ref =
          ntags > 0 ? to_ref(lx_, l_[3], What("physical tag", "element", l_[0].text)) : 0;
      add_element(type, 3 + ntags, ref);
    }
  }

  // 4.1 $Elements: blocks of one entity and type, a line "tag nodes..." each.
  void read_elements_v41() {
    line(4, "the element counts (blocks, elements, min tag, max tag)");
    const uint64_t blocks = to_count(lx_, l_[0], "number of element blocks", 8);
    const Token total_tok = l_[1];
    const uint64_t total =
        to_count(lx_, l_[1], "number of elements", 4, std::numeric_limits<uint64_t>::max());
    uint64_t seen = 0;
    for (uint64_t b = 0; b < blocks; ++b) {
      const int64_t dim =
          block_header("an element block header (entity dim, entity tag, type, count)");
      const int64_t tag = to_int(lx_, l_[1], "entity tag");
      const int64_t type = to_int(lx_, l_[2], "element type");
      const uint64_t n = to_count(lx_, l_[3], "number of elements in the block", 4);
      seen += n;
      if (seen > total)
        lx_.fail(l_[3].line, "the element blocks hold more elements than the " +
                                 std::to_string(total) + " announced");
      const auto it = physical_[dim].find(uint64_t(tag));
      const int ref = it == physical_[dim].end() ? 0 : it->second;
      for (uint64_t i = 0; i < n; ++i) {
        line(2, "an element (tag, nodes)", true);
        to_int(lx_, l_[0], "element tag");
        if (type == 4 || type == 2) add_element(type, 1, ref);
      }
    }
    if (seen != total)
      lx_.fail(total_tok.line, "the element blocks hold " + std::to_string(seen) +
                                   " elements, not " + std::to_string(total));
  }

  // The element on the current line: its nodes from l_[first..], of type 4
  // (tet) or 2 (triangle).
  void add_element(int64_t type, size_t first, int ref) {
    const size_t want = type == 4 ? 4 : 3;
    if (l_.size() - first != want)
      lx_.fail(l_[0].line, "element " + std::string(l_[0].text) + " of type " +
                               std::to_string(type) + " has " + std::to_string(l_.size() - first) +
                               " nodes, not " + std::to_string(want));
    std::vector<uint32_t>& out = type == 4 ? m_.tets : m_.triangles;
    for (size_t c = 0; c < want; ++c)
      out.push_back(nodes_.find(lx_, l_[first + c], What("node", "element", l_[0].text)));
    (type == 4 ? m_.tet_refs : m_.triangle_refs).push_back(ref);
  }

  // Up to the $End line of a section opened on line `opened`.
  void skip_section(const std::string& section, size_t opened) {
    const std::string end = "$End" + section;
    for (;;) {
      if (!lx_.next_line(l_))
        lx_.fail_eof(end + " (the end of the section opened on line " + std::to_string(opened) +
                     ")");
      if (l_[0].text == end) break;
    }
  }

  void line(size_t n, std::string_view what, bool at_least = false) {
    gmsh_line(lx_, l_, n, what, at_least);
  }
  // The 4.1 header line of a node or element block; returns its entity
  // dimension.
  int64_t block_header(std::string_view what) {
    line(4, what);
    const int64_t dim = to_int(lx_, l_[0], "entity dimension");
    if (dim < 0 || dim > 3)
      lx_.fail(l_[0].line, "entity dimension " + std::to_string(dim) + " (0 to 3)");
    return dim;
  }

  Lexer lx_;
  std::vector<Token> l_;
  TetMesh m_;
  GmshNodes nodes_;
  bool v2_ = false;
  // 4.1: entity tag -> the first physical tag, per dimension.
  std::unordered_map<uint64_t, int> physical_[4];
};

TetMesh read_gmsh(const std::string& text, const std::string& name) {
  return GmshReader(text, name).read();
}

// ---------------------------------------------------------------------------
// TetGen .node / .ele / .face: line oriented, '#' comments.

// The .node file: the points of m; returns the first index, 0 or 1.
int64_t read_tetgen_nodes(const std::string& text, const std::string& name, TetMesh& m) {
  Lexer lx(text, name, '#');
  std::vector<Token> l;
  int64_t base = 0;
  if (!lx.next_line(l)) lx.fail_eof("the header (points, dimension, attributes, boundary markers)");
  if (l.size() < 2 || l.size() > 4)
    lx.fail(l[0].line, "expected the header \"points dimension [attributes [boundary markers]]\"");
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
  return base;
}

// The .ele file: the tets of m (and their refs from the first attribute),
// indexed from base.
void read_tetgen_tets(const std::string& text, const std::string& name, int64_t base, TetMesh& m) {
  Lexer lx(text, name, '#');
  std::vector<Token> l;
  const size_t nv = m.num_vertices();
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
      const uint32_t v = to_index(lx, l[1 + c], What("vertex", "tetrahedron", l[0].text), base, nv);
      if (c < 4) m.tets[4 * i + c] = v;  // the corners; the rest are edge midpoints
    }
    if (attrs) {
      m.tet_refs[i] = to_integral_ref(lx, l[1 + size_t(per)],
                                      What("region attribute", "tetrahedron", l[0].text));
    }
  }
}

// The .face file, if not empty: the triangles of m (and their boundary
// markers as refs), indexed from base.
void read_tetgen_faces(const std::string& text, const std::string& name, int64_t base, TetMesh& m) {
  Lexer lx(text, name, '#');
  std::vector<Token> l;
  const size_t nv = m.num_vertices();
  if (!lx.next_line(l)) return;  // comments only: no faces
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
    if (!lx.next_line(l)) lx.fail_eof("face " + std::to_string(i + 1) + " of " + std::to_string(n));
    if (l.size() < columns)
      lx.fail(l[0].line, "expected " + std::to_string(columns) + " numbers for a face, found " +
                             std::to_string(l.size()));
    to_int(lx, l[0], "face index");
    for (int c = 0; c < 3; ++c)
      m.triangles[3 * i + c] = to_index(lx, l[1 + c], What("vertex", "face", l[0].text), base, nv);
    if (markers) m.triangle_refs[i] = to_ref(lx, l[4], What("boundary marker", "face", l[0].text));
  }
}

TetMesh read_tetgen(const std::string& node_text, const std::string& node_name,
                    const std::string& ele_text, const std::string& ele_name,
                    const std::string& face_text, const std::string& face_name) {
  TetMesh m;
  const int64_t base = read_tetgen_nodes(node_text, node_name, m);
  read_tetgen_tets(ele_text, ele_name, base, m);
  if (!face_text.empty()) read_tetgen_faces(face_text, face_name, base, m);
  finish(m);
  return m;
}

}  // namespace io_read_mesh_detail

MeshFormat mesh_format_from_path(const std::string& path) {
  const std::string ext = text_scan::lower_extension(path);
  if (ext == ".mesh") return MeshFormat::Medit;
  if (ext == ".vtk") return MeshFormat::Vtk;
  if (ext == ".vtu") return MeshFormat::Vtu;
  if (ext == ".msh") return MeshFormat::Msh;
  if (ext == ".ele" || ext == ".node") return MeshFormat::TetGen;
  throw Error(Error::Code::Usage,
              "unknown mesh format for " + path +
                  " (known extensions: .mesh, .vtk, .vtu, .msh, .ele or .node for TetGen)");
}

// Defined in io_read_vtu.cpp, included after this file.
namespace io_read_vtu_detail {
TetMesh read_vtu(const std::string& text, const std::string& name);
}

TetMesh read_mesh_text(const std::string& text, const std::string& name, MeshFormat format) {
  using namespace io_read_mesh_detail;
  switch (format) {
    case MeshFormat::Medit:
      return read_medit(text, name);
    case MeshFormat::Vtk:
      return read_vtk(text, name);
    case MeshFormat::Vtu:
      return io_read_vtu_detail::read_vtu(text, name);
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
  if (format != MeshFormat::TetGen) return read_mesh_text(read_file_bytes(path), path, format);
  const std::string base = path.substr(0, path.size() - lower_extension(path).size());
  const std::string node = base + ".node", ele = base + ".ele", face = base + ".face";
  const std::string node_text = read_file_bytes(node), ele_text = read_file_bytes(ele);
  std::error_code ec;
  const std::string face_text =
      std::filesystem::exists(face, ec) ? read_file_bytes(face) : std::string();
  return read_tetgen_text(node_text, node, ele_text, ele, face_text, face);
}

}  // namespace vtm
