// Several materials (issue 16): the extracted tets labelled by material,
// then relabelled where needed so that every material is a valid sub-mesh.
//
// A tet takes the label of its centroid (MaterialLabeler: the innermost
// surface containing it). A kept tet whose centroid is outside every
// material (the keep rule of §3.7 keeps some tets just outside the
// boundary) takes the label most of its face neighbours have.
//
// The labels by centroid follow the interfaces wherever the Delaunay has
// their vertices on them, but a tet across an interface can leave a
// material's boundary pinched: an edge in four of its boundary faces, or a
// vertex where its boundary faces form two fans. Each such edge or vertex
// is repaired by the smallest relabelling among: a group of the
// material's tets around it given to the material next to them, or a group
// of other tets around it between two of the material's given to it.
// Labels only change between materials: the domain (the union of the
// tets) stays as the extraction made it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "../../vtm.h"
#include "../domain/materials.h"
#include "../util/cancel.h"

namespace vtm {

struct LabelStats {
  size_t by_neighbours = 0;  // tets whose centroid was outside every material
  size_t relabelled = 0;     // tets relabelled to repair the sub-meshes
  size_t edges_repaired = 0, vertices_repaired = 0;
};

// Inputs:  mesh     a valid mesh of the domain (tets positively oriented,
//                   its boundary a closed 2-manifold)
//          labeler  the materials' point labels
// Output:  mesh.tet_refs set (labels 1, 2, ...), mesh.triangles the
//          boundary and interface triangles and mesh.triangle_refs their
//          refs (vtm.h, "Several materials"); the figures.
LabelStats label_materials(TetMesh& mesh, const MaterialLabeler& labeler, int threads = 1,
                           const Canceller* cancel = nullptr);

}  // namespace vtm
