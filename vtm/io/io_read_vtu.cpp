// Compiled as part of vtm.cpp, after io_read_mesh.cpp, whose token helpers
// it uses. The reader of VTK XML unstructured grids (.vtu) with ASCII data
// arrays: the files vtm writes, and those of meshio or ParaView saved as
// ASCII. One Piece; its Points, the Cells arrays connectivity, offsets and
// types (tets, type 10, and triangles, type 5, are kept), and a CellData
// array named region, ref, medit:ref or gmsh:physical as the refs.
//
// Only the little XML a .vtu needs is understood: tags with quoted
// attributes, comments and the declaration. Arrays grow with the values
// actually read, never from a count in the file, and every index is checked
// against the Piece's NumberOfPoints, so a malformed file ends in
// Error(BadInput) "file:line: problem".
#include <algorithm>
#include <cstring>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "io_read_mesh.h"
#include "text_scan.h"

namespace vtm {

namespace io_read_vtu_detail {

using io_read_mesh_detail::Cursor;
using io_read_mesh_detail::What;
using text_scan::quoted;
using text_scan::Token;

// A start, end or empty-element tag.
struct Tag {
  std::string_view name;
  bool end = false;    // </name>
  bool empty = false;  // <name ... />
  std::vector<std::pair<std::string_view, std::string_view>> attributes;
  size_t line = 0;
  size_t after = 0;  // the offset just past '>'

  // The attribute's value; fallback when the tag has none.
  std::string_view get(std::string_view key, std::string_view fallback = {}) const {
    for (const auto& a : attributes)
      if (a.first == key) return a.second;
    return fallback;
  }
};

// Walks the tags of the text, skipping character data, comments, the XML
// declaration and other markup; counts lines for the messages.
class TagScanner {
 public:
  TagScanner(const std::string& text, const std::string& name)
      : text_(text), name_(name), at_(text_scan::bom_length(text)) {}

  const std::string& text() const { return text_; }
  const std::string& name() const { return name_; }

  [[noreturn]] void fail(size_t line, const std::string& what) const {
    throw Error(Error::Code::BadInput, name_ + ":" + std::to_string(line) + ": " + what);
  }

  // The line of text_[offset]; offsets asked must not decrease.
  size_t line_at(size_t offset) {
    line_ += size_t(std::count(text_.data() + counted_, text_.data() + offset, '\n'));
    counted_ = offset;
    return line_;
  }

  // The next tag; false at the end of the text.
  bool next(Tag& tag) {
    for (;;) {
      const size_t lt = text_.find('<', at_);
      if (lt == std::string::npos) return false;
      const size_t line = line_at(lt);
      if (skip_markup(lt, "<?", "?>", line) || skip_markup(lt, "<!--", "-->", line) ||
          skip_markup(lt, "<!", ">", line))
        continue;
      read_tag(lt, line, tag);
      return true;
    }
  }

  // Past the element content that begins at `from` (the text up to the
  // next '<'); returns its end offset.
  size_t content_end(size_t from) {
    const size_t lt = text_.find('<', from);
    at_ = lt == std::string::npos ? text_.size() : lt;
    return at_;
  }

 private:
  // Skips markup from open to close starting at lt, if it starts so.
  bool skip_markup(size_t lt, const char* open, const char* close, size_t line) {
    if (text_.compare(lt, std::strlen(open), open) != 0) return false;
    const size_t end = text_.find(close, lt + std::strlen(open));
    if (end == std::string::npos) fail(line, "unterminated " + std::string(open) + " markup");
    at_ = end + std::strlen(close);
    return true;
  }

  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
  static bool ends_name(char c) { return is_space(c) || c == '>' || c == '/' || c == '='; }

  void skip_space(size_t& p) const {
    while (p < text_.size() && is_space(text_[p])) ++p;
  }
  std::string_view name_at(size_t& p) const {
    const size_t b = p;
    while (p < text_.size() && !ends_name(text_[p])) ++p;
    return std::string_view(text_).substr(b, p - b);
  }

  void read_tag(size_t lt, size_t line, Tag& tag) {
    tag = Tag();
    tag.line = line;
    size_t p = lt + 1;
    if (p < text_.size() && text_[p] == '/') {
      tag.end = true;
      ++p;
    }
    tag.name = name_at(p);
    if (tag.name.empty()) fail(line, "a '<' that starts no tag");
    for (;;) {
      skip_space(p);
      if (p >= text_.size()) fail(line, "unterminated tag <" + std::string(tag.name));
      if (text_[p] == '>') break;
      if (text_[p] == '/' && !tag.end && p + 1 < text_.size() && text_[p + 1] == '>') {
        tag.empty = true;
        ++p;
        break;
      }
      if (tag.end) fail(line, "unexpected text in the end tag </" + std::string(tag.name));
      const std::string_view key = name_at(p);
      skip_space(p);
      if (key.empty() || p >= text_.size() || text_[p] != '=')
        fail(line, "expected an attribute name=\"value\" in <" + std::string(tag.name));
      ++p;
      skip_space(p);
      const char quote = p < text_.size() ? text_[p] : '\0';
      if (quote != '"' && quote != '\'')
        fail(line, "the value of attribute " + std::string(key) + " is not quoted");
      const size_t close = text_.find(quote, p + 1);
      if (close == std::string::npos)
        fail(line, "unterminated value of attribute " + std::string(key));
      tag.attributes.emplace_back(key, std::string_view(text_).substr(p + 1, close - p - 1));
      p = close + 1;
    }
    tag.after = p + 1;
    at_ = tag.after;
  }

  const std::string& text_;
  const std::string& name_;
  size_t at_;
  size_t line_ = 1, counted_ = 0;
};

// Where the arrays of the Piece are read, and what they hold.
enum class Section { None, Points, Cells, CellData };

struct VtuArrays {
  uint64_t points = 0, cells = 0;  // the Piece's NumberOfPoints, NumberOfCells
  bool have_points = false, have_connectivity = false, have_offsets = false, have_types = false,
       have_refs = false;
  size_t piece_line = 0, offsets_line = 0, types_line = 0, refs_line = 0;
  std::vector<double> xyz;
  std::vector<uint32_t> connectivity;
  std::vector<uint64_t> offsets, types;
  std::vector<int> refs;
};

// A Piece attribute: a count, at most max.
uint64_t piece_count(TagScanner& in, const Tag& piece, const char* key, uint64_t max) {
  const std::string_view v = piece.get(key);
  uint64_t n = 0;
  if (!text_scan::parse_token(v, n) || n > max)
    in.fail(piece.line, "the Piece's " + std::string(key) + " " + quoted(v) +
                            " is not a count up to " + std::to_string(max));
  return n;
}

// Reads the ASCII content of the DataArray tag `array` in section s.
void read_array(TagScanner& in, const Tag& array, Section s, VtuArrays& a) {
  const std::string_view format = array.get("format", "ascii");
  if (format != "ascii")
    in.fail(array.line, "DataArray format \"" + std::string(format) +
                            "\": only ASCII arrays can be read (format=\"ascii\")");
  const std::string_view name = array.get("Name");
  const size_t begin = array.after;
  const size_t end = array.empty ? begin : in.content_end(begin);
  Cursor values(in.text(), begin, end, in.line_at(begin), in.name(), {});
  auto each = [&](auto&& take) {
    for (uint64_t i = 0; values.skip_space(); ++i) take(values.token(), i);
  };
  if (s == Section::Points) {
    if (a.have_points) in.fail(array.line, "a second Points array");
    a.have_points = true;
    if (array.get("NumberOfComponents") != "3")
      in.fail(array.line, "the Points array must have NumberOfComponents=\"3\"");
    each([&](const Token& t, uint64_t i) {
      if (i >= 3 * a.points)
        values.fail(t.line, "more coordinates than the " + std::to_string(a.points) +
                                " points of the Piece");
      a.xyz.push_back(io_read_mesh_detail::to_real(
          values, t, What(io_read_mesh_detail::kAxis[i % 3], "point", i / 3)));
    });
    if (a.xyz.size() != 3 * a.points)
      in.fail(array.line, "the Points array holds " + std::to_string(a.xyz.size()) +
                              " coordinates, not 3 x " + std::to_string(a.points));
  } else if (s == Section::Cells && name == "connectivity") {
    if (a.have_connectivity) in.fail(array.line, "a second connectivity array");
    a.have_connectivity = true;
    each([&](const Token& t, uint64_t i) {
      a.connectivity.push_back(io_read_mesh_detail::to_index(
          values, t, What("point", "connectivity entry", i), 0, size_t(a.points)));
    });
  } else if (s == Section::Cells && (name == "offsets" || name == "types")) {
    const bool offsets = name == "offsets";
    if (offsets ? a.have_offsets : a.have_types)
      in.fail(array.line, "a second " + std::string(name) + " array");
    (offsets ? a.have_offsets : a.have_types) = true;
    (offsets ? a.offsets_line : a.types_line) = array.line;
    std::vector<uint64_t>& out = offsets ? a.offsets : a.types;
    each([&](const Token& t, uint64_t i) {
      if (i >= a.cells)
        values.fail(t.line, "more " + std::string(name) + " than the " + std::to_string(a.cells) +
                                " cells of the Piece");
      const int64_t v = io_read_mesh_detail::to_int(values, t, What(name, "cell", i));
      if (v < 0 || (offsets && i > 0 && uint64_t(v) < out.back()))
        values.fail(t.line, offsets ? "offset of cell " + std::to_string(i) + " (" +
                                          std::to_string(v) + ") must be non-decreasing from 0"
                                    : "negative type of cell " + std::to_string(i));
      out.push_back(uint64_t(v));
    });
  } else if (s == Section::CellData && io_read_mesh_detail::is_ref_name(name) && !a.have_refs) {
    a.have_refs = true;
    a.refs_line = array.line;
    each([&](const Token& t, uint64_t i) {
      if (i >= a.cells)
        values.fail(t.line,
                    "more refs than the " + std::to_string(a.cells) + " cells of the Piece");
      a.refs.push_back(io_read_mesh_detail::to_integral_ref(values, t, What(name, "cell", i)));
    });
  }
  // Any other array (point data, other cell data, polyhedron faces) is skipped.
}

// The tets and triangles of the cells, once every array is read.
TetMesh assemble(TagScanner& in, VtuArrays& a) {
  TetMesh m;
  if (!a.have_points && a.points > 0) in.fail(a.piece_line, "the Piece has no Points array");
  m.points = std::move(a.xyz);
  if (a.cells > 0) {
    if (!a.have_connectivity || !a.have_offsets || !a.have_types)
      in.fail(a.piece_line, "the Piece's Cells lack a connectivity, offsets or types array");
    if (a.offsets.size() != a.cells)
      in.fail(a.offsets_line, "the offsets array holds " + std::to_string(a.offsets.size()) +
                                  " values, not the " + std::to_string(a.cells) + " cells");
    if (a.types.size() != a.cells)
      in.fail(a.types_line, "the types array holds " + std::to_string(a.types.size()) +
                                " values, not the " + std::to_string(a.cells) + " cells");
    if (a.offsets.back() != a.connectivity.size())
      in.fail(a.offsets_line, "the last offset (" + std::to_string(a.offsets.back()) +
                                  ") is not the connectivity size " +
                                  std::to_string(a.connectivity.size()));
  }
  if (a.have_refs && a.refs.size() != a.cells)
    in.fail(a.refs_line, "the ref array holds " + std::to_string(a.refs.size()) +
                             " values, not the " + std::to_string(a.cells) + " cells");
  for (uint64_t i = 0; i < a.cells; ++i) {
    const uint64_t type = a.types[i];
    if (type != 10 && type != 5) continue;  // not a tet or a triangle: skipped
    const uint64_t first = i == 0 ? 0 : a.offsets[i - 1];
    const uint64_t want = type == 10 ? 4 : 3;
    if (a.offsets[i] - first != want)
      in.fail(a.types_line, "cell " + std::to_string(i) + " of type " + std::to_string(type) +
                                " has " + std::to_string(a.offsets[i] - first) + " points, not " +
                                std::to_string(want));
    std::vector<uint32_t>& out = type == 10 ? m.tets : m.triangles;
    out.insert(out.end(), a.connectivity.begin() + first, a.connectivity.begin() + first + want);
    (type == 10 ? m.tet_refs : m.triangle_refs).push_back(a.have_refs ? a.refs[i] : 0);
  }
  io_read_mesh_detail::finish(m);
  return m;
}

TetMesh read_vtu(const std::string& text, const std::string& name) {
  TagScanner in(text, name);
  if (const void* nul = std::memchr(text.data(), '\0', text.size()))
    in.fail(in.line_at(size_t(static_cast<const char*>(nul) - text.data())),
            "binary data (a NUL byte): only ASCII files can be read");
  VtuArrays a;
  Section section = Section::None;
  bool grid = false, piece = false;
  Tag tag;
  while (in.next(tag)) {
    const std::string_view n = tag.name;
    if (tag.end) {
      if (n == "Points" || n == "Cells" || n == "CellData" || n == "PointData")
        section = Section::None;
      continue;
    }
    if (n == "VTKFile") {
      if (tag.get("type") != "UnstructuredGrid")
        in.fail(tag.line, "VTKFile type " + quoted(tag.get("type")) +
                              ": only UnstructuredGrid (.vtu) can be read");
      grid = true;
    } else if (n == "Piece") {
      if (!grid) in.fail(tag.line, "a Piece outside <VTKFile type=\"UnstructuredGrid\">");
      if (piece) in.fail(tag.line, "a second Piece: only single-piece files can be read");
      piece = true;
      a.piece_line = tag.line;
      a.points = piece_count(in, tag, "NumberOfPoints", io_read_mesh_detail::kMaxVertices);
      a.cells = piece_count(in, tag, "NumberOfCells", uint64_t(1) << 62);
    } else if (n == "AppendedData") {
      in.fail(tag.line, "appended (binary) data cannot be read: only ASCII arrays");
    } else if (n == "Points" || n == "Cells" || n == "CellData" || n == "PointData") {
      if (!piece) in.fail(tag.line, "<" + std::string(n) + "> outside a Piece");
      if (!tag.empty)
        section = n == "Points"     ? Section::Points
                  : n == "Cells"    ? Section::Cells
                  : n == "CellData" ? Section::CellData
                                    : Section::None;
    } else if (n == "DataArray") {
      read_array(in, tag, section, a);
    }
  }
  const size_t end_line = in.line_at(text.size());
  if (!grid) in.fail(end_line, "not a VTK XML file: no <VTKFile type=\"UnstructuredGrid\">");
  if (!piece) in.fail(end_line, "no Piece in the file");
  return assemble(in, a);
}

}  // namespace io_read_vtu_detail

}  // namespace vtm
