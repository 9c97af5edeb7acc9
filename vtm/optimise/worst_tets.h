// The last stage: a quality floor. After the improvement a few tets may
// still be slivers, almost all of them on the boundary (their four
// vertices on the surface, two or three of their faces boundary faces):
// the optimisation put their vertices on the surface and the improvement
// does not change the boundary. Four repairs, tried on the bad tets only:
//
//  - Peeling. A bad tet with two boundary faces (sharing an edge ab) whose
//    opposite edge cd is not on the boundary, or with three boundary faces
//    (its fourth vertex then belongs to it alone), is removed: its other
//    faces become boundary faces. The boundary stays a closed 2-manifold;
//    the volume changes by the tet's own, tiny for a flat tet; a vertex
//    left without tets is dropped.
//  - Flips. 2-3 across an interior face, 3-2 around an interior edge, when
//    the worst of the new tets is better than the worst of the old ones
//    (for bad connections of vertices that cannot move).
//  - Worst-tet smoothing. Each movable vertex of a bad tet steps up the
//    gradient of the worst radius ratio of its tets (surface vertices in
//    their tangent plane, put back on the input surface), accepted only if
//    that worst value rises and every tet stays positively oriented.
//    From the second round on, the crease and corner vertices of the bad
//    tets left give up their feature locally and slide on the surface.
//  - Edge collapse, from the third round on: the shortest edge of a bad tet
//    (under half its longest) collapses when the link condition keeps the
//    mesh a manifold and the worst tet around gets better; a boundary
//    vertex only into a boundary vertex. The mesh loses a vertex.
//
// A tet is bad when its radius ratio is below min_radius_ratio or its
// smallest dihedral angle below min_dihedral_degrees. A mesh with no bad
// tet is left as it is, bit for bit.
#pragma once

#include <cstddef>
#include <vector>

#include "../../vtm.h"
#include "../domain/aabb_tree.h"
#include "../util/cancel.h"
#include "improve.h"

namespace vtm {

struct WorstTetOptions {
  double min_radius_ratio = 0.25;
  double min_dihedral_degrees = 12.0;
  // Rounds of (peeling, flips, feature release, edge collapses, smoothing);
  // stops early when nothing changes.
  int passes = 6;
  const Canceller* cancel = nullptr;  // polled between the steps (may throw)
};

struct WorstTetStats {
  size_t bad_before = 0, bad_after = 0;  // bad tets
  size_t peeled = 0;                     // tets removed
  size_t flips = 0;                      // 2-3 and 3-2 flips accepted
  size_t collapses = 0;                  // short edges collapsed (one vertex fewer each)
  size_t moves = 0;                      // vertex moves accepted
  size_t released = 0;                   // fixed (crease, corner) vertices made movable
  size_t dropped_vertices = 0;           // vertices left without tets (peeling, collapses)
};

// Inputs:  mesh     a valid mesh (tets positively oriented, mesh.triangles
//                   its boundary)
//          freedom  one VertexFreedom per vertex (see improve.h)
//          tree     the input surface, for on_surface vertices (may be null
//                   when there are none)
// Output:  mesh repaired in place: dead tets removed (tet_refs follow),
//          mesh.triangles recomputed when a tet was peeled, unused vertices
//          dropped (the others keep their order; freedom follows them).
WorstTetStats repair_worst_tets(TetMesh& mesh, std::vector<VertexFreedom>& freedom,
                                const AabbTree* tree, const WorstTetOptions& options = {});

}  // namespace vtm
