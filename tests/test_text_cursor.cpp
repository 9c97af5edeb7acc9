// The text cursor every reader uses (vtm/io/text_scan.h), on its own and
// through the readers: lines counted across comments, CRLF, blank lines and
// OBJ continuations; the byte order mark; the line named at the end of the
// text; numbers as strict as from_chars (plus a leading '+'); and the same
// positions in the messages of a surface and a mesh reader.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "vtm.h"
#include "vtm/io/io_read_mesh.h"
#include "vtm/io/surface_io.h"
#include "vtm/io/text_scan.h"

namespace {

using vtm::text_scan::TextCursor;
using vtm::text_scan::Token;

const std::string kName = "f";

// The message of the Error(BadInput) that f throws.
template <class F>
std::string message_of(F f) {
  try {
    f();
  } catch (const vtm::Error& e) {
    CHECK(e.code() == vtm::Error::Code::BadInput);
    return e.what();
  }
  FAIL("no Error(BadInput)");
  return "";
}

std::vector<std::string> texts(const std::vector<Token>& tokens) {
  std::vector<std::string> out;
  for (const Token& t : tokens) out.emplace_back(t.text);
  return out;
}

}  // namespace

TEST_CASE("text cursor: tokens and their lines across comments, CRLF and blank lines") {
  const std::string text = "a b # c d\r\n\r\n  \t\n#x\ne\vf\r\n";
  TextCursor in(text, 0, 1, kName, {'#'});
  REQUIRE(in.skip_space());
  CHECK(in.token().text == "a");
  CHECK(in.token_on_line());
  const Token b = in.token();
  CHECK(b.text == "b");
  CHECK(b.line == 1);
  CHECK_FALSE(in.token_on_line());  // the comment ends the line
  REQUIRE(in.skip_space());
  CHECK(in.line() == 5);
  CHECK(in.peek_token() == "e");
  CHECK(in.token().text == "e");
  CHECK(in.token_on_line());
  CHECK(in.token().text == "f");
  CHECK_FALSE(in.skip_space());
  CHECK(in.line() == 6);
  CHECK(in.end_line() == 5);  // the last line, not the empty one after it
}

TEST_CASE("text cursor: without a comment character, '#' is part of a token") {
  const std::string text = "1#2 #3\n";
  TextCursor in(text, 0, 1, kName, {});
  std::vector<Token> l;
  REQUIRE(in.next_line(l));
  CHECK(texts(l) == std::vector<std::string>{"1#2", "#3"});
}

TEST_CASE("text cursor: line_tokens reads blank lines, next_line skips them") {
  const std::string text = "x y\n\n # only a comment\nz";
  {
    TextCursor in(text, 0, 1, kName, {'#'});
    std::vector<Token> l;
    std::vector<size_t> sizes;
    while (in.line_tokens(l)) sizes.push_back(l.size());
    CHECK(sizes == std::vector<size_t>{2, 0, 0, 1});
    CHECK(in.end_line() == 4);
  }
  {
    TextCursor in(text, 0, 1, kName, {'#'});
    std::vector<Token> l;
    REQUIRE(in.next_line(l));
    CHECK(texts(l) == std::vector<std::string>{"x", "y"});
    REQUIRE(in.next_line(l));
    CHECK(texts(l) == std::vector<std::string>{"z"});
    CHECK(l[0].line == 4);
    CHECK_FALSE(in.next_line(l));
    CHECK(l.empty());
  }
}

TEST_CASE("text cursor: raw lines lose a final CR only") {
  const std::string text = "one \r\n\rtwo\r\r\n";
  TextCursor in(text, 0, 1, kName, {});
  CHECK(in.raw_line() == "one ");
  CHECK(in.raw_line() == "\rtwo\r");
  CHECK(in.at_end());
  CHECK(in.line() == 3);
}

TEST_CASE("text cursor: a '\\' before the line end joins lines where continuations are on") {
  const std::string text = "v 1 \\ \r\n 2\nv \\x\n";
  TextCursor joined(text, 0, 1, kName, {'#', true});
  REQUIRE(joined.skip_space());
  joined.token();
  joined.token_on_line();
  joined.token();
  REQUIRE(joined.token_on_line());
  const Token two = joined.token();
  CHECK(two.text == "2");
  CHECK(two.line == 2);
  joined.skip_line();
  joined.token();
  REQUIRE(joined.token_on_line());
  CHECK(joined.peek_token() == "\\x");  // not before a line end: a token

  TextCursor plain(text, 0, 1, kName, {'#'});
  plain.skip_space();
  plain.token();
  plain.token_on_line();
  plain.token();
  REQUIRE(plain.token_on_line());
  CHECK(plain.peek_token() == "\\");
}

TEST_CASE("text cursor: start offset and line, end line, NUL bytes, byte order mark") {
  const std::string bom = "\xEF\xBB\xBF";
  CHECK(vtm::text_scan::bom_length(bom + "x") == 3);
  CHECK(vtm::text_scan::bom_length("\xEF\xBB") == 0);
  CHECK(vtm::text_scan::bom_length("") == 0);

  const std::string header = "h1\nh2\n";
  const std::string text = header + "d";
  TextCursor at_data(text, header.size(), 3, kName, {});
  CHECK(at_data.offset() == header.size());
  CHECK(at_data.remaining() == 1);
  CHECK(at_data.end_line() == 3);
  // Nothing after the header's final line end: its last line is named.
  TextCursor empty_data(header, header.size(), 3, kName, {});
  CHECK(empty_data.end_line() == 2);
  const std::string empty;
  CHECK(TextCursor(empty, 0, 1, kName, {}).end_line() == 1);

  const std::string with_nul = std::string("a\nb\n c\0", 7);
  CHECK(TextCursor(with_nul, 0, 1, kName, {}).line_of_nul() == 3);
  CHECK(TextCursor(header, 0, 1, kName, {}).line_of_nul() == 0);
}

TEST_CASE("text cursor: numbers as from_chars reads them, a leading '+' allowed") {
  using vtm::text_scan::parse_token;
  std::errc ec{};
  double d = 0;
  CHECK(parse_token("+1.5", d, &ec));
  CHECK(d == 1.5);
  CHECK(parse_token("-0x1", d, &ec) == false);
  CHECK(ec == std::errc::invalid_argument);
  CHECK_FALSE(parse_token("1e999", d, &ec));
  CHECK(ec == std::errc::result_out_of_range);
  CHECK_FALSE(parse_token("++1", d, &ec));
  CHECK(ec == std::errc::invalid_argument);
  CHECK_FALSE(parse_token("+-1", d, &ec));
  CHECK_FALSE(parse_token("+", d, &ec));
  CHECK_FALSE(parse_token("1 ", d, &ec));
  CHECK_FALSE(parse_token("", d, &ec));
  int64_t i = 0;
  CHECK(parse_token("+42", i));
  CHECK(i == 42);
  CHECK_FALSE(parse_token("1.0", i, &ec));
  CHECK(ec == std::errc::invalid_argument);
  CHECK_FALSE(parse_token("99999999999999999999", i, &ec));
  CHECK(ec == std::errc::result_out_of_range);
}

TEST_CASE("text cursor: messages name the file and the line") {
  const std::string text = "a\nb\n";
  TextCursor in(text, 0, 1, kName, {});
  in.skip_line();
  CHECK(message_of([&] { in.fail("what"); }) == "f:2: what");
  CHECK(message_of([&] { in.fail_integer(7, "count", "9e", std::errc::invalid_argument); }) ==
        "f:7: expected an integer for the count, found \"9e\"");
  CHECK(message_of([&] { in.fail_integer(7, "count", "99", std::errc::result_out_of_range); }) ==
        "f:7: the count \"99\" is out of range");
  CHECK(message_of([&] { in.fail_number(1, "x", "\x01"); }) ==
        "f:1: expected a number for the x, found \"\\x01\"");
}

TEST_CASE("text cursor: file extensions, lower case, of the file name only") {
  using vtm::text_scan::lower_extension;
  CHECK(lower_extension("a/b.c/D.PlY") == ".ply");
  CHECK(lower_extension("dir.mesh/x") == "");
  CHECK(lower_extension("dir.mesh\\x") == "");
  CHECK(lower_extension("x") == "");
  CHECK(lower_extension("x.") == ".");
  CHECK(lower_extension("c:\\m\\T.ELE") == ".ele");
}

TEST_CASE("readers through the cursor: BOM, CRLF and comments keep the line numbers") {
  const std::string bom = "\xEF\xBB\xBF";
  // OFF: '#' comments, the BOM skipped, CRLF line ends.
  CHECK(message_of([&] {
          vtm::read_surface_bytes(bom + "OFF\r\n# c\r\n3 1 0\r\n0 0 0\r\n1 x 0\r\n", "s.off",
                                  vtm::SurfaceFormat::Off);
        }) == "s.off:5: expected a number for the y coordinate of vertex 1, found \"x\"");
  // OBJ: a continued line counts as two.
  CHECK(message_of([&] {
          vtm::read_surface_bytes("v 0 0 \\\n0\nv 1 +\n", "s.obj", vtm::SurfaceFormat::Obj);
        }) == "s.obj:3: expected a number for the y coordinate of vertex 2, found \"+\"");
  // PLY: the data starts on the line after end_header; no '#' comments.
  const std::string ply =
      "ply\r\nformat ascii 1.0\r\nelement vertex 1\r\nproperty float x\r\nproperty float y\r\n"
      "property float z\r\nelement face 0\r\nproperty list uchar int vertex_indices\r\n"
      "end_header\r\n";
  CHECK(message_of([&] { vtm::read_surface_bytes(ply, "s.ply", vtm::SurfaceFormat::Ply); }) ==
        "s.ply:9: unexpected end of file after 0 of 1 vertex items (truncated?)");
  CHECK(message_of([&] {
          vtm::read_surface_bytes(ply + "0 #1 2\r\n", "s.ply", vtm::SurfaceFormat::Ply);
        }) == "s.ply:10: expected a number for the y coordinate of vertex 0, found \"#1\"");
  // A BOM is not skipped before "ply".
  CHECK(message_of([&] { vtm::read_surface_bytes(bom + ply, "s.ply", vtm::SurfaceFormat::Ply); }) ==
        "s.ply:1: not a PLY file: the first line is not \"ply\"");
  // Medit: '#' comments, BOM, CRLF; the end of the text names its last line.
  const std::string medit = bom + "MeshVersionFormatted 2 # v\r\n\r\nDimension 3\r\nVertices\r\n";
  CHECK(message_of([&] {
          vtm::read_mesh_text(medit + "1\r\n0 0 1e999 0\r\n", "m.mesh", vtm::MeshFormat::Medit);
        }) ==
        "m.mesh:6: the z coordinate of vertex 1 \"1e999\" is out of the range of double "
        "precision");
  CHECK(message_of([&] {
          vtm::read_mesh_text(medit + "1\r\n0 0\r\n\r\n", "m.mesh", vtm::MeshFormat::Medit);
        }) == "m.mesh:7: unexpected end of file: expected the z coordinate of vertex 1");
  CHECK(message_of([&] {
          vtm::read_mesh_text(medit + std::string("1\r\n0 0\0", 7), "m.mesh",
                              vtm::MeshFormat::Medit);
        }) == "m.mesh:6: binary data (a NUL byte): only ASCII files can be read");
  // Gmsh has no comments: a '#' is a token.
  CHECK(message_of([&] {
          vtm::read_mesh_text("$MeshFormat\n2.2 0 8 # x\n", "g.msh", vtm::MeshFormat::Msh);
        }) ==
        "g.msh:2: expected 3 numbers for the format line (version, file type, data size), "
        "found 5");
}
