// What `--repair` (issue 17) sees in an imperfect triangle surface: the
// solid {w >= 1/2} of its generalized winding number w (winding.h), and
// which input triangles bound it. A triangle whose two sides get the same
// inside / outside answer (an inner wall of overlapping shells, a triangle
// buried inside the solid, a fin outside it) bounds nothing and is dropped;
// the boundary left has holes where the input had them (and along the cuts
// of self-intersections), which the winding number spans.
//
// Steps:
//  1. weld exact duplicate vertices, drop degenerate triangles (two equal
//     corners) and repeated ones (the same three corners);
//  2. orient: across every edge of exactly two triangles, the two agree
//     (flipped by a breadth-first walk); then each connected piece so that
//     its signed volume is positive (outward), or negative when it lies
//     inside the larger pieces (a void, as nested shells are when valid);
//  3. w of the oriented triangles, and each triangle's two sides tested at
//     its centroid, a tiny offset along its normal away;
//  4. the kept triangles' boundary edges in loops: the holes spanned;
//  5. each loop whose centroid has w near 1/2 capped: rings of vertices
//     from the loop to its centroid, moved onto w = 1/2 along the loop's
//     normal; the cuts along self-intersections (w far from 1/2 inside
//     them) are not.
#pragma once

#include <cstddef>
#include <vector>

#include "../../vtm.h"
#include "winding.h"

namespace vtm {

struct RepairReport {
  size_t input_triangles = 0;
  size_t welded_vertices = 0, degenerate_triangles = 0, duplicate_triangles = 0;
  size_t flipped_triangles = 0;  // by the orientation (step 2)
  size_t pieces = 0;             // connected across edges of two triangles
  // Step 3: kept as they are, kept reversed (their inside was in front of
  // them), dropped with both sides inside (buried, inner walls) or both
  // outside (fins, open sheets).
  size_t kept = 0, kept_reversed = 0, buried = 0, outside = 0;
  double input_area = 0, kept_area = 0;
  // Step 4: boundary loops of the kept triangles, their edges and length;
  // edges of more than two kept triangles.
  size_t holes = 0, hole_edges = 0, nonmanifold_edges = 0;
  double hole_length = 0;
  // Step 5: the loops capped (the others lie along cuts of
  // self-intersections, inside or outside the solid), and the caps'
  // triangles.
  size_t filled_holes = 0, fill_triangles = 0;
  // Of {w >= 1/2}, counted on a grid (grid_cells along the longest side of
  // the bounding box): the volume and the pieces (inside cells joined
  // across faces); and the signed volume of the oriented input.
  double volume = 0, oriented_volume = 0;
  size_t components = 0;
  int grid_cells = 0;
};

struct RepairOptions {
  int volume_grid = 96;  // cells along the longest side for the volume
  int threads = 0;       // 0: the hardware's
};

struct RepairedBoundary {
  // The kept triangles, outward, and the caps of the holes (the input's
  // vertices welded, unused ones dropped, then the caps' vertices).
  Surface boundary;
  WindingNumber winding;  // of the oriented input: inside is winding.inside(p)
  RepairReport report;
};

// Throws Error(BadInput) for an index out of range or a coordinate that is
// not finite, naming the element; an empty domain is not an error here
// (report.volume 0, nothing kept).
RepairedBoundary repair_boundary(const Surface& input, const RepairOptions& options = {});

}  // namespace vtm
