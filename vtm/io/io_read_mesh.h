// Reading tetrahedral meshes written by vtm or by other meshers, for
// `vtm quality`: Medit .mesh, VTK legacy .vtk and XML .vtu, Gmsh .msh (4.1
// and 2.2) and TetGen .node/.ele/.face, all ASCII. Only tetrahedra and triangles are
// kept; other elements are skipped. Vertices keep the file's order; the refs
// arrays of the result are left empty when every ref is 0 (TetMesh's
// convention). Nothing is validated beyond the syntax and the index ranges:
// see check_mesh (quality.h).
#pragma once

#include <string>

#include "../../vtm.h"

namespace vtm {

enum class MeshFormat { Medit, Vtk, Vtu, Msh, TetGen };

// The format named by the extension of path (case-insensitive: .mesh, .vtk,
// .vtu, .msh, .ele or .node for TetGen). Throws Error(Usage) listing the known
// extensions otherwise.
MeshFormat mesh_format_from_path(const std::string& path);

// Parses the whole text of a single-file mesh (Medit, VTK or Gmsh). name
// is used in messages only: "name:LINE: problem".
//   Medit: Vertices, Triangles, Tetrahedra (with refs); other sections are
//          skipped; Dimension must be 3; Vertices must come first.
//   VTK:   ASCII UNSTRUCTURED_GRID, legacy CELLS or 5.x OFFSETS and
//          CONNECTIVITY; cells of type 10 are the tets (refs 0), other
//          cells are skipped; data after CELL_TYPES is ignored.
//   VTU:   VTK XML UnstructuredGrid, one Piece, ASCII DataArrays: Points,
//          Cells connectivity / offsets / types (10 tets, 5 triangles,
//          other cells skipped); refs from the CellData array named region,
//          ref, medit:ref or gmsh:physical (integers, possibly written as
//          floats), if any; binary and appended data are refused.
//   Gmsh:  2.2 (physical tag as ref) or 4.1 (the entity's first physical
//          tag as ref, 0 without); element types 4 (tets) and 2 (triangles),
//          other elements are skipped.
// Throws Error(BadInput) for malformed content: bad syntax, counts that do
// not fit in the file, indices out of range, coordinates that are not finite
// numbers, binary files; Error(Usage) for MeshFormat::TetGen (see below).
TetMesh read_mesh_text(const std::string& text, const std::string& name, MeshFormat format);

// Parses TetGen files: the .node and .ele texts and the .face text (empty:
// no triangles). 0- or 1-based (as the first node index says); the first
// element attribute is the tet ref (it must be an integer), the boundary
// marker the triangle ref; extra columns (e.g. neighbours) are ignored; of
// 10-node tets the 4 corners are kept.
// Throws Error(BadInput) naming the file and line, as read_mesh_text.
TetMesh read_tetgen_text(const std::string& node_text, const std::string& node_name,
                         const std::string& ele_text, const std::string& ele_name,
                         const std::string& face_text, const std::string& face_name);

// read_mesh (a mesh file chosen by its extension) is declared in vtm.h.

}  // namespace vtm
