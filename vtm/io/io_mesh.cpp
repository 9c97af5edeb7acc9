// Compiled as part of vtm.cpp. Writers of tetrahedral meshes: Medit .mesh,
// VTK legacy .vtk and XML .vtu, Gmsh .msh (4.1 or 2.2 ASCII), TetGen
// .node/.ele/.face. Every file goes through AtomicFile; coordinates are
// printed with %.17g so they read back bitwise equal.
#include <algorithm>
#include <cstdarg>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "../../vtm.h"
#include "atomic_file.h"
#include "../report/quality.h"
#include "text_scan.h"

namespace vtm {

// A named namespace: vtm.cpp is one translation unit.
namespace io_mesh_detail {

// A stream being written: printf, and every kCallsPerCheck calls (lines,
// mostly: a few milliseconds) the cancel callback, which stops the write by
// throwing Error(Cancelled); the AtomicFile then removes the temporary.
class Output {
 public:
  Output(FILE* f, const std::function<bool()>& cancelled) : f_(f), cancelled_(cancelled) {}
  void print(const char* fmt, ...) __attribute__((format(printf, 2, 3))) {
    va_list args;
    va_start(args, fmt);
    std::vfprintf(f_, fmt, args);
    va_end(args);
    if (++calls_ % kCallsPerCheck == 0 && cancelled_ && cancelled_())
      throw Error(Error::Code::Cancelled, "cancelled while writing the mesh");
  }

 private:
  static constexpr size_t kCallsPerCheck = 4096;
  FILE* f_;
  const std::function<bool()>& cancelled_;
  size_t calls_ = 0;
};

// Refuses meshes the writers would index out of bounds with.
void check_writable(const std::string& path, const TetMesh& m) {
  auto fail = [&](const std::string& what) {
    throw Error(Error::Code::BadInput, "cannot write " + path + ": " + what);
  };
  if (m.points.size() % 3 || m.tets.size() % 4 || m.triangles.size() % 3)
    fail("array sizes are not multiples of 3 (points, triangles) or 4 (tets)");
  if (!m.tet_refs.empty() && m.tet_refs.size() != m.num_tets())
    fail("tet_refs has " + std::to_string(m.tet_refs.size()) + " entries for " +
         std::to_string(m.num_tets()) + " tets");
  if (!m.triangle_refs.empty() && m.triangle_refs.size() != m.triangles.size() / 3)
    fail("triangle_refs has " + std::to_string(m.triangle_refs.size()) + " entries for " +
         std::to_string(m.triangles.size() / 3) + " triangles");
  const size_t nv = m.num_vertices();
  for (size_t i = 0; i < m.points.size(); ++i)
    if (!std::isfinite(m.points[i]))
      fail("vertex " + std::to_string(i / 3) + " has a coordinate that is not a finite number");
  for (size_t i = 0; i < m.tets.size(); ++i)
    if (m.tets[i] >= nv)
      fail("tet " + std::to_string(i / 4) + ": vertex index " + std::to_string(m.tets[i]) +
           " out of range (" + std::to_string(nv) + " vertices)");
  for (size_t i = 0; i < m.triangles.size(); ++i)
    if (m.triangles[i] >= nv)
      fail("triangle " + std::to_string(i / 3) + ": vertex index " +
           std::to_string(m.triangles[i]) + " out of range (" + std::to_string(nv) + " vertices)");
}

inline int tet_ref(const TetMesh& m, size_t t) { return m.tet_refs.empty() ? 0 : m.tet_refs[t]; }
inline int tri_ref(const TetMesh& m, size_t t) {
  return m.triangle_refs.empty() ? 0 : m.triangle_refs[t];
}

// Medit .mesh, MeshVersionFormatted 2 (double precision), 1-based indices.
void write_medit(Output& f, const TetMesh& m) {
  f.print("MeshVersionFormatted 2\nDimension 3\n\nVertices\n%zu\n", m.num_vertices());
  for (size_t i = 0; i < m.num_vertices(); ++i)
    f.print("%.17g %.17g %.17g 0\n", m.points[3 * i], m.points[3 * i + 1], m.points[3 * i + 2]);
  const size_t nt = m.triangles.size() / 3;
  if (nt > 0) {
    f.print("\nTriangles\n%zu\n", nt);
    for (size_t i = 0; i < nt; ++i)
      f.print("%u %u %u %d\n", m.triangles[3 * i] + 1, m.triangles[3 * i + 1] + 1,
              m.triangles[3 * i + 2] + 1, tri_ref(m, i));
  }
  f.print("\nTetrahedra\n%zu\n", m.num_tets());
  for (size_t i = 0; i < m.num_tets(); ++i)
    f.print("%u %u %u %u %d\n", m.tets[4 * i] + 1, m.tets[4 * i + 1] + 1, m.tets[4 * i + 2] + 1,
            m.tets[4 * i + 3] + 1, tet_ref(m, i));
  f.print("\nEnd\n");
}

// Per-tet cell data of the VTK files.
struct CellQuality {
  std::vector<double> radius_ratio, min_dihedral;
};
CellQuality cell_quality(const TetMesh& m) {
  CellQuality q;
  q.radius_ratio.resize(m.num_tets());
  q.min_dihedral.resize(m.num_tets());
  for (size_t t = 0; t < m.num_tets(); ++t) {
    const double* p[4];
    for (int k = 0; k < 4; ++k) p[k] = &m.points[3 * size_t(m.tets[4 * t + k])];
    const TetShape s = tet_shape(p[0], p[1], p[2], p[3]);
    q.radius_ratio[t] = s.radius_ratio;
    q.min_dihedral[t] = s.min_dihedral;
  }
  return q;
}

// VTK legacy ASCII unstructured grid: tets only (cell type 10), 0-based,
// cell data radius_ratio, min_dihedral (degrees) and region (tet_refs).
void write_vtk(Output& f, const TetMesh& m) {
  const size_t nv = m.num_vertices(), nt = m.num_tets();
  f.print("# vtk DataFile Version 3.0\nvtm tetrahedral mesh\nASCII\nDATASET UNSTRUCTURED_GRID\n");
  f.print("POINTS %zu double\n", nv);
  for (size_t i = 0; i < nv; ++i)
    f.print("%.17g %.17g %.17g\n", m.points[3 * i], m.points[3 * i + 1], m.points[3 * i + 2]);
  f.print("CELLS %zu %zu\n", nt, 5 * nt);
  for (size_t t = 0; t < nt; ++t)
    f.print("4 %u %u %u %u\n", m.tets[4 * t], m.tets[4 * t + 1], m.tets[4 * t + 2],
            m.tets[4 * t + 3]);
  f.print("CELL_TYPES %zu\n", nt);
  for (size_t t = 0; t < nt; ++t) f.print("10\n");
  const CellQuality q = cell_quality(m);
  f.print("CELL_DATA %zu\nSCALARS radius_ratio double 1\nLOOKUP_TABLE default\n", nt);
  for (double x : q.radius_ratio) f.print("%.17g\n", x);
  f.print("SCALARS min_dihedral double 1\nLOOKUP_TABLE default\n");
  for (double x : q.min_dihedral) f.print("%.17g\n", x);
  f.print("SCALARS region int 1\nLOOKUP_TABLE default\n");
  for (size_t t = 0; t < nt; ++t) f.print("%d\n", tet_ref(m, t));
}

// Several materials: tet refs of two values or more.
bool has_materials(const TetMesh& m) {
  for (int r : m.tet_refs)
    if (r != m.tet_refs.front()) return true;
  return false;
}

// VTK XML unstructured grid (.vtu), ASCII data arrays, the content of the
// .vtk; with several materials and triangle_refs, mesh.triangles too
// (cells of type 5 after the tets: the boundary and the interfaces) with
// their refs in region and, in radius_ratio and min_dihedral, the figures
// of the tet they are a facet of (0 if none). Otherwise the tets only, as
// a mesh of one region always was.
void write_vtu(Output& f, const TetMesh& m) {
  const size_t nv = m.num_vertices(), nt = m.num_tets();
  const size_t nf = m.triangle_refs.empty() || !has_materials(m) ? 0 : m.triangles.size() / 3;
  f.print(
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <UnstructuredGrid>\n"
      "    <Piece NumberOfPoints=\"%zu\" NumberOfCells=\"%zu\">\n"
      "      <Points>\n"
      "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
      nv, nt + nf);
  for (size_t i = 0; i < nv; ++i)
    f.print("%.17g %.17g %.17g\n", m.points[3 * i], m.points[3 * i + 1], m.points[3 * i + 2]);
  f.print(
      "        </DataArray>\n      </Points>\n      <Cells>\n"
      "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
  for (size_t t = 0; t < nt; ++t)
    f.print("%u %u %u %u\n", m.tets[4 * t], m.tets[4 * t + 1], m.tets[4 * t + 2],
            m.tets[4 * t + 3]);
  for (size_t i = 0; i < nf; ++i)
    f.print("%u %u %u\n", m.triangles[3 * i], m.triangles[3 * i + 1], m.triangles[3 * i + 2]);
  f.print(
      "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
      "format=\"ascii\">\n");
  for (size_t t = 0; t < nt; ++t) f.print("%zu\n", 4 * (t + 1));
  for (size_t i = 0; i < nf; ++i) f.print("%zu\n", 4 * nt + 3 * (i + 1));
  f.print(
      "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
  for (size_t t = 0; t < nt; ++t) f.print("10\n");
  for (size_t i = 0; i < nf; ++i) f.print("5\n");
  f.print("        </DataArray>\n      </Cells>\n      <CellData Scalars=\"radius_ratio\">\n");
  CellQuality q = cell_quality(m);
  if (nf > 0) {
    const std::vector<uint32_t> owner = triangle_tets(m);
    for (size_t i = 0; i < nf; ++i) {
      q.radius_ratio.push_back(owner[i] == kNoTet ? 0.0 : q.radius_ratio[owner[i]]);
      q.min_dihedral.push_back(owner[i] == kNoTet ? 0.0 : q.min_dihedral[owner[i]]);
    }
  }
  f.print("        <DataArray type=\"Float64\" Name=\"radius_ratio\" format=\"ascii\">\n");
  for (double x : q.radius_ratio) f.print("%.17g\n", x);
  f.print(
      "        </DataArray>\n        <DataArray type=\"Float64\" Name=\"min_dihedral\" "
      "format=\"ascii\">\n");
  for (double x : q.min_dihedral) f.print("%.17g\n", x);
  f.print(
      "        </DataArray>\n        <DataArray type=\"Int32\" Name=\"region\" "
      "format=\"ascii\">\n");
  for (size_t t = 0; t < nt; ++t) f.print("%d\n", tet_ref(m, t));
  for (size_t i = 0; i < nf; ++i) f.print("%d\n", m.triangle_refs[i]);
  f.print(
      "        </DataArray>\n      </CellData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
}

// Gmsh entities: one per distinct ref (sorted), tag = position + 1.
struct Entities {
  std::vector<int> refs;      // the distinct refs
  std::vector<double> box;    // 6 per entity: min xyz, max xyz
  std::vector<size_t> count;  // elements per entity
  int tag_of(int ref) const {
    return int(std::lower_bound(refs.begin(), refs.end(), ref) - refs.begin()) + 1;
  }
};

// Entities of the elements (n vertices each, refs by ref(i)); when there
// are no elements and `at_least_one`, a single entity (ref 0) boxing all
// points.
template <class Ref>
Entities make_entities(const TetMesh& m, const std::vector<uint32_t>& elements, size_t n, Ref ref,
                       bool at_least_one) {
  Entities e;
  const size_t ne = elements.size() / n;
  for (size_t i = 0; i < ne; ++i) e.refs.push_back(ref(i));
  std::sort(e.refs.begin(), e.refs.end());
  e.refs.erase(std::unique(e.refs.begin(), e.refs.end()), e.refs.end());
  const bool fallback = e.refs.empty() && at_least_one;
  if (fallback) e.refs.push_back(0);
  const double inf = std::numeric_limits<double>::infinity();
  e.box.assign(6 * e.refs.size(), 0);
  for (size_t k = 0; k < e.refs.size(); ++k)
    for (int c = 0; c < 3; ++c) e.box[6 * k + c] = inf, e.box[6 * k + 3 + c] = -inf;
  e.count.assign(e.refs.size(), 0);
  auto grow = [&](size_t k, uint32_t v) {
    for (int c = 0; c < 3; ++c) {
      e.box[6 * k + c] = std::min(e.box[6 * k + c], m.points[3 * size_t(v) + c]);
      e.box[6 * k + 3 + c] = std::max(e.box[6 * k + 3 + c], m.points[3 * size_t(v) + c]);
    }
  };
  if (fallback) {
    for (size_t v = 0; v < m.num_vertices(); ++v) grow(0, uint32_t(v));
  } else {
    for (size_t i = 0; i < ne; ++i) {
      const size_t k = size_t(e.tag_of(ref(i)) - 1);
      ++e.count[k];
      for (size_t j = 0; j < n; ++j) grow(k, elements[n * i + j]);
    }
  }
  for (double& x : e.box)
    if (!std::isfinite(x)) x = 0;  // an entity without points
  return e;
}

// $PhysicalNames (MSH 4.1 and 2.2), when a ref is > 0: a name per physical
// tag, after the ref scheme of vtm.h ("Several materials in one mesh"):
// "boundary_<i>" (a triangle ref i < 1000), "interface_<i>_<j>" (a triangle
// ref 1000 i + j), "material_<label>" (a tet ref).
void write_physical_names(Output& f, const Entities& surf, const Entities& vol) {
  size_t n = 0;
  for (int r : surf.refs) n += r > 0;
  for (int r : vol.refs) n += r > 0;
  if (n == 0) return;
  f.print("$PhysicalNames\n%zu\n", n);
  for (int r : surf.refs) {
    if (r <= 0) continue;
    int i = 0, j = 0;
    ref_labels(r, i, j);
    if (r < 1000)
      f.print("2 %d \"boundary_%d\"\n", r, i);
    else
      f.print("2 %d \"interface_%d_%d\"\n", r, i, j);
  }
  for (int r : vol.refs)
    if (r > 0) f.print("3 %d \"material_%d\"\n", r, r);
  f.print("$EndPhysicalNames\n");
}

// Gmsh MSH 4.1 ASCII. Entities: a surface per distinct triangle ref, a
// volume per distinct tet ref (at least one); a ref > 0 becomes the
// entity's physical tag, refs <= 0 get none. All nodes are in one block on
// volume 1, tags 1..n; elements are numbered 1.. in the order triangles
// (type 2), then tets (type 4). $PhysicalNames names the physical tags.
void write_msh41(Output& f, const TetMesh& m) {
  const size_t nv = m.num_vertices(), nt = m.num_tets(), nf = m.triangles.size() / 3;
  const Entities surf = make_entities(
      m, m.triangles, 3, [&](size_t i) { return tri_ref(m, i); }, false);
  const Entities vol = make_entities(
      m, m.tets, 4, [&](size_t i) { return tet_ref(m, i); }, true);
  f.print("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
  write_physical_names(f, surf, vol);
  f.print("$Entities\n0 0 %zu %zu\n", surf.refs.size(), vol.refs.size());
  auto entity = [&](const Entities& e, size_t k) {
    f.print("%zu %.17g %.17g %.17g %.17g %.17g %.17g", k + 1, e.box[6 * k], e.box[6 * k + 1],
            e.box[6 * k + 2], e.box[6 * k + 3], e.box[6 * k + 4], e.box[6 * k + 5]);
    if (e.refs[k] > 0)
      f.print(" 1 %d", e.refs[k]);
    else
      f.print(" 0");
  };
  for (size_t k = 0; k < surf.refs.size(); ++k) {
    entity(surf, k);
    f.print(" 0\n");  // no bounding curves
  }
  for (size_t k = 0; k < vol.refs.size(); ++k) {
    entity(vol, k);
    // A single volume is bounded by all surfaces; with several, which
    // surface bounds which volume is not known here.
    if (vol.refs.size() == 1) {
      f.print(" %zu", surf.refs.size());
      for (size_t s = 0; s < surf.refs.size(); ++s) f.print(" %zu", s + 1);
      f.print("\n");
    } else {
      f.print(" 0\n");
    }
  }
  f.print("$EndEntities\n");

  f.print("$Nodes\n");
  if (nv == 0) {
    f.print("0 0 0 0\n");
  } else {
    f.print("1 %zu 1 %zu\n3 1 0 %zu\n", nv, nv, nv);
    for (size_t i = 0; i < nv; ++i) f.print("%zu\n", i + 1);
    for (size_t i = 0; i < nv; ++i)
      f.print("%.17g %.17g %.17g\n", m.points[3 * i], m.points[3 * i + 1], m.points[3 * i + 2]);
  }
  f.print("$EndNodes\n");

  // Elements grouped by entity; tags in file order.
  size_t blocks = 0;
  for (size_t c : surf.count) blocks += c > 0;
  for (size_t c : vol.count) blocks += c > 0;
  const size_t total = nf + nt;
  f.print("$Elements\n%zu %zu %d %zu\n", blocks, total, total ? 1 : 0, total);
  size_t tag = 1;
  for (size_t k = 0; k < surf.refs.size(); ++k) {
    if (surf.count[k] == 0) continue;
    f.print("2 %zu 2 %zu\n", k + 1, surf.count[k]);
    for (size_t i = 0; i < nf; ++i)
      if (tri_ref(m, i) == surf.refs[k])
        f.print("%zu %u %u %u\n", tag++, m.triangles[3 * i] + 1, m.triangles[3 * i + 1] + 1,
                m.triangles[3 * i + 2] + 1);
  }
  for (size_t k = 0; k < vol.refs.size(); ++k) {
    if (vol.count[k] == 0) continue;
    f.print("3 %zu 4 %zu\n", k + 1, vol.count[k]);
    for (size_t i = 0; i < nt; ++i)
      if (tet_ref(m, i) == vol.refs[k])
        f.print("%zu %u %u %u %u\n", tag++, m.tets[4 * i] + 1, m.tets[4 * i + 1] + 1,
                m.tets[4 * i + 2] + 1, m.tets[4 * i + 3] + 1);
  }
  f.print("$EndElements\n");
}

// Gmsh MSH 2.2 ASCII: nodes 1..n, elements 1.. (triangles, then tets) with
// two tags: the physical tag (the ref; 0 means none) and the elementary
// entity (numbered per distinct ref, as in 4.1); $PhysicalNames as in 4.1.
void write_msh22(Output& f, const TetMesh& m) {
  const size_t nv = m.num_vertices(), nt = m.num_tets(), nf = m.triangles.size() / 3;
  const Entities surf = make_entities(
      m, m.triangles, 3, [&](size_t i) { return tri_ref(m, i); }, false);
  const Entities vol = make_entities(
      m, m.tets, 4, [&](size_t i) { return tet_ref(m, i); }, true);
  f.print("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n");
  write_physical_names(f, surf, vol);
  f.print("$Nodes\n%zu\n", nv);
  for (size_t i = 0; i < nv; ++i)
    f.print("%zu %.17g %.17g %.17g\n", i + 1, m.points[3 * i], m.points[3 * i + 1],
            m.points[3 * i + 2]);
  f.print("$EndNodes\n$Elements\n%zu\n", nf + nt);
  size_t tag = 1;
  for (size_t i = 0; i < nf; ++i) {
    const int r = tri_ref(m, i);
    f.print("%zu 2 2 %d %d %u %u %u\n", tag++, r, surf.tag_of(r), m.triangles[3 * i] + 1,
            m.triangles[3 * i + 1] + 1, m.triangles[3 * i + 2] + 1);
  }
  for (size_t i = 0; i < nt; ++i) {
    const int r = tet_ref(m, i);
    f.print("%zu 4 2 %d %d %u %u %u %u\n", tag++, r, vol.tag_of(r), m.tets[4 * i] + 1,
            m.tets[4 * i + 1] + 1, m.tets[4 * i + 2] + 1, m.tets[4 * i + 3] + 1);
  }
  f.print("$EndElements\n");
}

// TetGen: base.node (1-based, no attributes or markers), base.ele (with a
// region attribute when tet_refs is given), base.face (mesh.triangles with
// their refs as boundary markers). All three are written completely (as
// temporaries, flushed and checked) before any is renamed into place, so a
// failed write leaves the old set as it was.
void write_tetgen(const std::string& base, const TetMesh& m,
                  const std::function<bool()>& cancelled) {
  const std::string names[3] = {base + ".node", base + ".ele", base + ".face"};
  AtomicFile node(names[0]), ele(names[1]), face(names[2]);
  Output node_out(node.stream(), cancelled), ele_out(ele.stream(), cancelled),
      face_out(face.stream(), cancelled);
  const size_t nv = m.num_vertices(), nt = m.num_tets(), nf = m.triangles.size() / 3;
  node_out.print("# vtm tetrahedral mesh\n%zu 3 0 0\n", nv);
  for (size_t i = 0; i < nv; ++i)
    node_out.print("%zu %.17g %.17g %.17g\n", i + 1, m.points[3 * i], m.points[3 * i + 1],
                   m.points[3 * i + 2]);
  const bool regions = !m.tet_refs.empty();
  ele_out.print("# vtm tetrahedral mesh\n%zu 4 %d\n", nt, regions ? 1 : 0);
  for (size_t t = 0; t < nt; ++t) {
    ele_out.print("%zu %u %u %u %u", t + 1, m.tets[4 * t] + 1, m.tets[4 * t + 1] + 1,
                  m.tets[4 * t + 2] + 1, m.tets[4 * t + 3] + 1);
    if (regions) ele_out.print(" %d", m.tet_refs[t]);
    ele_out.print("\n");
  }
  face_out.print("# vtm tetrahedral mesh\n%zu 1\n", nf);
  for (size_t i = 0; i < nf; ++i)
    face_out.print("%zu %u %u %u %d\n", i + 1, m.triangles[3 * i] + 1, m.triangles[3 * i + 1] + 1,
                   m.triangles[3 * i + 2] + 1, tri_ref(m, i));
  const AtomicFile* files[3] = {&node, &ele, &face};
  for (int i = 0; i < 3; ++i)
    if (std::fflush(files[i]->stream()) != 0 || std::ferror(files[i]->stream()))
      throw Error(Error::Code::CannotCreate,
                  "cannot write " + names[i] + ": " + std::strerror(errno));
  node.commit();
  ele.commit();
  face.commit();
}

}  // namespace io_mesh_detail

void check_mesh_path(const std::string& path) {
  const std::string ext = text_scan::lower_extension(path);
  if (ext != ".mesh" && ext != ".vtk" && ext != ".vtu" && ext != ".msh" && ext != ".ele" &&
      ext != ".node")
    throw Error(Error::Code::Usage,
                "unknown output format for " + path +
                    " (known: .mesh, .vtk, .vtu, .msh, .ele or .node for TetGen .node/.ele/.face)");
}

void write_mesh(const std::string& path, const TetMesh& mesh, const WriteOptions& options) {
  using namespace io_mesh_detail;
  check_mesh_path(path);
  const std::string ext = text_scan::lower_extension(path);
  using Writer = void (*)(Output&, const TetMesh&);
  Writer writer = nullptr;
  if (ext == ".mesh")
    writer = write_medit;
  else if (ext == ".vtk")
    writer = write_vtk;
  else if (ext == ".vtu")
    writer = write_vtu;
  else if (ext == ".msh")
    writer = options.msh22 ? write_msh22 : write_msh41;
  check_writable(path, mesh);
  if (!writer) {
    write_tetgen(path.substr(0, path.size() - ext.size()), mesh, options.cancelled);
    return;
  }
  AtomicFile file(path);
  Output out(file.stream(), options.cancelled);
  writer(out, mesh);
  file.commit();
}

void write_mesh(const std::string& path, const TetMesh& mesh) {
  write_mesh(path, mesh, WriteOptions());
}

}  // namespace vtm
