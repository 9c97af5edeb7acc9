// Point-in-domain queries against a closed triangle surface, exact, by ray
// parity through the AabbTree.
//
// The answer is defined for EVERY point q, including points on the surface,
// as the exact classification of the symbolically perturbed point
//
//     q + delta,   delta = (eps^3, eps, eps^2),   eps > 0 infinitesimal,
//
// which never lies on a (non-degenerate) triangle. For q off the surface it
// is the true answer; for q on the surface it is one side, chosen the same
// way by every method below, so the single query and the batch line query
// always agree, whatever ray or line direction each uses.
//
// How the perturbation is decided (all predicates are linear in q, so no
// cross terms appear):
//  - the line through q + delta parallel to axis a is tested against a
//    triangle in the projection dropping a, on coordinates (u, w) =
//    ((a+1)%3, (a+2)%3): for a projected edge (A, B),
//      orient2d(A, B, Q + d) = orient2d(A, B, Q) + d_u (A_w - B_w) + d_w (B_u - A_u),
//    so a zero is broken by the sign of the coefficient of the lower power
//    of eps (y before z before x), then the other one. The result is
//    antisymmetric in (A, B), so the two triangles of an edge always agree
//    and the perturbed line never passes through a projected edge or vertex.
//    Only an edge whose projection is a point (triangle parallel to the line)
//    gives 0; such triangles are never crossed.
//  - which side of the triangle's plane q + delta lies on:
//      orient3d(a, b, c, q + d) = orient3d(a, b, c, q) + d . n,  n = (b-a)x(c-a),
//    a zero broken by sign(n_y), then sign(n_z), then sign(n_x); n_a != 0
//    for a crossed triangle, so this is never 0.
// Triangle orientation plays no role: the parity is the same for any
// orientation of the triangles (inconsistent ones included).
//
// The surface must be closed (every edge of two triangles), as
// check_surface guarantees; voids and several components are fine. A tree
// with a winding number set (AabbTree::set_winding, `--repair`) answers by
// it instead, point by point.
#pragma once

#include <cstddef>
#include <cstdint>

#include "aabb_tree.h"

namespace vtm {

// Is p inside the domain bounded by the tree's surface (see above)?
bool inside(const AabbTree& tree, const double p[3]);

// Batch query along a grid line: classifies the n points equal to p except
// coordinate `axis` set to t[0] < t[1] < ... < t[n-1] (ascending; equal
// values allowed), writing out[i] = 1 inside, 0 outside. Same answers as
// inside() on each point, for the cost of one line traversal plus about two
// exact predicates per crossing.
void inside_line(const AabbTree& tree, int axis, const double p[3], const double* t, size_t n,
                 uint8_t* out);

// Builds the tree's InsideCells (aabb_tree.h), which make inside() answer
// without a ray for points in a cell no triangle box meets: about
// cells_per_triangle cells per triangle (at most 2^25 cells, a byte each).
// Whole cells joined by a face are one region, decided by one exact query.
// inside() gives the same answers with or without them. Not for a tree
// with a winding number, which is not constant off its triangles.
void build_inside_cells(AabbTree& tree, double cells_per_triangle = 8);
// Distance to the surface, negative inside the domain.
double signed_distance(const AabbTree& tree, const double p[3]);

namespace inside_detail {

// 0 when the perturbed line through q + delta parallel to `axis` misses the
// triangle (9 coordinates), else the sign of the triangle normal's `axis`
// component (+1 or -1).
int line_crossing(const double* tri, const double* q, int axis);
// Sign of orient3d(a, b, c, q + delta) for triangle tri; never 0 for a
// non-degenerate triangle.
int side_perturbed(const double* tri, const double* q);
// inside() by the ray alone (a tree without winding or inside tree),
// whatever the cells say.
bool inside_by_ray(const AabbTree& tree, const double p[3]);

}  // namespace inside_detail

// Calls f(triangle, pts) for each triangle crossed by the ray from q + delta
// in direction dir * e_axis (dir = +1 or -1), each crossing exactly once.
template <class F>
void for_each_ray_crossing(const AabbTree& tree, const double q[3], int axis, int dir, F&& f) {
  const double inf = std::numeric_limits<double>::infinity();
  tree.for_each_on_line(axis, q, dir > 0 ? q[axis] : -inf, dir > 0 ? inf : q[axis],
                        [&](uint32_t t, const double* pts) {
                          const int s = inside_detail::line_crossing(pts, q, axis);
                          if (s == 0) return;
                          // The crossing is ahead along +e_axis iff q is on the
                          // side of the plane opposite to n_axis.
                          const int side = inside_detail::side_perturbed(pts, q);
                          if ((dir > 0) == (side == -s)) f(t, pts);
                        });
}

}  // namespace vtm
