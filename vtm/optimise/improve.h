// Mesh improvement after the extraction (beyond the paper, in the spirit of
// Klingner and Shewchuk, "Aggressive tetrahedral mesh improvement", 2007).
//
// The optimisation leaves a Delaunay mesh, and a Delaunay mesh is not the
// best mesh on its vertices: where the sizing grades, or next to the
// boundary, a few non-Delaunay connections and small vertex moves give
// rounder tets. Two operations alternate, each accepted only when it raises
// the mesh's mean radius ratio and lowers no local minimum:
//
//  - Edge removal. The k tets around an interior edge ab (3 <= k <= 7), all
//    of one region (tet ref), are
//    replaced by the 2(k - 2) tets that cone a and b over a triangulation of
//    the ring of vertices around the edge; dynamic programming over the
//    ring's polygon picks the best triangulation. For k = 3 this is the 3-2
//    flip. With M the mean radius ratio, a replacement raises the mesh's
//    mean exactly when it raises the sum of (q - M) over the tets it
//    touches, so that is the score; no new tet may be worse than the worst
//    old one, and every new tet must be positively oriented (exact test).
//
//  - Smoothing. Each free vertex takes a step up the gradient of the sum of
//    its tets' radius ratios, found by forward differences; a line search
//    halves the step until the sum rises, the worst of its tets does not get
//    worse and all stay positively oriented (exact test). A vertex on the
//    surface steps in its tangent plane and is then put back on the input
//    surface (closest point), so the boundary keeps approximating it;
//    crease and corner vertices do not move.
//
// The boundary triangles do not change (only interior edges are removed),
// the vertex set does not change. The edge removals run in a fixed order;
// the smoothing moves the free vertices colour by colour (a greedy colouring
// in index order, no two vertices of a colour sharing a tet), the vertices of
// one colour on all threads: each reads only vertices of other colours, so
// the result is deterministic and the same on any thread count.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "../../vtm.h"
#include "../domain/aabb_tree.h"
#include "../util/cancel.h"

namespace vtm {

// What a vertex of the mesh may do during the improvement.
enum class VertexFreedom : uint8_t {
  fixed = 0,      // stays (crease, corner, or a boundary vertex of unknown kind)
  free = 1,       // interior: moves anywhere
  on_surface = 2  // on the boundary: moves on the input surface
};

struct ImproveOptions {
  int rounds = 1;                     // rounds of (flip passes, smoothing passes)
  int flip_passes = 3;                // edge-removal sweeps per round (stops early when none)
  int smoothing_passes = 2;           // smoothing sweeps per round
  int max_ring = 7;                   // largest edge degree tried for edge removal
  const Canceller* cancel = nullptr;  // polled during the sweeps (may throw)
  int threads = 1;  // of the passes over all tets (0: the hardware's); same result on any
};

struct ImproveStats {
  size_t flips = 0;  // accepted edge removals
  size_t moves = 0;  // accepted vertex moves
  double mean_before = 0, mean_after = 0;
  double min_before = 0, min_after = 0;
};

// The mean length of the edges from vertex v to the other corners of the
// tets incident[0 .. count) (indices into tets, 4 corners each), counted
// once per tet; 0 when there are none. The step unit of the smoothings.
double mean_star_edge(const std::vector<double>& points, const std::vector<uint32_t>& tets,
                      const uint32_t* incident, size_t count, uint32_t v);

// Inputs:  mesh     a valid mesh: tets positively oriented, conforming,
//                   boundary triangles (mesh.triangles) as extract_mesh
//                   gives them
//          freedom  one VertexFreedom per vertex of mesh
//          tree     the input surface (on_surface vertices are put back on
//                   it); may be null when no vertex is on_surface
// Output:  mesh's tets and points improved in place (tet_refs, if given,
//          follow the tets: a new tet takes the ref of those it replaces);
//          the figures of the run.
ImproveStats improve_mesh(TetMesh& mesh, const std::vector<VertexFreedom>& freedom,
                          const AabbTree* tree, const ImproveOptions& options = {});

}  // namespace vtm
