// Mesh files: write_mesh (vtm.h) in every format and read_mesh
// (vtm/io/io_read_mesh.h).
//
//  - Every format written from a Delaunay mesh of random points (random
//    53-bit coordinates) is read back by meshio (/usr/bin/python3) with the
//    same counts, the same coordinates bit for bit, the same elements and
//    refs, and (VTK, VTU) the per-tet radius_ratio and min_dihedral equal to
//    tet_shape's; the .msh (4.1 and 2.2) is read by gmsh, re-saved as binary
//    MSH 2.2 and compared the same way.
//  - vtm's own reader gives back the mesh written, bit for bit.
//  - Files written by meshio and by gmsh are read by vtm as meshio reads them.
//  - Malformed files: Error(BadInput) with "file:line:" and the problem;
//    every truncation and many byte mutations of valid files either read or
//    throw BadInput (never a crash or another error).
//  - Atomic writes: a write that fails (disk quota via RLIMIT_FSIZE, a bad
//    path, an invalid mesh) throws and leaves the old file(s) untouched and
//    no temporary behind.
#include <doctest/doctest.h>

#include <dirent.h>
#include <signal.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli_run.h"
#include "tests/mesh_fixtures.h"
#include "tests/meshio_read.h"
#include "vtm.h"
#include "vtm/io/io_read_mesh.h"
#include "vtm/report/quality.h"

using vtm_test::coordinate_mismatches;
using vtm_test::element_set;
using vtm_test::meshio_read;
using vtm_test::MeshioMesh;

namespace {

// Gmsh MSH 2.2 binary, as gmsh writes it: nodes by tag, triangles and tets
// with their physical tag (tags turned into 0-based indices by tag order).
struct GmshBinary {
  std::vector<double> points;  // by node tag 1..n
  std::vector<uint32_t> triangles, tets;
  std::vector<int> triangle_refs, tet_refs;
  std::string error;
};

GmshBinary parse_gmsh22_binary(const std::string& bytes) {
  GmshBinary g;
  size_t p = bytes.find("$MeshFormat\n2.2 1 8\n");
  if (p == std::string::npos) return g.error = "no binary 2.2 header", g;
  p += 20;
  int32_t one = 0;
  std::memcpy(&one, &bytes[p], 4);
  if (one != 1) return g.error = "not little endian", g;
  p = bytes.find("$Nodes\n", p);
  if (p == std::string::npos) return g.error = "no $Nodes", g;
  p += 7;
  size_t n = std::strtoul(&bytes[p], nullptr, 10);
  p = bytes.find('\n', p) + 1;
  if (p + n * 28 > bytes.size()) return g.error = "truncated nodes", g;
  std::vector<std::pair<int32_t, std::array<double, 3>>> nodes(n);
  for (size_t i = 0; i < n; ++i, p += 28) {
    std::memcpy(&nodes[i].first, &bytes[p], 4);
    std::memcpy(nodes[i].second.data(), &bytes[p + 4], 24);
  }
  std::sort(nodes.begin(), nodes.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::map<int32_t, uint32_t> index;
  for (size_t i = 0; i < n; ++i) {
    index[nodes[i].first] = uint32_t(i);
    g.points.insert(g.points.end(), nodes[i].second.begin(), nodes[i].second.end());
  }
  p = bytes.find("$Elements\n", p);
  if (p == std::string::npos) return g.error = "no $Elements", g;
  p += 10;
  size_t ne = std::strtoul(&bytes[p], nullptr, 10);
  p = bytes.find('\n', p) + 1;
  auto get = [&](size_t at) {
    int32_t v = 0;
    if (at + 4 <= bytes.size()) std::memcpy(&v, &bytes[at], 4);
    return v;
  };
  for (size_t done = 0; done < ne;) {
    const int32_t type = get(p), count = get(p + 4), ntags = get(p + 8);
    p += 12;
    const int nodes_of = type == 4 ? 4 : type == 2 ? 3 : type == 1 ? 2 : type == 15 ? 1 : -1;
    if (nodes_of < 0 || count <= 0 || ntags < 0) return g.error = "unexpected element block", g;
    for (int32_t e = 0; e < count; ++e) {
      const int ref = ntags > 0 ? get(p + 4) : 0;
      p += 4 * (1 + size_t(ntags));
      std::vector<uint32_t>& out = type == 4 ? g.tets : g.triangles;
      for (int k = 0; k < nodes_of; ++k, p += 4)
        if (type == 4 || type == 2) out.push_back(index.at(get(p)));
      if (type == 4) g.tet_refs.push_back(ref);
      if (type == 2) g.triangle_refs.push_back(ref);
    }
    done += size_t(count);
    if (p > bytes.size()) return g.error = "truncated elements", g;
  }
  return g;
}

// The mesh read by vtm equals the mesh written: points bit for bit, and
// elements (with refs if kept by the format) as sets.
void check_same_mesh(const vtm::TetMesh& got, const vtm::TetMesh& want, bool triangles, bool refs) {
  CHECK(got.num_vertices() == want.num_vertices());
  CHECK(coordinate_mismatches(got.points, want.points) == 0);
  const std::vector<int> none;
  CHECK(element_set<4>(got.tets, refs ? got.tet_refs : none) ==
        element_set<4>(want.tets, refs ? want.tet_refs : none));
  if (triangles) {
    CHECK(element_set<3>(got.triangles, refs ? got.triangle_refs : none) ==
          element_set<3>(want.triangles, refs ? want.triangle_refs : none));
  } else {
    CHECK(got.triangles.empty());
  }
}

}  // namespace

TEST_CASE("every format reads back with vtm's reader, coordinates bit for bit") {
  const std::string dir = vtm_test::temp_dir("formats_vtm");
  for (bool refs : {true, false}) {
    CAPTURE(refs);
    const vtm::TetMesh m = vtm_test::delaunay_mesh(300, 7, refs);
    REQUIRE(vtm::check_mesh(m).empty());
    REQUIRE(m.num_tets() > 1000);
    vtm::WriteOptions msh22;
    msh22.msh22 = true;
    vtm::write_mesh(dir + "/a.mesh", m);
    vtm::write_mesh(dir + "/a.vtk", m);
    vtm::write_mesh(dir + "/a.vtu", m);
    vtm::write_mesh(dir + "/a.msh", m);
    vtm::write_mesh(dir + "/b.msh", m, msh22);
    vtm::write_mesh(dir + "/a.ele", m);
    CHECK(vtm_test::read_file(dir + "/a.mesh").rfind("MeshVersionFormatted 2\n", 0) == 0);
    CHECK(vtm_test::read_file(dir + "/a.msh").rfind("$MeshFormat\n4.1 0 8\n", 0) == 0);
    CHECK(vtm_test::read_file(dir + "/b.msh").rfind("$MeshFormat\n2.2 0 8\n", 0) == 0);
    check_same_mesh(vtm::read_mesh(dir + "/a.mesh"), m, true, true);
    check_same_mesh(vtm::read_mesh(dir + "/a.vtk"), m, false, true);  // region: the tet refs
    // With triangle refs the .vtu lists the triangles too, region their refs.
    check_same_mesh(vtm::read_mesh(dir + "/a.vtu"), m, refs, true);
    check_same_mesh(vtm::read_mesh(dir + "/a.msh"), m, true, true);
    check_same_mesh(vtm::read_mesh(dir + "/b.msh"), m, true, true);
    check_same_mesh(vtm::read_mesh(dir + "/a.ele"), m, true, true);
    check_same_mesh(vtm::read_mesh(dir + "/a.node"), m, true, true);
    // Formats that keep the element order keep it exactly.
    CHECK(vtm::read_mesh(dir + "/a.mesh").tets == m.tets);
    CHECK(vtm::read_mesh(dir + "/a.vtk").tets == m.tets);
    CHECK(vtm::read_mesh(dir + "/a.vtu").tets == m.tets);
    CHECK(vtm::read_mesh(dir + "/a.vtu").tet_refs == m.tet_refs);
    CHECK(vtm::read_mesh(dir + "/a.vtk").tet_refs == m.tet_refs);
    if (refs) {
      CHECK(vtm::read_mesh(dir + "/a.vtu").triangles == m.triangles);
      CHECK(vtm::read_mesh(dir + "/a.vtu").triangle_refs == m.triangle_refs);
    }
    const vtm::TetMesh b = vtm::read_mesh(dir + "/b.msh");
    CHECK(b.tets == m.tets);
    CHECK(b.triangles == m.triangles);
    CHECK(b.tet_refs == m.tet_refs);
  }
}

TEST_CASE(
    "meshio reads every format: same counts, coordinates bit for bit, elements, refs, cell data") {
  const std::string dir = vtm_test::temp_dir("formats_meshio");
  const vtm::TetMesh m = vtm_test::delaunay_mesh(300, 11, true);
  REQUIRE(vtm::check_mesh(m).empty());
  vtm::WriteOptions msh22;
  msh22.msh22 = true;
  const std::vector<std::string> files = {dir + "/m.mesh",  dir + "/m.vtk",   dir + "/m.vtu",
                                          dir + "/m41.msh", dir + "/m22.msh", dir + "/m.ele"};
  for (const std::string& f : files)
    vtm::write_mesh(f, m, f.find("m22") != std::string::npos ? msh22 : vtm::WriteOptions());
  const auto read = meshio_read(files, dir);
  REQUIRE(read.size() == files.size());

  // Cell data expected in the VTK files: tet_shape of each tet, in order.
  std::vector<double> rr, md;
  for (size_t t = 0; t < m.num_tets(); ++t) {
    const double* p[4];
    for (int k = 0; k < 4; ++k) p[k] = &m.points[3 * size_t(m.tets[4 * t + k])];
    const vtm::TetShape s = vtm::tet_shape(p[0], p[1], p[2], p[3]);
    rr.push_back(s.radius_ratio);
    md.push_back(s.min_dihedral);
  }
  for (const std::string& f : files) {
    CAPTURE(f);
    REQUIRE(read.count(f));
    const MeshioMesh& r = read.at(f);
    CHECK(r.points.size() == m.points.size());
    CHECK(coordinate_mismatches(r.points, m.points) == 0);
    const bool vtk = f.find(".vt") != std::string::npos;
    // The .vtk has tets only, meshio reads no .face; the .vtu lists the
    // triangles (the mesh has triangle refs).
    const bool has_triangles =
        f.find(".vtk") == std::string::npos && f.find(".ele") == std::string::npos;
    std::vector<int> tet_refs, tri_refs;
    const std::vector<uint32_t> tets = r.cells("tetra", &tet_refs),
                                tris = r.cells("triangle", &tri_refs);
    CHECK(tets.size() == m.tets.size());
    if (vtk) {
      CHECK(tets == m.tets);  // VTK keeps the order
      CHECK(coordinate_mismatches(r.data("tetra", "radius_ratio"), rr) == 0);
      CHECK(coordinate_mismatches(r.data("tetra", "min_dihedral"), md) == 0);
      CHECK(element_set<4>(tets, {}) == element_set<4>(m.tets, {}));
      const std::vector<double> region = r.data("tetra", "region");
      CHECK(std::vector<int>(region.begin(), region.end()) == m.tet_refs);
      tri_refs.clear();
      for (double x : r.data("triangle", "region")) tri_refs.push_back(int(x));
    } else {
      CHECK(tet_refs.size() == m.num_tets());
      CHECK(element_set<4>(tets, tet_refs) == element_set<4>(m.tets, m.tet_refs));
    }
    if (has_triangles) {
      CHECK(tris.size() == m.triangles.size());
      CHECK(tri_refs.size() == m.triangles.size() / 3);
      CHECK(element_set<3>(tris, tri_refs) == element_set<3>(m.triangles, m.triangle_refs));
    } else {
      CHECK(tris.empty());
    }
  }
  // The radius ratios are not all the same number (the data is real).
  CHECK(*std::min_element(rr.begin(), rr.end()) < 0.5 * *std::max_element(rr.begin(), rr.end()));
}

TEST_CASE(
    "gmsh reads the .msh files (4.1 and 2.2): same counts, coordinates bit for bit, elements, "
    "refs") {
  const std::string dir = vtm_test::temp_dir("formats_gmsh");
  const vtm::TetMesh m = vtm_test::delaunay_mesh(300, 13, true);
  for (bool v22 : {false, true}) {
    CAPTURE(v22);
    vtm::WriteOptions o;
    o.msh22 = v22;
    const std::string in = dir + (v22 ? "/in22.msh" : "/in41.msh"),
                      out = dir + (v22 ? "/out22.msh" : "/out41.msh");
    vtm::write_mesh(in, m, o);
    // Every element has a ref > 0, so gmsh keeps them all (with their
    // physical tags) when it saves; binary keeps every bit of the coordinates.
    const vtm_test::CommandResult r =
        vtm_test::run_command("gmsh '" + in + "' -save -format msh22 -bin -o '" + out + "' 2>&1");
    INFO("gmsh output:\n" << r.out);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("Error") == std::string::npos);
    CHECK(r.out.find("Done reading") != std::string::npos);
    CHECK(r.out.find("Info    : " + std::to_string(m.num_vertices()) + " nodes") !=
          std::string::npos);
    CHECK(r.out.find("Info    : " + std::to_string(m.num_tets() + m.triangles.size() / 3) +
                     " elements") != std::string::npos);
    const GmshBinary g = parse_gmsh22_binary(vtm_test::read_file(out));
    REQUIRE(g.error == "");
    CHECK(g.points.size() == m.points.size());
    // gmsh renumbers the nodes of MSH 2.2 input: match them to vtm's vertices
    // by their exact coordinates (all distinct here), then compare elements.
    std::map<std::array<uint64_t, 3>, uint32_t> by_bits;
    auto bits = [](const double* p) {
      std::array<uint64_t, 3> b;
      std::memcpy(b.data(), p, 24);
      return b;
    };
    for (size_t i = 0; i < m.num_vertices(); ++i) by_bits[bits(&m.points[3 * i])] = uint32_t(i);
    REQUIRE(by_bits.size() == m.num_vertices());
    std::vector<uint32_t> ours(g.points.size() / 3);
    size_t unmatched = 0;
    for (size_t i = 0; i < ours.size(); ++i) {
      auto it = by_bits.find(bits(&g.points[3 * i]));
      if (it == by_bits.end()) {
        ++unmatched;
      } else {
        ours[i] = it->second;
        by_bits.erase(it);  // each vertex once
      }
    }
    CHECK(unmatched == 0);
    REQUIRE(unmatched == 0);
    if (!v22) CHECK(coordinate_mismatches(g.points, m.points) == 0);  // 4.1: tags and order kept
    std::vector<uint32_t> tets, triangles;
    for (uint32_t v : g.tets) tets.push_back(ours[v]);
    for (uint32_t v : g.triangles) triangles.push_back(ours[v]);
    CHECK(tets.size() == m.tets.size());
    CHECK(triangles.size() == m.triangles.size());
    CHECK(element_set<4>(tets, g.tet_refs) == element_set<4>(m.tets, m.tet_refs));
    CHECK(element_set<3>(triangles, g.triangle_refs) ==
          element_set<3>(m.triangles, m.triangle_refs));
  }
}

TEST_CASE("vtm reads files written by meshio and by gmsh as meshio reads them") {
  const std::string dir = vtm_test::temp_dir("formats_foreign");
  const vtm::TetMesh m = vtm_test::delaunay_mesh(200, 17, true);
  vtm::write_mesh(dir + "/src.mesh", m);
  // meshio rewrites it in its own dialects: VTK 5.1 (OFFSETS/CONNECTIVITY),
  // MSH 2.2, Medit, TetGen.
  const std::string convert = dir + "/convert.py";
  vtm_test::write_file(convert, R"PY(
import sys, meshio
d = sys.argv[1]
m = meshio.read(d + "/src.mesh")
meshio.write(d + "/mio.vtk", m, binary=False)
meshio.write(d + "/mio.vtu", m, binary=False)
# meshio cannot read back the MSH it writes with Medit's cell data: give it
# gmsh's own.
refs = m.cell_data["medit:ref"]
g = meshio.Mesh(m.points, m.cells, cell_data={"gmsh:physical": refs, "gmsh:geometrical": refs})
meshio.write(d + "/mio.msh", g, file_format="gmsh22", binary=False)
meshio.write(d + "/mio.mesh", m)
# meshio's TetGen writer fails on cell data with mixed cell types: tets only.
meshio.write(d + "/mio.ele", meshio.Mesh(m.points, [("tetra", m.cells_dict["tetra"])]))
)PY");
  REQUIRE(
      vtm_test::run_command("/usr/bin/python3 " + convert + " " + dir + " 2>/dev/null").exit_code ==
      0);
  // gmsh meshes a box itself.
  vtm_test::write_file(
      dir + "/box.geo",
      "SetFactory(\"OpenCASCADE\");\nBox(1) = {0, 0, 0, 1, 2, 3};\nMesh.MeshSizeMax = 0.5;\n");
  REQUIRE(vtm_test::run_command("gmsh '" + dir + "/box.geo' -3 -o '" + dir +
                                "/gmsh.msh' >/dev/null 2>&1")
              .exit_code == 0);
  REQUIRE(vtm_test::run_command("gmsh '" + dir + "/box.geo' -3 -format msh22 -o '" + dir +
                                "/gmsh22.msh' >/dev/null 2>&1")
              .exit_code == 0);
  REQUIRE(vtm_test::run_command("gmsh '" + dir + "/box.geo' -3 -format vtk -o '" + dir +
                                "/gmsh.vtk' >/dev/null 2>&1")
              .exit_code == 0);

  const std::vector<std::string> files = {dir + "/mio.vtk",    dir + "/mio.vtu", dir + "/mio.msh",
                                          dir + "/mio.mesh",   dir + "/mio.ele", dir + "/gmsh.msh",
                                          dir + "/gmsh22.msh", dir + "/gmsh.vtk"};
  const auto read = meshio_read(files, dir);
  for (const std::string& f : files) {
    CAPTURE(f);
    const vtm::TetMesh v = vtm::read_mesh(f);
    const MeshioMesh& r = read.at(f);
    CHECK(coordinate_mismatches(v.points, r.points) == 0);
    CHECK(element_set<4>(v.tets, {}) == element_set<4>(r.cells("tetra"), {}));
    if (f.find(".vtk") == std::string::npos && f.find(".ele") == std::string::npos)
      CHECK(element_set<3>(v.triangles, {}) == element_set<3>(r.cells("triangle"), {}));
    CHECK(v.num_tets() > 0);
    // meshio's text round-trips too, but in ASCII VTU (12 digits).
    if (f.find("mio") != std::string::npos && f.find(".vtu") == std::string::npos) {
      CHECK(coordinate_mismatches(v.points, m.points) == 0);
      CHECK(element_set<4>(v.tets, {}) == element_set<4>(m.tets, {}));
    }
    if (f.find("mio.vtu") != std::string::npos) {  // medit:ref as the refs
      CHECK(element_set<4>(v.tets, v.tet_refs) == element_set<4>(m.tets, m.tet_refs));
      CHECK(element_set<3>(v.triangles, v.triangle_refs) ==
            element_set<3>(m.triangles, m.triangle_refs));
    }
    // gmsh's and meshio's meshes are valid tet meshes.
    vtm::TetMesh tets_only = v;
    tets_only.triangles.clear();
    tets_only.triangle_refs.clear();
    CHECK(vtm::check_mesh(tets_only) == std::vector<std::string>{});
  }
}

namespace {

// Expects read_mesh_text (or read_tetgen_text) to throw BadInput whose
// message starts with `where` and contains `what`.
template <class F>
void expect_bad(F&& read, const std::string& where, const std::string& what) {
  CAPTURE(where);
  CAPTURE(what);
  try {
    read();
    FAIL("no error");
  } catch (const vtm::Error& e) {
    const std::string msg = e.what();
    CAPTURE(msg);
    CHECK(e.code() == vtm::Error::Code::BadInput);
    CHECK(msg.rfind(where, 0) == 0);
    CHECK(msg.find(what) != std::string::npos);
  }
}

void bad_text(const std::string& text, vtm::MeshFormat format, const std::string& name,
              const std::string& where, const std::string& what) {
  expect_bad([&] { vtm::read_mesh_text(text, name, format); }, where, what);
}

const std::string kMeditHead = "MeshVersionFormatted 2\nDimension 3\n";
const std::string kMeditFour = kMeditHead + "Vertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n";

}  // namespace

TEST_CASE("malformed Medit files: file:line and the problem") {
  using F = vtm::MeshFormat;
  const F M = F::Medit;
  bad_text("", M, "a.mesh", "a.mesh:1:", "expected MeshVersionFormatted");
  bad_text("Vertices 3\n", M, "a.mesh", "a.mesh:1:", "MeshVersionFormatted");
  bad_text("MeshVersionFormatted 7\n", M, "a.mesh", "a.mesh:1:", "unknown MeshVersionFormatted 7");
  bad_text("MeshVersionFormatted 2\n\nDimension 2\n", M, "a.mesh", "a.mesh:3:", "only 3D");
  bad_text("MeshVersionFormatted 2\nVertices\n0\n", M, "a.mesh", "a.mesh:2:", "before Dimension");
  bad_text(kMeditHead + "Vertices\n2\n0 0 0 0\n1 1\n", M, "a.mesh",
           "a.mesh:6:", "unexpected end of file: expected the z coordinate of vertex 2");
  bad_text(kMeditHead + "Vertices\n1\n0 0 x 0\n", M, "a.mesh",
           "a.mesh:5:", "expected a number for the z coordinate of vertex 1, found \"x\"");
  bad_text(kMeditHead + "Vertices\n1\n0 nan 0 0\n", M, "a.mesh",
           "a.mesh:5:", "the y coordinate of vertex 1 is not a finite number");
  bad_text(kMeditHead + "Vertices\n1\n0 1e999 0 0\n", M, "a.mesh", "a.mesh:5:",
           "the y coordinate of vertex 1 \"1e999\" is out of the range of double precision");
  bad_text(kMeditHead + "Vertices\n1\n0 0 -inf 0\n", M, "a.mesh",
           "a.mesh:5:", "is not a finite number (\"-inf\")");
  bad_text(kMeditHead + "Vertices\n1\n0 0 0 0.5\n", M, "a.mesh",
           "a.mesh:5:", "expected an integer for the ref of vertex 1");
  bad_text(kMeditHead + "Vertices\n99999999999\n", M, "a.mesh", "a.mesh:4:", "too large");
  bad_text(kMeditHead + "Vertices\n1000000\n0 0 0 0\n", M, "a.mesh",
           "a.mesh:4:", "does not fit in the rest of the file");
  bad_text(kMeditHead + "Vertices\n-1\n", M, "a.mesh", "a.mesh:4:", "negative number of vertices");
  bad_text(kMeditHead + "Tetrahedra\n0\n", M, "a.mesh", "a.mesh:3:", "before Vertices");
  bad_text(kMeditFour + "Tetrahedra\n1\n1 2 3 5 0\n", M, "a.mesh",
           "a.mesh:11:", "vertex of tetrahedron 1: index 5 is out of range (1..4)");
  bad_text(kMeditFour + "Triangles\n1\n0 1 2 7\n", M, "a.mesh",
           "a.mesh:11:", "vertex of triangle 1: index 0 is out of range (1..4)");
  bad_text(kMeditFour + "Vertices\n0\n", M, "a.mesh", "a.mesh:9:", "a second Vertices section");
  bad_text(kMeditFour + "12 13\n", M, "a.mesh", "a.mesh:9:", "expected a keyword");
  const char with_nul[] = "Vertices\n1\n0 0\0 0 0\n";
  bad_text(kMeditHead + std::string(with_nul, sizeof with_nul - 1), M, "a.mesh",
           "a.mesh:5:", "binary data");
  bad_text("MeshVersionFormatted 2\n", M, "a.mesh", "a.mesh:1:", "expected a Vertices section");
  // Valid: comments, other sections skipped, Dimension on two lines, no End.
  const vtm::TetMesh ok = vtm::read_mesh_text(
      "# comment\nMeshVersionFormatted 1\nDimension\n3\nVertices # four\n4\n0 0 0 1\n1 0 0 1\n0 1 "
      "0 1\n0 0 1 1\n"
      "Corners\n2\n1 2\nEdges\n1\n1 2 0\nTetrahedra\n1\n1 2 3 4 7\n",
      "ok.mesh", M);
  CHECK(ok.num_vertices() == 4);
  CHECK(ok.tets == std::vector<uint32_t>{0, 1, 2, 3});
  CHECK(ok.tet_refs == std::vector<int>{7});
  CHECK(ok.triangles.empty());
}

TEST_CASE("malformed VTK files") {
  const auto V = vtm::MeshFormat::Vtk;
  const std::string head = "# vtk DataFile Version 3.0\ntitle\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  const std::string pts = head + "POINTS 4 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  bad_text("hello\n", V, "v.vtk", "v.vtk:1:", "not a VTK legacy file");
  bad_text("# vtk DataFile Version 3.0\ntitle\nBINARY\n", V, "v.vtk", "v.vtk:3:", "binary VTK");
  bad_text("# vtk DataFile Version 3.0\ntitle\nASCII\nDATASET POLYDATA\n", V, "v.vtk",
           "v.vtk:4:", "only UNSTRUCTURED_GRID");
  bad_text(head + "POINTS 4 double\n0 0 0\n1 0 0\n", V, "v.vtk",
           "v.vtk:7:", "unexpected end of file");
  bad_text(head + "POINTS 2 double\n0 0 0\n1 0 y\n", V, "v.vtk",
           "v.vtk:7:", "the z coordinate of point 1");
  bad_text(pts + "CELLS 1 5\n4 0 1 2 4\n", V, "v.vtk",
           "v.vtk:11:", "point of cell 0: index 4 is out of range (0..3)");
  bad_text(pts + "CELLS 1 6\n4 0 1 2 3\nCELL_TYPES 1\n10\n", V, "v.vtk",
           "v.vtk:10:", "does not match");
  bad_text(pts + "CELLS 1 5\n9 0 1 2 3\n", V, "v.vtk",
           "v.vtk:11:", "overflows the cell list size 5");
  bad_text(pts + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 2\n10\n10\n", V, "v.vtk",
           "v.vtk:12:", "CELL_TYPES lists 2 cells, CELLS 1");
  bad_text(pts + "CELLS 1 4\n3 0 1 2\nCELL_TYPES 1\n10\n", V, "v.vtk",
           "v.vtk:13:", "is a tetrahedron (type 10) with 3 points");
  bad_text(pts + "CELLS 1 5\n4 0 1 2 3\n", V, "v.vtk", "v.vtk:11:", "expected CELL_TYPES");
  bad_text(pts + "CELLS 2 5\nOFFSETS vtktypeint64\n0 4\nCONNECTIVITY vtktypeint64\n0 1 2 3 0\n", V,
           "v.vtk", "v.vtk:10:", "the last offset");
  bad_text(head + "CELLS 0 0\n", V, "v.vtk", "v.vtk:5:", "CELLS before POINTS");
  bad_text(pts + "LINES 3\n", V, "v.vtk", "v.vtk:10:", "unexpected \"LINES\"");
  // Valid: VTK 5.1 offsets, a triangle and a tet, data not named as refs ignored.
  const vtm::TetMesh ok = vtm::read_mesh_text(
      pts +
          "CELLS 3 7\nOFFSETS vtktypeint64\n0 3 7\nCONNECTIVITY vtktypeint64\n0 1 2\n0 1 2 "
          "3\nCELL_TYPES 2\n5\n10\n"
          "CELL_DATA 2\nSCALARS x double\nLOOKUP_TABLE default\n1\nnot-a-number\n",
      "ok.vtk", V);
  CHECK(ok.tets == std::vector<uint32_t>{0, 1, 2, 3});
  CHECK(ok.triangles == std::vector<uint32_t>{0, 1, 2});
  CHECK(ok.tet_refs.empty());
  CHECK(ok.triangle_refs.empty());
}

TEST_CASE("VTK legacy: refs from the cell data, SCALARS or FIELD arrays") {
  const auto V = vtm::MeshFormat::Vtk;
  const std::string cells =
      "# vtk DataFile Version 3.0\ntitle\nASCII\nDATASET UNSTRUCTURED_GRID\n"
      "POINTS 4 double\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
      "CELLS 3 11\n3 0 1 2\n1 3\n4 0 1 2 3\nCELL_TYPES 3\n5\n1\n10\n";
  // vtm's own layout: SCALARS, the refs after other arrays.
  vtm::TetMesh m = vtm::read_mesh_text(cells +
                                           "CELL_DATA 3\nSCALARS radius_ratio double 1\n"
                                           "LOOKUP_TABLE default\n0.5\n0\n0.25\n"
                                           "VECTORS v double\n1 2 3\n4 5 6\n7 8 9\n"
                                           "SCALARS region int\nLOOKUP_TABLE default\n1002\n9\n2\n"
                                           "POINT_DATA 4\nSCALARS region int 1\n"
                                           "LOOKUP_TABLE default\n5 5 5 5\n",
                                       "s.vtk", V);
  CHECK(m.tets == std::vector<uint32_t>{0, 1, 2, 3});
  CHECK(m.triangles == std::vector<uint32_t>{0, 1, 2});
  CHECK(m.tet_refs == std::vector<int>{2});
  CHECK(m.triangle_refs == std::vector<int>{1002});
  // meshio's layout: a FIELD of arrays (floating-point refs, with METADATA).
  m = vtm::read_mesh_text(cells +
                              "CELL_DATA 3\nFIELD FieldData 2\nother 2 3 double\n1 2 3 4 5 6\n"
                              "METADATA\nINFORMATION 0\n\n"
                              "medit:ref 1 3 double\n7.0 0 3\n",
                          "f.vtk", V);
  CHECK(m.tet_refs == std::vector<int>{3});
  CHECK(m.triangle_refs == std::vector<int>{7});
  bad_text(cells + "CELL_DATA 3\nSCALARS ref int 1\nLOOKUP_TABLE default\n1\n2.5\n3\n", V, "r.vtk",
           "r.vtk:22:", "the ref of cell 1 is not an integer");
  bad_text(cells + "CELL_DATA 2\n", V, "c.vtk",
           "c.vtk:18:", "CELL_DATA for 2 cells, CELLS lists 3");
  bad_text(cells + "CELL_DATA 3\nSCALARS region int 1\nLOOKUP_TABLE default\n1\n2\n", V, "e.vtk",
           "e.vtk:22:", "unexpected end of file: expected the region of cell 2");
}

TEST_CASE("VTU: a valid file with a comment, a triangle, a skipped cell and refs") {
  const std::string text =
      "<?xml version=\"1.0\"?>\n<!-- <Piece> in a comment -->\n"
      "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\">\n<UnstructuredGrid>\n"
      "<Piece NumberOfPoints=\"5\" NumberOfCells=\"3\">\n<PointData/>\n"
      "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">"
      "0 0 0 1 0 0 0 1 0 0 0 1 2.5 -1e3 +7</DataArray></Points>\n<Cells>\n"
      "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2 3 4 0 1 2"
      "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format='ascii'>4 5 8"
      "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">10 1 5"
      "</DataArray>\n</Cells>\n<CellData>\n<DataArray type=\"Float64\" Name=\"quality\" "
      "format=\"ascii\">0.5 x y</DataArray>\n<DataArray type=\"Float64\" "
      "Name=\"gmsh:physical\" format=\"ascii\">7 0 8.0</DataArray>\n</CellData>\n</Piece>\n"
      "</UnstructuredGrid>\n</VTKFile>\n";
  const vtm::TetMesh m = vtm::read_mesh_text(text, "ok.vtu", vtm::MeshFormat::Vtu);
  CHECK(m.points == std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 2.5, -1e3, 7});
  CHECK(m.tets == std::vector<uint32_t>{0, 1, 2, 3});
  CHECK(m.triangles == std::vector<uint32_t>{0, 1, 2});
  CHECK(m.tet_refs == std::vector<int>{7});
  CHECK(m.triangle_refs == std::vector<int>{8});
  CHECK(vtm::mesh_format_from_path("x.VTU") == vtm::MeshFormat::Vtu);
}

TEST_CASE("malformed VTU files: file:line and the problem") {
  // Lines: 1 <VTKFile>, 2 <UnstructuredGrid>, 3 <Piece>, then the body.
  auto piece = [](const std::string& np, const std::string& nc, const std::string& body) {
    return "<VTKFile type=\"UnstructuredGrid\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"" +
           np + "\" NumberOfCells=\"" + nc + "\">\n" + body +
           "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  };
  // Lines 4 to 11: the DataArray tag on 5, coordinates on 6 to 9.
  auto points = [](const std::string& xyz, const std::string& attributes) {
    return "<Points>\n<DataArray type=\"Float64\" " + attributes + ">\n" + xyz +
           "\n0 1 0\n0 0 1\n</DataArray>\n</Points>\n";
  };
  const std::string three = "NumberOfComponents=\"3\"";
  const std::string p4 = points("0 0 0\n1 0 0", three + " format=\"ascii\"");
  // Lines 12 to 24: the connectivity values on 15, the offsets tag on 16 and
  // values on 18, the types tag on 19 and values on 21.
  auto cells = [](const std::string& conn, const std::string& offsets, const std::string& types) {
    return "<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\">\n\n" + conn +
           "\n</DataArray><DataArray Name=\"offsets\">\n\n" + offsets +
           "\n</DataArray><DataArray Name=\"types\">\n\n" + types + "\n</DataArray>\n\n</Cells>\n";
  };
  // Line 25.
  auto region = [](const std::string& refs) {
    return "<CellData><DataArray Name=\"region\">" + refs + "</DataArray></CellData>\n";
  };
  const std::string ok = piece("4", "1", p4 + cells("0 1 2 3", "4", "10"));
  CHECK(vtm::read_mesh_text(ok, "u.vtu", vtm::MeshFormat::Vtu).tets ==
        std::vector<uint32_t>{0, 1, 2, 3});
  struct Bad {
    std::string text;
    int line;
    std::string what;
  };
  const std::vector<Bad> cases = {
      {"hello", 1, "not a VTK XML file"},
      {"<VTKFile type=\"PolyData\">", 1, "only UnstructuredGrid"},
      {"\n<VTKFile type=\"Unstr", 2, "unterminated value of attribute type"},
      {"<VTKFile type=UnstructuredGrid>", 1, "is not quoted"},
      {"<!-- open\n", 1, "unterminated <!--"},
      {ok.substr(0, 40) + std::string(1, '\0') + ok.substr(40), 2, "binary data (a NUL byte)"},
      {piece("-1", "0", ""), 3, "NumberOfPoints \"-1\" is not a count"},
      {piece("4", "1", p4), 3, "lack a connectivity"},
      {piece("4", "0", p4 + p4), 13, "a second Points array"},
      {ok + "<Piece NumberOfPoints=\"0\" NumberOfCells=\"0\"/>", 28, "a second Piece"},
      {piece("4", "0", points("0 0 0\n1 0 0", "format=\"binary\" " + three)), 5,
       "only ASCII arrays"},
      {piece("4", "0", points("0 0 0\n1 0 0", "")), 5, "NumberOfComponents=\"3\""},
      {piece("4", "0", points("0 0 0\n1 0 y", three)), 7, "z coordinate of point 1, found \"y\""},
      {piece("4", "0", points("0 0 0\n1 0 1e999", three)), 7, "out of the range of double"},
      {piece("4", "0", points("0 0 0", three)), 5, "holds 9 coordinates, not 3 x 4"},
      {piece("3", "0", p4), 9, "more coordinates than the 3 points"},
      {piece("4", "1", p4 + cells("0 1 2 4", "4", "10")), 15,
       "point of connectivity entry 3: index 4 is out of range (0..3)"},
      {piece("4", "2", p4 + cells("0 1 2 3", "4 3", "10 10")), 18, "must be non-decreasing"},
      {piece("4", "1", p4 + cells("0 1 2 3", "3", "10")), 16,
       "the last offset (3) is not the connectivity size 4"},
      {piece("4", "1", p4 + cells("0 1 2", "3", "10")), 19,
       "cell 0 of type 10 has 3 points, not 4"},
      {piece("4", "2", p4 + cells("0 1 2 3", "4 4", "10")), 19,
       "the types array holds 1 values, not the 2 cells"},
      {piece("4", "1", p4 + cells("0 1 2 3", "4", "10 10")), 21, "more types than the 1 cells"},
      {piece("4", "1", p4 + cells("0 1 2 3", "4", "10") + region("1.5")), 25,
       "the region of cell 0 is not an integer (\"1.5\")"},
      {piece("4", "2", p4 + cells("0 1 2 3", "4 4", "10 1") + region("1")), 25,
       "the ref array holds 1 values, not the 2 cells"},
      {piece("4", "0", p4) + "<AppendedData encoding=\"raw\">_<<", 15,
       "appended (binary) data cannot be read"},
  };
  for (const Bad& c : cases)
    bad_text(c.text, vtm::MeshFormat::Vtu, "u.vtu", "u.vtu:" + std::to_string(c.line) + ":",
             c.what);
}

TEST_CASE("malformed Gmsh files") {
  const auto G = vtm::MeshFormat::Msh;
  const std::string h22 = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  const std::string n22 = h22 + "$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 0 1 0\n9 0 0 1\n$EndNodes\n";
  const std::string h41 = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  bad_text("hello\n", G, "g.msh", "g.msh:1:", "not a Gmsh file");
  bad_text("$MeshFormat\n4.0 0 8\n$EndMeshFormat\n", G, "g.msh",
           "g.msh:2:", "MSH version 4.0 cannot be read");
  bad_text("$MeshFormat\n4.1 1 8\n$EndMeshFormat\n", G, "g.msh", "g.msh:2:", "binary MSH");
  bad_text(h22 + "$Nodes\n2\n1 0 0 0\n", G, "g.msh", "g.msh:6:", "unexpected end of file");
  bad_text(h22 + "$Nodes\n1\n1 0 0\n$EndNodes\n", G, "g.msh",
           "g.msh:6:", "expected 4 numbers for a node");
  bad_text(h22 + "$Nodes\n2\n1 0 0 0\n1 0 0 1\n$EndNodes\n", G, "g.msh",
           "g.msh:7:", "node tag 1 appears twice");
  bad_text(h22 + "$Nodes\n1\n1 0 0 0\n$EndNode\n", G, "g.msh", "g.msh:7:", "expected $EndNodes");
  bad_text(n22 + "$Elements\n1\n1 4 2 0 1 1 2 3 4\n$EndElements\n", G, "g.msh",
           "g.msh:13:", "node of element 1: node tag 4 is not in $Nodes");
  bad_text(n22 + "$Elements\n1\n1 4 2 0 1 1 2 3\n$EndElements\n", G, "g.msh",
           "g.msh:13:", "has 3 nodes, not 4");
  bad_text(n22 + "$Elements\n1\n1 4 7 0 1\n$EndElements\n", G, "g.msh",
           "g.msh:13:", "lists fewer tags than 7");
  bad_text(h22 + "$Elements\n0\n$EndElements\n", G, "g.msh", "g.msh:4:", "$Elements before $Nodes");
  bad_text(n22 + "$Comments\nhello\n", G, "g.msh", "g.msh:12:", "expected $EndComments");
  bad_text(h41 + "$Nodes\n1 2 1 2\n3 1 0 1\n1\n0 0 0\n$EndNodes\n", G, "g.msh",
           "g.msh:5:", "the node blocks hold 1 nodes, not 2");
  bad_text(h41 + "$Nodes\n1 1 1 1\n3 1 0 1\n1\n0 0\n$EndNodes\n", G, "g.msh",
           "g.msh:8:", "expected 3 numbers for node coordinates");
  bad_text(h41 + "$Entities\n0 0 0 1\n1 0 0 0 1 1 1 1\n$EndEntities\n", G, "g.msh",
           "g.msh:6:", "expected at least 9 numbers");
  bad_text(h41 +
               "$Nodes\n1 1 1 1\n3 1 0 1\n1\n0 0 0\n$EndNodes\n$Elements\n1 2 1 2\n3 1 4 1\n1 1 1 "
               "1 1\n$EndElements\n",
           G, "g.msh", "g.msh:11:", "the element blocks hold 1 elements, not 2");
  // Valid 2.2 with sparse node tags, a line element (skipped) and physical tags.
  const vtm::TetMesh ok =
      vtm::read_mesh_text(n22 +
                              "$PhysicalNames\n1\n3 5 \"v\"\n$EndPhysicalNames\n$Elements\n3\n1 1 "
                              "2 0 1 1 2\n2 2 2 3 1 1 2 3\n"
                              "3 4 2 5 1 1 2 3 9\n$EndElements\n",
                          "ok.msh", G);
  CHECK(ok.tets == std::vector<uint32_t>{0, 1, 2, 3});
  CHECK(ok.tet_refs == std::vector<int>{5});
  CHECK(ok.triangles == std::vector<uint32_t>{0, 1, 2});
  CHECK(ok.triangle_refs == std::vector<int>{3});
}

TEST_CASE("malformed TetGen files") {
  auto bad = [](const std::string& node, const std::string& ele, const std::string& face,
                const std::string& where, const std::string& what) {
    expect_bad([&] { vtm::read_tetgen_text(node, "t.node", ele, "t.ele", face, "t.face"); }, where,
               what);
  };
  const std::string node = "# c\n4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n";
  const std::string ele = "1 4 1\n1 1 2 3 4 2\n";
  bad("4 2 0 0\n", ele, "", "t.node:1:", "dimension 2");
  bad("2 3 0 0\n1 0 0 0\n3 0 0 1\n", ele, "", "t.node:3:", "point index 3, expected 2");
  bad("2 3 0 0\n5 0 0 0\n", ele, "", "t.node:2:", "the first point index is 5");
  bad("1 3 1 0\n1 0 0 0\n", ele, "", "t.node:2:", "expected 5 numbers for a point, found 4");
  bad(node, "1 4 0\n1 1 2 3 5\n", "",
      "t.ele:2:", "vertex of tetrahedron 1: index 5 is out of range (1..4)");
  bad(node, "1 4 1\n1 1 2 3 4 2.5\n", "",
      "t.ele:2:", "region attribute of tetrahedron 1 is not an integer");
  bad(node, "2 4 0\n1 1 2 3 4\n", "",
      "t.ele:2:", "unexpected end of file: expected tetrahedron 2 of 2");
  bad(node, "1 6 0\n", "", "t.ele:1:", "6 nodes per tetrahedron");
  bad(node, ele, "1 1\n1 1 2 9 0\n",
      "t.face:2:", "vertex of face 1: index 9 is out of range (1..4)");
  const vtm::TetMesh ok =
      vtm::read_tetgen_text(node, "t.node", ele, "t.ele", "1 1\n1 1 3 2 -1 1 -1\n", "t.face");
  CHECK(ok.tets == std::vector<uint32_t>{0, 1, 2, 3});
  CHECK(ok.tet_refs == std::vector<int>{2});
  CHECK(ok.triangles == std::vector<uint32_t>{0, 2, 1});
  CHECK(ok.triangle_refs == std::vector<int>{-1});
  // 0-based files.
  const vtm::TetMesh zero =
      vtm::read_tetgen_text("4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n", "z.node",
                            "1 4 0\n0 0 1 2 3\n", "z.ele", "", "z.face");
  CHECK(zero.tets == std::vector<uint32_t>{0, 1, 2, 3});
}

TEST_CASE("read_mesh: formats by extension, unreadable files") {
  CHECK(vtm::mesh_format_from_path("a/b.MESH") == vtm::MeshFormat::Medit);
  CHECK(vtm::mesh_format_from_path("b.vtk") == vtm::MeshFormat::Vtk);
  CHECK(vtm::mesh_format_from_path("b.vtu") == vtm::MeshFormat::Vtu);
  CHECK(vtm::mesh_format_from_path("b.msh") == vtm::MeshFormat::Msh);
  CHECK(vtm::mesh_format_from_path("b.ele") == vtm::MeshFormat::TetGen);
  CHECK(vtm::mesh_format_from_path("b.node") == vtm::MeshFormat::TetGen);
  auto code = [](auto&& f) {
    try {
      f();
    } catch (const vtm::Error& e) {
      return e.code();
    }
    return vtm::Error::Code::Internal;
  };
  CHECK(code([] { vtm::mesh_format_from_path("x.stl"); }) == vtm::Error::Code::Usage);
  CHECK(code([] { vtm::mesh_format_from_path("dir.mesh/x"); }) == vtm::Error::Code::Usage);
  CHECK(code([] { vtm::read_mesh("/nonexistent/x.mesh"); }) == vtm::Error::Code::CannotOpen);
  CHECK(code([] { vtm::read_mesh_text("", "x", vtm::MeshFormat::TetGen); }) ==
        vtm::Error::Code::Usage);
  const std::string dir = vtm_test::temp_dir("formats_open");
  vtm_test::write_file(dir + "/only.node", "4 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n");
  CHECK(code([&] { vtm::read_mesh(dir + "/only.ele"); }) ==
        vtm::Error::Code::CannotOpen);  // no .ele
  CHECK(code([&] { vtm::read_mesh(dir + ".mesh"); }) == vtm::Error::Code::CannotOpen);
  // A directory named like a mesh cannot be read.
  REQUIRE(vtm_test::run_command("mkdir '" + dir + "/d.mesh'").exit_code == 0);
  CHECK(code([&] { vtm::read_mesh(dir + "/d.mesh"); }) == vtm::Error::Code::CannotOpen);
}

TEST_CASE("truncated and mutated files read or fail with BadInput, never anything else") {
  vtm::TetMesh m = vtm_test::cube_mesh(-0.5, 1.25);
  m.triangles = vtm::boundary_triangles(m);
  m.triangle_refs.assign(m.triangles.size() / 3, 4);
  m.tet_refs.assign(m.num_tets(), 2);
  const std::string dir = vtm_test::temp_dir("formats_fuzz");
  vtm::WriteOptions msh22;
  msh22.msh22 = true;
  vtm::write_mesh(dir + "/c.mesh", m);
  vtm::write_mesh(dir + "/c.vtk", m);
  vtm::write_mesh(dir + "/c.vtu", m);
  vtm::write_mesh(dir + "/c.msh", m);
  vtm::write_mesh(dir + "/c22.msh", m, msh22);
  vtm::write_mesh(dir + "/c.ele", m);
  struct Case {
    std::string file;
    vtm::MeshFormat format;
  };
  const std::vector<Case> cases = {
      {"c.mesh", vtm::MeshFormat::Medit},  {"c.vtk", vtm::MeshFormat::Vtk},
      {"c.vtu", vtm::MeshFormat::Vtu},     {"c.msh", vtm::MeshFormat::Msh},
      {"c22.msh", vtm::MeshFormat::Msh},   {"c.ele", vtm::MeshFormat::TetGen},
      {"c.node", vtm::MeshFormat::TetGen}, {"c.face", vtm::MeshFormat::TetGen}};
  const std::string node = vtm_test::read_file(dir + "/c.node"),
                    ele = vtm_test::read_file(dir + "/c.ele"),
                    face = vtm_test::read_file(dir + "/c.face");
  size_t ok = 0, bad = 0, other = 0;
  auto attempt = [&](const Case& c, const std::string& text) {
    try {
      vtm::TetMesh r;
      if (c.format != vtm::MeshFormat::TetGen)
        r = vtm::read_mesh_text(text, c.file, c.format);
      else if (c.file == "c.node")
        r = vtm::read_tetgen_text(text, "c.node", ele, "c.ele", face, "c.face");
      else if (c.file == "c.ele")
        r = vtm::read_tetgen_text(node, "c.node", text, "c.ele", face, "c.face");
      else
        r = vtm::read_tetgen_text(node, "c.node", ele, "c.ele", text, "c.face");
      // Whatever was read has its indices in range.
      for (uint32_t v : r.tets) other += v >= r.num_vertices();
      for (uint32_t v : r.triangles) other += v >= r.num_vertices();
      vtm::check_mesh(r);
      ++ok;
    } catch (const vtm::Error& e) {
      const std::string msg = e.what();
      const bool named = c.format == vtm::MeshFormat::TetGen
                             ? msg.rfind("c.node:", 0) == 0 || msg.rfind("c.ele:", 0) == 0 ||
                                   msg.rfind("c.face:", 0) == 0
                             : msg.rfind(c.file + ":", 0) == 0;
      if (e.code() == vtm::Error::Code::BadInput && named)
        ++bad;
      else
        ++other;
    } catch (...) {
      ++other;
    }
  };
  for (const Case& c : cases) {
    const std::string text = vtm_test::read_file(dir + "/" + c.file);
    REQUIRE(text.size() > 50);
    for (size_t n = 0; n < text.size(); ++n) attempt(c, text.substr(0, n));
    const char subst[] = {'9', '-', 'x', '\n', ' ', '$', '.', '#', '0'};
    for (size_t i = 0; i < text.size(); ++i)
      for (char s : subst) {
        std::string t = text;
        t[i] = s;
        attempt(c, t);
      }
  }
  CHECK(other == 0);
  CHECK(bad > 1000);
  CHECK(ok > 100);
}

namespace {

// Lowers the file size limit for the life of the object (writes beyond it
// fail with EFBIG; SIGXFSZ is ignored), as a full disk would.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &old_);
    old_handler_ = signal(SIGXFSZ, SIG_IGN);
    rlimit r = old_;
    r.rlim_cur = bytes;
    ok_ = setrlimit(RLIMIT_FSIZE, &r) == 0;
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    signal(SIGXFSZ, old_handler_);
  }
  bool ok() const { return ok_; }

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
  bool ok_ = false;
};

using vtm_test::list_dir;

vtm::Error::Code write_error(const std::string& path, const vtm::TetMesh& m) {
  try {
    vtm::write_mesh(path, m);
  } catch (const vtm::Error& e) {
    return e.code();
  }
  return vtm::Error::Code::Internal;  // no error: not what the tests expect
}

}  // namespace

TEST_CASE("atomic writes: a failed write leaves the old file untouched and no temporary") {
  const std::string dir = vtm_test::temp_dir("formats_atomic");
  vtm::TetMesh small = vtm_test::cube_mesh();
  small.triangles = vtm::boundary_triangles(small);
  const vtm::TetMesh big = vtm_test::delaunay_mesh(2000, 5, true);
  for (const std::string ext : {".mesh", ".vtk", ".vtu", ".msh", ".ele"}) {
    CAPTURE(ext);
    const std::string path = dir + "/out" + ext;
    vtm::write_mesh(path, small);
    const std::vector<std::string> files = list_dir(dir);
    const std::string old = vtm_test::read_file(path);
    REQUIRE(old.size() < 16384);
    {
      FileSizeLimit limit(32768);  // the big mesh needs far more
      REQUIRE(limit.ok());
      CHECK(write_error(path, big) == vtm::Error::Code::CannotCreate);
    }
    CHECK(vtm_test::read_file(path) == old);
    CHECK(list_dir(dir) == files);  // no temporary left, nothing else created
    // An invalid mesh is refused before anything is opened.
    vtm::TetMesh broken = big;
    broken.tets.back() = uint32_t(broken.num_vertices());
    CHECK(write_error(path, broken) == vtm::Error::Code::BadInput);
    vtm::TetMesh nan = small;
    nan.points[4] = std::nan("");
    CHECK(write_error(path, nan) == vtm::Error::Code::BadInput);
    vtm::TetMesh bad_refs = small;
    bad_refs.tet_refs = {1, 2};
    CHECK(write_error(path, bad_refs) == vtm::Error::Code::BadInput);
    CHECK(vtm_test::read_file(path) == old);
    CHECK(list_dir(dir) == files);
    // A path that cannot be created: its "directory" is a file.
    CHECK(write_error(path + "/x" + ext, small) == vtm::Error::Code::CannotCreate);
    CHECK(write_error(dir + "/no/such/dir/x" + ext, small) == vtm::Error::Code::CannotCreate);
  }
  CHECK(write_error(dir + "/out.stl", small) == vtm::Error::Code::Usage);
  CHECK(write_error(dir + "/out", small) == vtm::Error::Code::Usage);
}

TEST_CASE("atomic writes: TetGen's three files are replaced together or not at all") {
  const std::string dir = vtm_test::temp_dir("formats_tetgen_atomic");
  const vtm::TetMesh big = vtm_test::delaunay_mesh(2000, 9, true);
  vtm::write_mesh(dir + "/size.ele", big);
  const size_t node_size = vtm_test::read_file(dir + "/size.node").size();
  const size_t ele_size = vtm_test::read_file(dir + "/size.ele").size();
  REQUIRE(node_size < ele_size);
  vtm::TetMesh small = vtm_test::cube_mesh();
  small.triangles = vtm::boundary_triangles(small);
  vtm::write_mesh(dir + "/t.ele", small);
  const std::string old_node = vtm_test::read_file(dir + "/t.node"),
                    old_ele = vtm_test::read_file(dir + "/t.ele"),
                    old_face = vtm_test::read_file(dir + "/t.face");
  const std::vector<std::string> files = list_dir(dir);
  {
    // The .node fits under the limit, the .ele does not.
    FileSizeLimit limit((node_size + ele_size) / 2);
    REQUIRE(limit.ok());
    CHECK(write_error(dir + "/t.ele", big) == vtm::Error::Code::CannotCreate);
  }
  CHECK(vtm_test::read_file(dir + "/t.node") == old_node);
  CHECK(vtm_test::read_file(dir + "/t.ele") == old_ele);
  CHECK(vtm_test::read_file(dir + "/t.face") == old_face);
  CHECK(list_dir(dir) == files);
  // And a successful write replaces all three.
  vtm::write_mesh(dir + "/t.ele", big);
  const vtm::TetMesh back = vtm::read_mesh(dir + "/t.node");
  CHECK(back.num_tets() == big.num_tets());
  CHECK(back.triangles.size() == big.triangles.size());
}
