// The surface readers (vtm/surface_io.*): every format and variant on small
// files written here, and every kind of malformed input, whose message must
// name the file, the line or byte offset, and the problem.
#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "vtm.h"
#include "vtm/io/surface_io.h"

namespace {

using vtm::Error;
using vtm::Surface;
using vtm::SurfaceFormat;

const SurfaceFormat OFF = SurfaceFormat::Off, OBJ = SurfaceFormat::Obj, STL = SurfaceFormat::Stl,
                    PLY = SurfaceFormat::Ply;

Surface parse(const std::string& bytes, SurfaceFormat f, const char* name = "t") {
  return vtm::read_surface_bytes(bytes, name, f);
}

// The message of the Error(code) that parsing throws; "" (and a failed
// check) when it throws nothing or something else.
std::string error_of(const std::string& bytes, SurfaceFormat f, const char* name = "t",
                     Error::Code code = Error::Code::BadInput) {
  try {
    vtm::read_surface_bytes(bytes, name, f);
  } catch (const Error& e) {
    CHECK(e.code() == code);
    return e.what();
  } catch (...) {
    FAIL("an exception other than vtm::Error");
    return "";
  }
  FAIL("no exception for a malformed file");
  return "";
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Checks that message contains part, showing the message when it does not.
#define CHECK_HAS(message, part)                                      \
  do {                                                                \
    const std::string check_has_message_ = (message);                 \
    CHECK_MESSAGE(has(check_has_message_, part), check_has_message_); \
  } while (0)

// The unit cube's corners, scaled so that the coordinates are not all
// small integers, and its six faces as counterclockwise quads.
const double kCube[8][3] = {{0, 0, 0},     {1.5, 0, 0},     {0, 2.25, 0},     {1.5, 2.25, 0},
                            {0, 0, -0.75}, {1.5, 0, -0.75}, {0, 2.25, -0.75}, {1.5, 2.25, -0.75}};
const int kQuads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                          {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};

// Checks a cube read with its vertices in kCube order and its quads fanned.
void check_cube(const Surface& s) {
  REQUIRE(s.num_vertices() == 8);
  REQUIRE(s.num_triangles() == 12);
  for (int i = 0; i < 8; ++i)
    for (int k = 0; k < 3; ++k) CHECK(s.points[3 * i + k] == kCube[i][k]);
  for (int q = 0; q < 6; ++q) {
    const int* v = kQuads[q];
    const uint32_t want[6] = {uint32_t(v[0]), uint32_t(v[1]), uint32_t(v[2]),
                              uint32_t(v[0]), uint32_t(v[2]), uint32_t(v[3])};
    for (int k = 0; k < 6; ++k) CHECK(s.triangles[6 * q + k] == want[k]);
  }
}

std::string g(double d) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", d);
  return buf;
}

// Binary writers for STL and PLY.
template <class T>
void put(std::string& out, T v, bool big = false) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  const uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  const bool host_little = first == 1;
  if (big == host_little)
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  out.append(reinterpret_cast<const char*>(b), sizeof(T));
}

// Overwrites the little-endian value at offset at.
template <class T>
void poke(std::string& out, size_t at, T v) {
  std::string b;
  put<T>(b, v);
  out.replace(at, sizeof(T), b);
}

// A binary STL of the cube's 12 triangles, unwelded (36 vertices).
std::string cube_stl_binary(const std::string& header80) {
  std::string s = header80;
  s.resize(80, ' ');
  put<uint32_t>(s, 12);
  for (const auto& q : kQuads) {
    const int tris[2][3] = {{q[0], q[1], q[2]}, {q[0], q[2], q[3]}};
    for (const auto& t : tris) {
      for (int k = 0; k < 3; ++k) put<float>(s, 0.0f);  // normal, unused
      for (int v : t)
        for (int k = 0; k < 3; ++k) put<float>(s, float(kCube[v][k]));
      put<uint16_t>(s, 0);
    }
  }
  return s;
}

std::string cube_stl_ascii() {
  std::string s = "solid cube\n";
  for (const auto& q : kQuads) {
    const int tris[2][3] = {{q[0], q[1], q[2]}, {q[0], q[2], q[3]}};
    for (const auto& t : tris) {
      s += "  facet normal 0 0 0\n    outer loop\n";
      for (int v : t)
        s += "      vertex " + g(kCube[v][0]) + " " + g(kCube[v][1]) + " " + g(kCube[v][2]) + "\n";
      s += "    endloop\n  endfacet\n";
    }
  }
  return s + "endsolid cube\n";
}

std::string cube_off(const std::string& header = "OFF") {
  std::string s = header + "\n8 6 12\n";
  for (const auto& p : kCube) s += g(p[0]) + " " + g(p[1]) + " " + g(p[2]) + "\n";
  for (const auto& q : kQuads)
    s += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) +
         " " + std::to_string(q[3]) + "\n";
  return s;
}

const char* const kTetOff =
    "OFF\n"
    "4 4 6\n"
    "0 0 0\n"
    "1 0 0\n"
    "0 1 0\n"
    "0 0 1\n"
    "3 0 2 1\n"
    "3 0 1 3\n"
    "3 0 3 2\n"
    "3 1 2 3\n";

// A unique scratch directory, removed at the end of the test case.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    const auto tick = std::chrono::steady_clock::now().time_since_epoch().count();
    path = std::filesystem::temp_directory_path() /
           ("vtm_test_surface_io_" + std::to_string(tick) + "_" +
            std::to_string(reinterpret_cast<uintptr_t>(this) & 0xffff));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string write(const std::string& name, const std::string& bytes) const {
    const std::string p = (path / name).string();
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
};

}  // namespace

// --------------------------------------------------------------------------- OFF

TEST_CASE("OFF: a tetrahedron, exact coordinates and indices") {
  const Surface s = parse(kTetOff, OFF);
  REQUIRE(s.num_vertices() == 4);
  REQUIRE(s.num_triangles() == 4);
  CHECK(s.points == std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1});
  CHECK(s.triangles == std::vector<uint32_t>{0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3});
}

TEST_CASE("OFF: a cube of quads, decimal coordinates exact") {
  check_cube(parse(cube_off(), OFF));
  const Surface s = parse("OFF\n3 1 0\n0.1 -2.5e-3 +7\n1e10 0 0\n0 3.14159 0\n3 0 1 2\n", OFF);
  CHECK(s.points == std::vector<double>{0.1, -2.5e-3, 7, 1e10, 0, 0, 0, 3.14159, 0});
}

TEST_CASE("OFF: comments, blank lines, CRLF, counts on the header line, face colours") {
  const Surface s = parse(
      "# a comment\r\n\r\nOFF 4 2 0 # counts here\r\n"
      "0 0 0 # first\r\n# between\r\n1 0 0\r\n\r\n0 1 0\r\n0 0 1\r\n"
      "3 0 1 2 255 0 0\r\n"
      "3 0 2 3 0.5 0.5 0.5 1.0\r\n",
      OFF);
  CHECK(s.num_vertices() == 4);
  CHECK(s.triangles == std::vector<uint32_t>{0, 1, 2, 0, 2, 3});
  CHECK(s.points[3 * 3 + 2] == 1);
}

TEST_CASE("OFF: COFF, NOFF and CNOFF keep the positions only") {
  const Surface c =
      parse("COFF\n3 1 0\n1 2 3 255 0 0 255\n4 5 6 0 255 0 255\n7 8 9 0 0 255 255\n3 0 1 2\n", OFF);
  CHECK(c.points == std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9});
  const Surface n = parse("NOFF\n3 1 0\n1 2 3 0 0 1\n4 5 6 0 0 1\n7 8 9 0 0 1\n3 2 1 0\n", OFF);
  CHECK(n.points == std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9});
  CHECK(n.triangles == std::vector<uint32_t>{2, 1, 0});
  const Surface cn = parse(
      "CNOFF\n3 1 0\n1 2 3 0 0 1 0.1 0.2 0.3 1\n4 5 6 0 0 1 0.1 0.2 0.3 1\n"
      "7 8 9 0 0 1 0.1 0.2 0.3 1\n3 0 1 2\n",
      OFF);
  CHECK(cn.points == std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9});
  check_cube(parse(cube_off("STCNOFF"), OFF));
}

TEST_CASE("OFF: a face repeating a vertex and a degenerate face are kept as they are") {
  const Surface s = parse("OFF\n3 2 0\n0 0 0\n1 0 0\n2 0 0\n3 1 1 2\n3 0 1 2\n", OFF);
  CHECK(s.triangles == std::vector<uint32_t>{1, 1, 2, 0, 1, 2});
}

TEST_CASE("OFF: the header keyword may be omitted, and a BOM is skipped") {
  CHECK(parse("4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n", OFF).num_triangles() == 1);
  CHECK(parse("\xEF\xBB\xBFOFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", OFF).num_vertices() == 3);
}

TEST_CASE("OFF: malformed files") {
  SUBCASE("empty") {
    const std::string m = error_of("", OFF, "e.off");
    CHECK_HAS(m, "e.off");
    CHECK_HAS(m, "empty");
    CHECK_HAS(error_of("  \n# only a comment\n", OFF, "e.off"), "no OFF header");
  }
  SUBCASE("not an OFF file") {
    const std::string m = error_of("PLY\n", OFF, "x.off");
    CHECK_HAS(m, "x.off:1:");
    CHECK_HAS(m, "not an OFF file");
    CHECK_HAS(error_of("4OFF\n", OFF), "unsupported OFF variant");
    CHECK_HAS(error_of("OFF BINARY\n", OFF), "binary OFF is not supported");
  }
  SUBCASE("missing or bad counts") {
    CHECK_HAS(error_of("OFF\n", OFF, "c.off"), "c.off:1: unexpected end of file");
    const std::string m = error_of("OFF\n4 x 0\n", OFF, "c.off");
    CHECK_HAS(m, "c.off:2:");
    CHECK_HAS(m, "face count");
    CHECK_HAS(m, "\"x\"");
    CHECK_HAS(error_of("OFF\n-4 1 0\n", OFF), "t:2: negative vertex count -4");
  }
  SUBCASE("counts larger than the file can hold") {
    // Nothing is reserved beyond what the file can hold; the end of the
    // file comes first.
    CHECK_HAS(error_of("OFF\n1000000000 1 0\n0 0 0\n", OFF, "big.off"),
              "big.off:3: unexpected end of file after 1 of 1000000000 vertices (truncated?)");
    CHECK_HAS(error_of("OFF\n3 99999999999999 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2", OFF, "big.off"),
              "big.off:6: unexpected end of file after 1 of 99999999999999 faces");
    CHECK_HAS(error_of("OFF\n99999999999 1 0\n", OFF), "too many vertices");
    CHECK_HAS(error_of("OFF\n99999999999999999999999 1 0\n", OFF), "out of range");
  }
  SUBCASE("truncated") {
    const std::string v = error_of("OFF\n4 4 0\n0 0 0\n1 0 0\n", OFF, "tr.off");
    CHECK_HAS(v, "tr.off:4:");
    CHECK_HAS(v, "unexpected end of file after 2 of 4 vertices");
    std::string full = kTetOff;
    const std::string f = error_of(full.substr(0, full.size() - 8), OFF, "tr.off");
    CHECK_HAS(f, "tr.off:9:");
    CHECK_HAS(f, "after 3 of 4 faces");
    const std::string mid = error_of(full.substr(0, full.size() - 3), OFF, "tr.off");
    CHECK_HAS(mid, "tr.off:10:");
    CHECK_HAS(mid, "face 3 lists 2 of its 3 vertex indices");
  }
  SUBCASE("non-finite and non-numeric coordinates") {
    const std::string n = error_of("OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", OFF, "n.off");
    CHECK_HAS(n, "n.off:4:");
    CHECK_HAS(n, "y coordinate of vertex 1 is not finite");
    CHECK_HAS(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 -inf\n3 0 1 2\n", OFF),
              "t:5: the z coordinate");
    CHECK_HAS(error_of("OFF\n3 1 0\n0 0 1e999\n1 0 0\n0 1 0\n3 0 1 2\n", OFF),
              "t:3: the z coordinate of vertex 0 is not finite");
    const std::string a = error_of("OFF\n3 1 0\n0 0 0\n1 abc 0\n0 1 0\n3 0 1 2\n", OFF, "a.off");
    CHECK_HAS(a, "a.off:4:");
    CHECK_HAS(a, "expected a number for the y coordinate of vertex 1, found \"abc\"");
    CHECK_HAS(error_of("OFF\n3 1 0\n0 0 0\n1 0 0x\n0 1 0\n3 0 1 2\n", OFF),
              "t:4: expected a number");
    CHECK_HAS(error_of("OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", OFF),
              "t:4: vertex 1 has fewer than 3 coordinates");
  }
  SUBCASE("vertex index out of range, negative or not an integer") {
    const std::string m =
        error_of("OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 4000\n", OFF, "bunny.off");
    CHECK_HAS(m, "bunny.off:8: vertex index 4000 out of range (the file has 4 vertices)");
    CHECK_HAS(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", OFF),
              "t:6: vertex index -1 out of range");
    CHECK_HAS(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1.0 2\n", OFF),
              "t:6: expected an integer for the vertex index in face 0, found \"1.0\"");
    CHECK_HAS(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\nthree 0 1 2\n", OFF),
              "t:6: expected an integer for the vertex count of face 0");
  }
  SUBCASE("faces with fewer than 3 vertices") {
    const std::string m =
        error_of("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n2 0 1\n", OFF, "f.off");
    CHECK_HAS(m, "f.off:7: face 1 has 2 vertices (at least 3 needed)");
    CHECK_HAS(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n", OFF),
              "t:6: face 0 has -3 vertices");
  }
}

// --------------------------------------------------------------------------- OBJ

TEST_CASE("OBJ: a cube of quads with v/vt/vn and ignored statements") {
  std::string obj = "# cube\nmtllib cube.mtl\no cube\ng box\ns off\nusemtl red\n";
  for (const auto& p : kCube) obj += "v " + g(p[0]) + " " + g(p[1]) + " " + g(p[2]) + "\n";
  obj += "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nvp 0.5\n";
  const char* forms[6] = {"%d", "%d/1", "%d/1/1", "%d//1", "%d/2/1", "%d"};
  for (int q = 0; q < 6; ++q) {
    obj += "f";
    for (int k = 0; k < 4; ++k) {
      char buf[32];
      std::snprintf(buf, sizeof buf, forms[q], kQuads[q][k] + 1);
      obj += std::string(" ") + buf;
    }
    obj += q == 2 ? " # a comment\n" : "\n";
  }
  check_cube(parse(obj, OBJ));
}

TEST_CASE("OBJ: negative (relative) indices, w and colours, continuation lines") {
  const Surface s = parse(
      "v 0 0 0 1\nv 1 0 0 1 0.5 0.5 0.5\nv 0 1 0\nf -3 -2 -1\n"
      "v 0 0 1\nf -4/-1/-1 -1/-1/-1 -3//-1\nf 1 \\\n 2 4\n",
      OBJ);
  CHECK(s.num_vertices() == 4);
  CHECK(s.points == std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1});
  CHECK(s.triangles == std::vector<uint32_t>{0, 1, 2, 0, 3, 1, 0, 1, 3});
}

TEST_CASE("OBJ: a pentagon is fanned; faces before their vertices are accepted") {
  const Surface s = parse("f 1 2 3 4 5\nv 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\n", OBJ);
  CHECK(s.triangles == std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 0, 3, 4});
}

TEST_CASE("OBJ: malformed files") {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  SUBCASE("index out of range") {
    const std::string m = error_of(tri + "f 1 2 3\nf 1 2 4000\n", OBJ, "m.obj");
    CHECK_HAS(m, "m.obj:5: vertex index 4000 out of range (the file has 3 vertices)");
    const std::string r = error_of(tri + "f -1 -2 -4\n", OBJ, "m.obj");
    CHECK_HAS(r, "m.obj:4: relative vertex index -4 out of range (3 vertices so far)");
    CHECK_HAS(error_of(tri + "f 0 1 2\n", OBJ), "t:4: vertex index 0 is invalid");
    CHECK_HAS(error_of(tri + "f 1 2 99999999999\n", OBJ),
              "t:4: vertex index 99999999999 out of range");
  }
  SUBCASE("non-numeric tokens") {
    CHECK_HAS(error_of("v 0 0 0\nv 1 x 0\n", OBJ),
              "t:2: expected a number for the y coordinate of vertex 2, found \"x\"");
    CHECK_HAS(error_of(tri + "f 1 2 c\n", OBJ),
              "t:4: expected an integer for the vertex index, found \"c\"");
    CHECK_HAS(error_of(tri + "f 1 2 3x/1\n", OBJ), "t:4: expected an integer");
  }
  SUBCASE("non-finite coordinates, too few coordinates") {
    CHECK_HAS(error_of("v 0 0 0\nv 1 0 NaN\n", OBJ),
              "t:2: the z coordinate of vertex 2 is not finite");
    CHECK_HAS(error_of("v 0 0 0\nv inf 0 0\n", OBJ),
              "t:2: the x coordinate of vertex 2 is not finite");
    CHECK_HAS(error_of("v 0 0 0\nv 1 0\nv 0 1 0\n", OBJ),
              "t:2: vertex 2 has fewer than 3 coordinates");
  }
  SUBCASE("faces with fewer than 3 vertices") {
    CHECK_HAS(error_of(tri + "f 1 2\n", OBJ, "f.obj"),
              "f.obj:4: face with 2 vertices (at least 3 needed)");
    CHECK_HAS(error_of(tri + "f\n", OBJ), "t:4: face with 0 vertices");
  }
  SUBCASE("empty") { CHECK_HAS(error_of("", OBJ, "e.obj"), "e.obj: empty file"); }
}

// --------------------------------------------------------------------------- STL

TEST_CASE("STL: ASCII cube, welded to 8 vertices") {
  const Surface s = parse(cube_stl_ascii(), STL);
  REQUIRE(s.num_vertices() == 8);
  REQUIRE(s.num_triangles() == 12);
  // Welded in order of first appearance: map back through the coordinates.
  for (size_t t = 0; t < 12; ++t) {
    const int* q = kQuads[t / 2];
    const int want[3] = {q[0], t % 2 ? q[2] : q[1], t % 2 ? q[3] : q[2]};
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a)
        CHECK(s.points[3 * s.triangles[3 * t + k] + a] == kCube[want[k]][a]);
  }
}

TEST_CASE("STL: ASCII with upper case keywords, CRLF, -0 welded with 0, several solids") {
  const Surface s = parse(
      "SOLID T\r\nFACET NORMAL 0 0 1\r\nOUTER LOOP\r\nVERTEX 0 0 0\r\nVERTEX 1 0 0\r\n"
      "VERTEX 0 1 0\r\nENDLOOP\r\nENDFACET\r\nENDSOLID T\r\n"
      "solid u\nfacet normal 0 0 1\nouter loop\nvertex -0 0 0\nvertex 0 1 0\nvertex 0 0 1e-3\n"
      "endloop\nendfacet\nendsolid u\n",
      STL);
  CHECK(s.num_vertices() == 4);
  CHECK(s.triangles == std::vector<uint32_t>{0, 1, 2, 0, 2, 3});
  CHECK(s.points[9 + 2] == 1e-3);
}

TEST_CASE("STL: binary, whose header starts with \"solid\", welded to 8 vertices") {
  for (const char* header : {"solid cube, binary all the same", "binary cube"}) {
    const Surface s = parse(cube_stl_binary(header), STL);
    REQUIRE(s.num_vertices() == 8);
    REQUIRE(s.num_triangles() == 12);
    for (size_t t = 0; t < 12; ++t) {
      const int* q = kQuads[t / 2];
      const int want[3] = {q[0], t % 2 ? q[2] : q[1], t % 2 ? q[3] : q[2]};
      for (int k = 0; k < 3; ++k)
        for (int a = 0; a < 3; ++a)
          CHECK(s.points[3 * s.triangles[3 * t + k] + a] == kCube[want[k]][a]);
    }
  }
  // Float coordinates convert exactly.
  std::string one(80, ' ');
  put<uint32_t>(one, 1);
  for (float f : {0.f, 0.f, 0.f, 0.1f, 0.2f, 0.3f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f})
    put<float>(one, f);
  put<uint16_t>(one, 0);
  const Surface s = parse(one, STL);
  CHECK(s.points[0] == double(0.1f));
  CHECK(s.points[2] == double(0.3f));
  CHECK(s.num_vertices() == 3);
}

TEST_CASE("STL: binary with bytes after its triangles, when its header is not \"solid\"") {
  const Surface s = parse(cube_stl_binary("binary") + std::string(7, '\0'), STL);
  CHECK(s.num_vertices() == 8);
  CHECK(s.num_triangles() == 12);
}

TEST_CASE("STL: malformed files") {
  SUBCASE("binary: the count says more than the file holds") {
    std::string b = cube_stl_binary("binary");
    b[80] = char(200);  // 200 triangles announced, 12 present
    const std::string m = error_of(b, STL, "b.stl");
    CHECK_HAS(m, "b.stl: byte 80:");
    CHECK_HAS(m, "200 triangles");
    CHECK_HAS(m, "truncated");
    const std::string t = error_of(b.substr(0, 84 + 50 * 3 + 20), STL, "b.stl");
    CHECK_HAS(t, "b.stl: byte 80:");
  }
  SUBCASE("binary: too short") {
    CHECK_HAS(error_of(std::string(40, '\0'), STL, "s.stl"), "s.stl: byte 0: not an STL file");
  }
  SUBCASE("binary: NaN and infinite coordinates") {
    std::string b = cube_stl_binary("solid");
    // Triangle 1, vertex 2, y: 84 + 50 + 12 (normal) + 24 + 4.
    const size_t at = 84 + 50 + 12 + 24 + 4;
    const float nan = std::nanf("");
    poke<float>(b, at, nan);
    const std::string m = error_of(b, STL, "n.stl");
    CHECK_HAS(m, "n.stl: byte 174:");
    CHECK_HAS(m, "y coordinate of vertex 2 of triangle 1 is not finite");
    const float inf = INFINITY;
    b = cube_stl_binary("x");
    poke(b, 84 + 50 * 11 + 12, inf);
    CHECK_HAS(error_of(b, STL), "t: byte 646: the x coordinate of vertex 0 of triangle 11");
  }
  SUBCASE("ASCII: truncated") {
    const std::string a = cube_stl_ascii();
    const std::string cut = a.substr(0, a.find("endloop", 500));
    const std::string m = error_of(cut, STL, "a.stl");
    CHECK_HAS(m, "a.stl:");
    CHECK_HAS(m, "unexpected end of file in facet");
    CHECK_HAS(error_of("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0", STL),
              "t:5: a vertex in facet 0 has fewer than 3 coordinates");
  }
  SUBCASE("ASCII: bad tokens and numbers") {
    const std::string head =
        "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n";
    CHECK_HAS(
        error_of(head + "vertex 0 one 0\nendloop\nendfacet\n", STL, "a.stl"),
        "a.stl:6: expected a number for the coordinate of a vertex in facet 0, found \"one\"");
    CHECK_HAS(error_of(head + "vertex 0 nan 0\nendloop\nendfacet\n", STL, "a.stl"),
              "a.stl:6: the coordinate of a vertex in facet 0 is not finite");
    CHECK_HAS(error_of(head + "vertx 0 0 0\nendloop\nendfacet\n", STL, "a.stl"),
              "a.stl:6: expected \"vertex\" or \"endloop\" in facet 0, found \"vertx\"");
    CHECK_HAS(error_of(head + "endloop\nendfacet\n", STL, "a.stl"),
              "a.stl:6: facet 0 has 2 vertices (at least 3 needed)");
    CHECK_HAS(error_of("solid x\nfacet normal 0 0 1\nouter loops\n", STL),
              "t:3: expected \"loop\" in facet 0, found \"loops\"");
    CHECK_HAS(error_of("solid x\nfacets\n", STL), "t:2: expected \"facet\" or \"endsolid\"");
  }
  SUBCASE("empty") { CHECK_HAS(error_of("", STL, "e.stl"), "e.stl: empty file"); }
}

// --------------------------------------------------------------------------- PLY

namespace {

std::string ply_cube_header(const char* format, const char* coord_type, const char* count_type,
                            const char* index_type, const char* list_name) {
  return std::string("ply\nformat ") + format + " 1.0\ncomment a cube\nobj_info test\n" +
         "element vertex 8\nproperty " + coord_type + " x\nproperty " + coord_type +
         " y\nproperty " + coord_type + " z\n" + "element face 6\nproperty list " + count_type +
         " " + index_type + " " + list_name + "\nend_header\n";
}

// Binary cube data: vertices as T, faces as (C count, I indices).
template <class T, class C, class I>
std::string ply_cube_data(bool big) {
  std::string s;
  for (const auto& p : kCube)
    for (double c : p) put<T>(s, T(c), big);
  for (const auto& q : kQuads) {
    put<C>(s, C(4), big);
    for (int v : q) put<I>(s, I(v), big);
  }
  return s;
}

std::string ply_cube_ascii_data() {
  std::string s;
  for (const auto& p : kCube) s += g(p[0]) + " " + g(p[1]) + " " + g(p[2]) + "\n";
  for (const auto& q : kQuads)
    s += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) +
         " " + std::to_string(q[3]) + "\n";
  return s;
}

}  // namespace

TEST_CASE("PLY: ASCII cube") {
  check_cube(parse(
      ply_cube_header("ascii", "float", "uchar", "int", "vertex_indices") + ply_cube_ascii_data(),
      PLY));
  check_cube(parse(
      ply_cube_header("ascii", "double", "uint8", "uint32", "vertex_index") + ply_cube_ascii_data(),
      PLY));
}

TEST_CASE("PLY: binary little endian, float and double, uchar/int and int/uint") {
  check_cube(
      parse(ply_cube_header("binary_little_endian", "float", "uchar", "int", "vertex_indices") +
                ply_cube_data<float, uint8_t, int32_t>(false),
            PLY));
  check_cube(
      parse(ply_cube_header("binary_little_endian", "double", "int", "uint", "vertex_index") +
                ply_cube_data<double, int32_t, uint32_t>(false),
            PLY));
  check_cube(parse(
      ply_cube_header("binary_little_endian", "float64", "uint16", "int16", "vertex_indices") +
          ply_cube_data<double, uint16_t, int16_t>(false),
      PLY));
  check_cube(
      parse(ply_cube_header("binary_little_endian", "float32", "int8", "uint8", "vertex_indices") +
                ply_cube_data<float, int8_t, uint8_t>(false),
            PLY));
}

TEST_CASE("PLY: binary big endian") {
  check_cube(parse(ply_cube_header("binary_big_endian", "float", "uchar", "int", "vertex_indices") +
                       ply_cube_data<float, uint8_t, int32_t>(true),
                   PLY));
  check_cube(
      parse(ply_cube_header("binary_big_endian", "double", "ushort", "uint", "vertex_index") +
                ply_cube_data<double, uint16_t, uint32_t>(true),
            PLY));
}

TEST_CASE("PLY: extra properties and elements are skipped, in any order") {
  // An element with a list before the vertices, extra vertex properties
  // around the coordinates (z before x), a texture list before the indices,
  // an edge element after the faces; binary and ASCII.
  const std::string header =
      "ply\nformat FORMAT 1.0\n"
      "element material 2\nproperty uchar id\nproperty list uchar float rgba\n"
      "element vertex 8\nproperty double nx\nproperty float z\nproperty uchar red\n"
      "property float y\nproperty float x\nproperty list int short extra\n"
      "element face 6\nproperty uchar flags\nproperty list uchar float texcoord\n"
      "property list uchar uint vertex_indices\nproperty int16 group\n"
      "element edge 2\nproperty int vertex1\nproperty int vertex2\n"
      "end_header\n";
  for (int big = 0; big < 2; ++big) {
    const bool b = big == 1;
    std::string h = header;
    h.replace(h.find("FORMAT"), 6, b ? "binary_big_endian" : "binary_little_endian");
    std::string d;
    for (int m = 0; m < 2; ++m) {
      put<uint8_t>(d, uint8_t(m), b);
      put<uint8_t>(d, uint8_t(m + 1), b);
      for (int k = 0; k <= m; ++k) put<float>(d, 0.5f, b);
    }
    for (int i = 0; i < 8; ++i) {
      put<double>(d, 9.0, b);
      put<float>(d, float(kCube[i][2]), b);
      put<uint8_t>(d, 255, b);
      put<float>(d, float(kCube[i][1]), b);
      put<float>(d, float(kCube[i][0]), b);
      put<int32_t>(d, i % 3, b);
      for (int k = 0; k < i % 3; ++k) put<int16_t>(d, -7, b);
    }
    for (const auto& q : kQuads) {
      put<uint8_t>(d, 1, b);
      put<uint8_t>(d, 2, b);
      put<float>(d, 0.25f, b);
      put<float>(d, 0.75f, b);
      put<uint8_t>(d, 4, b);
      for (int v : q) put<uint32_t>(d, uint32_t(v), b);
      put<int16_t>(d, -1, b);
    }
    for (int e = 0; e < 2; ++e) {
      put<int32_t>(d, 0, b);
      put<int32_t>(d, 1, b);
    }
    check_cube(parse(h + d, PLY));
  }
  std::string h = header;
  h.replace(h.find("FORMAT"), 6, "ascii");
  std::string d = "0 1 0.5\n1 2 0.5 0.5\n";
  for (int i = 0; i < 8; ++i) {
    d += "9 " + g(kCube[i][2]) + " 255 " + g(kCube[i][1]) + " " + g(kCube[i][0]) + " " +
         std::to_string(i % 3);
    for (int k = 0; k < i % 3; ++k) d += " -7";
    d += "\n";
  }
  for (const auto& q : kQuads)
    d += "1 2 0.25 0.75 4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " +
         std::to_string(q[2]) + " " + std::to_string(q[3]) + " -1\n";
  d += "0 1\n0 1\n";
  check_cube(parse(h + d, PLY));
}

TEST_CASE("PLY: CRLF header, faces before vertices") {
  const Surface s = parse(
      "ply\r\nformat ascii 1.0\r\nelement face 1\r\nproperty list uchar int vertex_indices\r\n"
      "element vertex 3\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
      "end_header\r\n3 2 1 0\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n",
      PLY);
  CHECK(s.triangles == std::vector<uint32_t>{2, 1, 0});
  CHECK(s.points == std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1, 0});
}

TEST_CASE("PLY: malformed headers") {
  const std::string v3 = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string f1 = "element face 1\nproperty list uchar int vertex_indices\n";
  CHECK_HAS(error_of("PLY\n", PLY, "h.ply"), "h.ply:1: not a PLY file");
  CHECK_HAS(error_of("ply\nformat ascii 1.0\n" + v3 + f1, PLY, "h.ply"),
            "h.ply:8: unexpected end of file: the PLY header has no end_header line");
  CHECK_HAS(error_of("ply\nformat binary 1.0\n" + v3 + f1 + "end_header\n", PLY, "h.ply"),
            "h.ply:2: unknown PLY format \"binary\"");
  CHECK_HAS(error_of("ply\n" + v3 + f1 + "end_header\n", PLY, "h.ply"),
            "h.ply:8: the PLY header has no format line");
  CHECK_HAS(
      error_of("ply\nformat ascii 1.0\nelement vertex 3\nproperty float64x x\n", PLY, "h.ply"),
      "h.ply:4: unknown property type \"float64x\"");
  CHECK_HAS(error_of("ply\nformat ascii 1.0\nelement vertex -3\n", PLY, "h.ply"),
            "h.ply:3: expected a non-negative integer count");
  CHECK_HAS(error_of("ply\nformat ascii 1.0\nproperty float x\n", PLY),
            "t:3: a property before any element");
  CHECK_HAS(error_of("ply\nformat ascii 1.0\nelemnt vertex 3\n", PLY),
            "t:3: unexpected PLY header line");
  CHECK_HAS(error_of("ply\nformat ascii 1.0\n" + f1 + "end_header\n", PLY),
            "t:5: the PLY header declares no vertex element");
  CHECK_HAS(error_of("ply\nformat ascii 1.0\n" + v3 + "end_header\n", PLY), "no face element");
  CHECK_HAS(
      error_of("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n" +
                   f1 + "end_header\n",
               PLY),
      "t:3: the vertex element has no z property");
  CHECK_HAS(error_of("ply\nformat ascii 1.0\n" + v3 +
                         "element face 1\nproperty list uchar int indices\nend_header\n",
                     PLY),
            "t:7: the face element has no vertex_indices (or vertex_index) list property");
  CHECK_HAS(error_of("ply\nformat ascii 1.0\n" + v3 +
                         "element face 1\nproperty list uchar float vertex_indices\nend_header\n",
                     PLY),
            "t:8: face property vertex_indices must have an integer item type");
  CHECK_HAS(error_of("ply\nformat ascii 1.0\n" + v3 +
                         "element face 1\nproperty list float int vertex_indices\nend_header\n",
                     PLY),
            "t:8: the length type of list \"vertex_indices\" must be an integer type");
  CHECK_HAS(error_of("ply\nformat ascii 1.0\nelement vertex 99999999999\nproperty float "
                     "x\nproperty float y\nproperty float z\n" +
                         f1 + "end_header\n",
                     PLY),
            "t:3: too many vertices");
}

TEST_CASE("PLY: malformed binary data, with byte offsets") {
  const std::string h =
      ply_cube_header("binary_little_endian", "float", "uchar", "int", "vertex_indices");
  const std::string d = ply_cube_data<float, uint8_t, int32_t>(false);
  const size_t v0 = h.size(), f0 = h.size() + 8 * 12;  // vertex and face data start
  SUBCASE("truncated in the faces") {
    const std::string m = error_of(h + d.substr(0, d.size() - 3), PLY, "b.ply");
    CHECK_HAS(m, "b.ply: byte " + std::to_string(v0 + d.size() - 17) + ":");
    CHECK_HAS(m, "list vertex_indices of face 5 declares 4 items");
    CHECK_HAS(m, "truncated");
  }
  SUBCASE("counts larger than the file can hold") {
    std::string big = h;
    big.replace(big.find("vertex 8"), 8, "vertex 800000000");
    const std::string m = error_of(big + d, PLY, "b.ply");
    CHECK_HAS(m, "b.ply: byte " + std::to_string(v0 + 8) + ":");
    CHECK_HAS(m, "element vertex declares 800000000 items");
    std::string faces = h;
    faces.replace(faces.find("face 6"), 6, "face 6000000000000");
    const std::string f = error_of(faces + d, PLY, "b.ply");
    CHECK_HAS(f, "b.ply: byte " + std::to_string(faces.size() + 8 * 12) + ":");
    CHECK_HAS(f, "element face declares 6000000000000 items");
  }
  SUBCASE("a huge list on a skipped element") {
    const std::string hh =
        "ply\nformat binary_little_endian 1.0\nelement junk 1\nproperty list uint double data\n" +
        h.substr(h.find("element vertex"));
    std::string dd;
    put<uint32_t>(dd, 4000000000u);
    const std::string m = error_of(hh + dd + d, PLY, "b.ply");
    CHECK_HAS(m, "b.ply: byte " + std::to_string(hh.size()) +
                     ": list data of junk 0 declares 4000000000 items");
  }
  SUBCASE("vertex index out of range or negative") {
    std::string bad = d;
    const int32_t i = 4000, n = -2;
    poke(bad, 8 * 12 + 17 * 3 + 1 + 8, i);  // face 3, index 2
    const std::string m = error_of(h + bad, PLY, "b.ply");
    CHECK_HAS(m, "b.ply: byte " + std::to_string(f0 + 17 * 3 + 1 + 8) +
                     ": vertex index 4000 out of range (the file has 8 vertices)");
    poke(bad, 8 * 12 + 1, n);
    CHECK_HAS(error_of(h + bad, PLY, "b.ply"),
              "b.ply: byte " + std::to_string(f0 + 1) + ": vertex index -2 out of range");
  }
  SUBCASE("NaN and infinite coordinates") {
    std::string bad = d;
    const float nan = std::nanf(""), inf = -INFINITY;
    poke(bad, 12 * 5 + 8, nan);
    const std::string m = error_of(h + bad, PLY, "b.ply");
    CHECK_HAS(m, "b.ply: byte " + std::to_string(v0 + 12 * 5 + 8) +
                     ": the z coordinate of vertex 5 is not finite");
    bad = d;
    poke(bad, 0, inf);
    CHECK_HAS(error_of(h + bad, PLY, "b.ply"),
              "b.ply: byte " + std::to_string(v0) + ": the x coordinate of vertex 0");
  }
  SUBCASE("faces with fewer than 3 vertices") {
    std::string bad = d;
    bad[8 * 12 + 17 * 2] = 2;
    CHECK_HAS(error_of(h + bad, PLY, "b.ply"),
              "b.ply: byte " + std::to_string(f0 + 17 * 2) + ": face 2 has 2 vertices");
    const std::string hs =
        ply_cube_header("binary_little_endian", "float", "char", "int", "vertex_indices");
    bad[8 * 12 + 17 * 2] = char(-1);
    CHECK_HAS(error_of(hs + bad, PLY), "negative length -1 of list vertex_indices of face 2");
  }
  SUBCASE("no data at all") {
    CHECK_HAS(error_of(h, PLY, "b.ply"),
              "b.ply: byte " + std::to_string(v0) + ": element vertex declares 8 items");
  }
}

TEST_CASE("PLY: malformed ASCII data, with line numbers") {
  const std::string h = ply_cube_header("ascii", "float", "uchar", "int", "vertex_indices");
  const std::string d = ply_cube_ascii_data();
  // The header has 11 lines; vertex i is on line 12 + i, face j on 20 + j.
  auto replace_line = [&](int line, const std::string& text) {
    std::string all = h + d;
    size_t b = 0;
    for (int i = 1; i < line; ++i) b = all.find('\n', b) + 1;
    const size_t e = all.find('\n', b);
    return all.replace(b, e - b, text);
  };
  CHECK_HAS(error_of(replace_line(14, "0 x 0"), PLY, "a.ply"),
            "a.ply:14: expected a number for the y coordinate of vertex 2, found \"x\"");
  CHECK_HAS(error_of(replace_line(14, "0 0 nan"), PLY, "a.ply"),
            "a.ply:14: the z coordinate of vertex 2 is not finite");
  CHECK_HAS(error_of(replace_line(14, "0 0"), PLY, "a.ply"),
            "a.ply:14: the line of vertex 2 ends before its property z");
  CHECK_HAS(error_of(replace_line(22, "4 0 1 2 8"), PLY, "a.ply"),
            "a.ply:22: vertex index 8 out of range (the file has 8 vertices)");
  CHECK_HAS(error_of(replace_line(22, "4 0 -1 2 3"), PLY, "a.ply"),
            "a.ply:22: vertex index -1 out of range");
  CHECK_HAS(error_of(replace_line(22, "2 0 1"), PLY, "a.ply"),
            "a.ply:22: face 2 has 2 vertices (at least 3 needed)");
  CHECK_HAS(error_of(replace_line(22, "4 0 1 2"), PLY, "a.ply"),
            "a.ply:22: face 2 lists 3 of its 4 vertex indices");
  CHECK_HAS(error_of(replace_line(22, "4 0 1 2 a"), PLY, "a.ply"),
            "a.ply:22: expected an integer for the vertex index in face 2, found \"a\"");
  const std::string all = h + d;
  CHECK_HAS(error_of(all.substr(0, all.find("4 0 4 6 2")), PLY, "a.ply"),
            "a.ply:23: unexpected end of file after 4 of 6 face items");
  std::string big = all;
  big.replace(big.find("face 6"), 6, "face 6000");
  CHECK_HAS(error_of(big, PLY, "a.ply"),
            "a.ply:25: unexpected end of file after 6 of 6000 face items");
}

TEST_CASE("PLY: empty") { CHECK_HAS(error_of("", PLY, "e.ply"), "e.ply: empty file"); }

// --------------------------------------------------------------------------- files

TEST_CASE("read_surface: files of every format, extension case-insensitive") {
  TempDir dir;
  check_cube(vtm::read_surface(dir.write("cube.off", cube_off())));
  check_cube(vtm::read_surface(dir.write("CUBE.OFF", cube_off("COFF"))));
  CHECK(vtm::read_surface(dir.write("cube.Stl", cube_stl_binary("solid x"))).num_vertices() == 8);
  CHECK(vtm::read_surface(dir.write("cube.stl", cube_stl_ascii())).num_vertices() == 8);
  check_cube(vtm::read_surface(dir.write(
      "cube.ply", ply_cube_header("binary_big_endian", "float", "uchar", "int", "vertex_indices") +
                      ply_cube_data<float, uint8_t, int32_t>(true))));
  const Surface obj =
      vtm::read_surface(dir.write("tri.v2.obj", "v 0 0 0\nv 1.5 0 0\nv 0 2.25 0\nf 1 2 3\n"));
  CHECK(obj.points == std::vector<double>{0, 0, 0, 1.5, 0, 0, 0, 2.25, 0});
  CHECK(obj.triangles == std::vector<uint32_t>{0, 1, 2});
  // A message names the path given.
  const std::string path = dir.write("bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  try {
    vtm::read_surface(path);
    FAIL("no exception");
  } catch (const Error& e) {
    CHECK(e.code() == Error::Code::BadInput);
    CHECK_HAS(e.what(), path + ":6: vertex index 3 out of range (the file has 3 vertices)");
  }
}

TEST_CASE("read_surface: missing files, directories and unknown extensions") {
  TempDir dir;
  const std::string missing = (dir.path / "missing.off").string();
  try {
    vtm::read_surface(missing);
    FAIL("no exception");
  } catch (const Error& e) {
    CHECK(e.code() == Error::Code::CannotOpen);
    CHECK_HAS(e.what(), missing);
    CHECK_HAS(e.what(), std::strerror(ENOENT));
  }
  const std::string sub = (dir.path / "a.stl").string();
  std::filesystem::create_directories(sub);
  try {
    vtm::read_surface(sub);
    FAIL("no exception");
  } catch (const Error& e) {
    CHECK(e.code() == Error::Code::CannotOpen);
    CHECK_HAS(e.what(), sub);
  }
  for (const char* name : {"mesh.xyz", "mesh", "dir.off/mesh", "mesh.off.gz"}) {
    try {
      vtm::read_surface(name);
      FAIL("no exception");
    } catch (const Error& e) {
      CHECK(e.code() == Error::Code::Usage);
      CHECK_HAS(e.what(), name);
      CHECK_HAS(e.what(), ".off, .obj, .stl, .ply");
    }
  }
  CHECK(vtm::surface_format_from_path("a/b.c/D.PlY") == PLY);
  CHECK(vtm::surface_format_from_path("x.obj") == OBJ);
}

TEST_CASE("OFF: a generated 200k-triangle file parses quickly and exactly") {
  // A grid of n x n vertices, 2 (n-1)^2 triangles.
  const int n = 317;
  std::string off =
      "OFF\n" + std::to_string(n * n) + " " + std::to_string(2 * (n - 1) * (n - 1)) + " 0\n";
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) off += g(i * 0.1) + " " + g(j / 3.0) + " " + g(i * j * 1e-3) + "\n";
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const int a = i * n + j, b = a + 1, c = a + n, d = c + 1;
      off += "3 " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(d) + "\n";
      off += "3 " + std::to_string(a) + " " + std::to_string(d) + " " + std::to_string(c) + "\n";
    }
  const auto t0 = std::chrono::steady_clock::now();
  const Surface s = parse(off, OFF);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  REQUIRE(s.num_vertices() == size_t(n) * n);
  REQUIRE(s.num_triangles() == size_t(2) * (n - 1) * (n - 1));
  CHECK(s.points[3 * (5 * n + 7) + 1] == 7 / 3.0);
  CHECK(s.points[3 * (5 * n + 7) + 2] == 5 * 7 * 1e-3);
  CHECK(s.triangles[3 * 3 + 2] == uint32_t(n + 1));
  CHECK(secs < 1.0);
}
