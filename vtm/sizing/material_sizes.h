// Per-material target edge lengths (Options::material_edge_lengths, `vtm
// mesh --size LABEL=H`) imposed on the sizing grid.
//
// The mesher's target edge length is s * mu(x), s the scale at which the
// field's vertex count (sqrt(2) / (s mu)^3 per unit volume) is the budget
// N. In a sized material mu is set to H / s; elsewhere the automatic
// field stays. With A the mass of the unsized nodes (the sum of dv / mu^3)
// and B that of the sized ones at their sizes (dv / H^3), the budget gives
// s^3 = c A / (1 - c B), c = sqrt(2) / N: solved directly, no iteration.
// The jump at a material's interface is then graded: mu(x) <= mu(y) + K |x
// - y| for neighbouring nodes, by two sweeps over the grid (a chamfer
// distance), after which s is solved again (twice). When every material
// has a size there is no budget to share: s = 1, mu = H, and the vertex
// count follows from the sizes.
#pragma once

#include <cstddef>
#include <vector>

#include "../domain/materials.h"
#include "../util/cancel.h"
#include "sizing_field.h"

namespace vtm {

// Inputs:  field    the automatic field (mu and inside flags per node)
//          labeler  the label of a point
//          sizes    per label (index label - 1) the target edge length, or
//                   0 for the automatic field
//          budget   N
//          K        the gradation across the jumps (0 is taken as 1)
// Output:  field.mu changed as above; the vertex count to mesh with (N, or
//          the sizes' own count when every material has one).
// Errors:  Error(Usage) when the sized materials alone need more than N
//          vertices (naming the count they need).
size_t apply_material_sizes(SizingGrid& field, const MaterialLabeler& labeler,
                            const std::vector<double>& sizes, size_t budget, double K,
                            int threads = 1, const Canceller* cancel = nullptr);

}  // namespace vtm
