// Final mesh extraction (paper §3.7): peel the Delaunay tets outside the
// domain off the convex hull's triangulation, then make the result a valid
// mesh with a closed 2-manifold boundary.
#pragma once

#include <cstddef>
#include <vector>

#include "../../delaunay/delaunay.h"
#include "../../vtm.h"
#include "../domain/aabb_tree.h"
#include "../util/cancel.h"

namespace vtm {

struct ExtractStats {
  size_t kept_inside = 0;     // circumcenter inside the domain
  size_t kept_near = 0;       // circumcenter outside, but distance / radius < threshold
  size_t manifold_added = 0;  // tets added to repair the boundary
  size_t manifold_removed = 0;
  size_t peeled = 0;           // flat boundary tets peeled off
  size_t islands_dropped = 0;  // small pieces beyond the input's components
  size_t unused_vertices = 0;  // dropped from the output
};

// The paper's keep rule (§3.7): a tet whose circumcenter is outside is kept
// when it is nearer the boundary than this many circumradii.
constexpr double kKeepDistance = 0.4;

// The keep rule for one tet (a, b, c, d): 1 if its circumcenter is inside
// the domain, 2 if outside but nearer the boundary than threshold
// circumradii, 0 if dropped (also for a flat tet, whose circumcenter is
// not finite). The sliver removal judges tets by the same rule.
int kept_by_extraction(const AabbTree& tree, const double* a, const double* b, const double* c,
                       const double* d, double threshold = kKeepDistance);

// Inputs:  dt         the Delaunay triangulation of the final points
//          points     its vertices' coordinates (3 per vertex, dt's indices)
//          tree       the input surface's tree (inside tests and distances)
//          threshold  keep a tet whose circumcenter is outside but closer to
//                     the boundary than threshold * circumradius (paper: 0.4)
// Output:  a TetMesh: the kept tets (positively oriented), their vertices
//          renumbered compactly (unused ones dropped), and the boundary
//          triangles (facets of exactly one kept tet, oriented outward).
//          The boundary is a closed 2-manifold: where kept tets meet along an
//          edge or at a vertex only, the smallest offending group of tets
//          around it (kept or not) is flipped, until none is left.
//          If source is given, it receives per output vertex its index in
//          points. The keep rule runs on up to `threads` threads (0: the
//          hardware's); the result does not depend on it.
//          With components > 0 (the input's), pieces of tets beyond that
//          count, each under kIslandShare of the tets (bits of thin parts cut
//          off from their part), are dropped, smallest first. cancel, if
//          given, is polled during the keep rule (may throw).
constexpr double kIslandShare = 0.005;
TetMesh extract_mesh(const vtm_delaunay::Delaunay& dt, const std::vector<double>& points,
                     const AabbTree& tree, double threshold = kKeepDistance,
                     ExtractStats* stats = nullptr, std::vector<uint32_t>* source = nullptr,
                     int threads = 1, size_t components = 0, const Canceller* cancel = nullptr);

}  // namespace vtm
