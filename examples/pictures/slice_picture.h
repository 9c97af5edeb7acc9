// A picture of the sizing field on an axis-aligned plane (like the paper's
// Figs. 1 and 9): mu colour-mapped on the grid's cells inside the domain,
// the trace of the boundary surface on the plane, a colour scale with the
// min/max values and a title. Written as SVG (svg.h) or PNG (png.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "../../vtm.h"
#include "png.h"
#include "../../vtm/sizing/sizing_field.h"
#include "svg.h"

namespace vtm {

// The field sampled on the plane {x[axis] = value}.
//
// The plane's coordinates are (u, v) = (x[u_axis], x[v_axis]) with
// (u_axis, v_axis) = (y, z) for axis x, (x, z) for axis y, (x, y) for axis
// z. Cell (i, j), 0 <= i < nu, 0 <= j < nv, is the square of side h
// centred at the grid node position (u0 + h i, v0 + h j): one cell per grid
// node column crossing the plane.
struct SliceField {
  int axis = 2, u_axis = 0, v_axis = 1;
  double value = 0;
  int nu = 0, nv = 0;
  double u0 = 0, v0 = 0, h = 1;
  std::vector<float> mu;        // nu * nv, i fastest: the field at the cell centre
  std::vector<uint8_t> inside;  // nu * nv: 1 where the cell centre is inside the domain
  size_t inside_cells = 0;
  double mu_min = 0, mu_max = 0;  // over inside cells (0 when there are none)
  // The colour scale: [scale_lo, scale_hi] if scale_lo < scale_hi (set by
  // the caller, to compare pictures on one scale; values beyond it get the
  // end colours), else [mu_min, mu_max].
  double scale_lo = 0, scale_hi = 0;
  // The trace of the surface: polylines of (u, v) pairs; a closed loop
  // repeats its first point at the end.
  std::vector<std::vector<double>> trace;
};

// The intersection of a triangle surface with the plane {x[axis] = value},
// as polylines of (u, v) pairs (see SliceField). Vertices on the plane count
// as lying just above it (x[axis] = value + epsilon), so every triangle
// gives zero or one segment, the segments of neighbouring triangles share
// their end points exactly (each is computed on the edge, from its
// lower-indexed vertex), and on a closed surface the polylines are closed
// loops. Segments are chained through shared edges; the order follows the
// triangle order, so the output is deterministic.
// Errors: Error(Usage) for an axis outside 0..2.
std::vector<std::vector<double>> plane_trace(const Surface& surface, int axis, double value);

// Samples the field on the plane: mu by SizingGrid::eval at every cell
// centre, inside by the exact point-in-domain test of `surface` (validated,
// closed), and the trace.
// Errors: Error(Usage) for an axis outside 0..2.
SliceField make_slice(const SizingGrid& field, const Surface& surface, int axis, double value);

// The colour scale's ends (see SliceField::scale_lo), and whether it is
// uniform: a range <= 1e-6 of its top.
void slice_scale(const SliceField& slice, double& lo, double& hi, bool& uniform);
// The colour of a cell: colour_map of (mu - lo) / (hi - lo) on the scale,
// or of 0.5 when the scale is uniform (K = 0); the legend of a uniform
// scale is a single band of that colour.
Rgb slice_colour(const SliceField& slice, double mu);

// The picture as an SVG document: a light grey background, one filled
// rectangle per inside cell in the group id="cells", the trace as black
// polylines in the group id="trace", the legend (group id="legend") with
// mu_max at the top and mu_min at the bottom, and `title` above.
std::string slice_svg(const SliceField& slice, const std::string& title);

// The same picture rasterised: each cell a block of pixels_per_cell^2
// pixels (1..64), the trace drawn as lines, the legend and the title in a
// small built-in bitmap font (digits, a few letters and signs; other
// characters are left blank).
RgbImage slice_image(const SliceField& slice, const std::string& title, int pixels_per_cell);

// Writes the picture to path, as SVG for a ".svg" extension and PNG for
// ".png" (case-insensitive; pixels per cell chosen so the plot is about
// 600 pixels wide, at least 2), atomically.
// Errors: Error(Usage) for another extension; Error(CannotCreate).
void write_slice_picture(const std::string& path, const SliceField& slice,
                         const std::string& title);

}  // namespace vtm
