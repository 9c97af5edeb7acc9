// The boundary's volume. The optimisation puts the boundary vertices on the
// input surface, so the mesh's boundary triangles are chords of it: on a
// curved surface the mesh is inscribed and loses volume, about 3h^2 / 8R^2
// of it for edges h on a surface of curvature radius R (a few percent on
// thin tubes and limbs at a modest budget). Each surface vertex is moved
// along its normal by the mean gap between its triangles and the input
// surface (sampled at the edge midpoints, exact for the quadratic gap of a
// chord), so the boundary crosses the input instead of lying inside it:
// the volume follows the input's and the mean distance to it drops. Flat
// parts have no gap and do not move; crease and corner vertices stay.
#pragma once

#include <cstddef>
#include <vector>

#include "../../vtm.h"
#include "../domain/aabb_tree.h"
#include "improve.h"

namespace vtm {

// Inputs:  mesh     a valid mesh, mesh.triangles its boundary (outward)
//          freedom  per vertex; only on_surface vertices move
//          tree     the input surface
// Output:  the boundary vertices moved in place; a move that would invert a
//          tet or lower the worst radius ratio of the vertex's tets below
//          min(0.25, its value before) is halved, then given up. Returns the
//          number of vertices moved.
constexpr double kFloorRadiusRatio = 0.25;
size_t fit_boundary_volume(TetMesh& mesh, const std::vector<VertexFreedom>& freedom,
                           const AabbTree& tree);

}  // namespace vtm
