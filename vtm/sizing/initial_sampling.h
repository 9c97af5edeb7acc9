// Initial vertex positions (paper §3.4): error diffusion over the sizing
// grid, so the local density of points follows 1/mu^3.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "../util/cancel.h"
#include "sizing_field.h"

namespace vtm {

// Places exactly n points inside the domain.
//
// Pass 1 sums the mass dv / mu^3 over the inside nodes (dv = h^3) to scale
// it to n points. Pass 2 walks the nodes along a serpentine path (rows
// alternate direction, and so do the slices' rows, so consecutive nodes are
// grid neighbours), rounds each node's mass plus the residual carried to it
// to an integer count, places that many points jittered inside the node's
// cell, and carries the rounding residual on to the next inside node. The
// paper diffuses the residual to several neighbours (Ostromoukhov); with
// the small per-node masses of a fine sizing grid that lets mass pile up in
// the front of not yet visited nodes (measured: octant counts off by 5
// Poisson sigmas at 1000 points), while carrying it along the path keeps
// every prefix of the path within half a point of its mass.
// Inputs:  field   the sizing grid, with its inside flags
//          n       the number of points
//          seed    jitter seed: the same seed gives the same points
//          inside  exact inside test for jittered points; a point that
//                  fails it is redrawn, and after 8 failures the node
//                  itself (which is inside) is used
// Output:  3n coordinates.
// Errors:  Error(BadInput) when no grid node is inside the domain.
std::vector<double> initial_sampling(const SizingGrid& field, size_t n, uint64_t seed,
                                     const std::function<bool(const double*)>& inside,
                                     const Canceller* cancel = nullptr);

}  // namespace vtm
