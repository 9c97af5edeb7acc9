// Sliver removal after the optimisation (paper §3.6, "boundary vertex
// jittering", generalised to every vertex of a sliver): ODT leaves a few
// flat tets where its energy is nearly indifferent, mostly next to the
// boundary and where the sizing grades fast. For each sliver, each of its
// movable vertices tries a small set of nearby positions (boundary vertices
// only in their tangent plane, then back onto the surface); a position is
// judged by the Delaunay tetrahedralization of the vertex's 2-ring with the
// vertex moved there, and kept if it raises the worst radius ratio among
// the vertex's tets inside the domain. Rounds of moves alternate with global
// Delaunay rebuilds until no sliver is left or none improves. Within a
// round the slivers are tried in parallel, each on the points as they
// stand, and the moves taken in order, worst sliver first, skipping a move
// whose 2-ring another move of the same pass has changed (tried again in
// the next pass): the result does not depend on the thread count.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "../../delaunay/delaunay.h"
#include "../../vtm.h"
#include "../domain/aabb_tree.h"
#include "odt.h"

namespace vtm {

struct SliverOptions {
  double target = 0.4;  // radius ratio below which a tet is worked on
  int rounds = 12;      // move rounds (each followed by a rebuild)
  // Random directions per vertex and step, after 2 along the opposite face
  // normal.
  int directions = 6;
  uint64_t seed = Options().seed;
  // Slivers worked on per round, worst first: at most the larger of
  // min_per_round and (vertices / vertices_per_sliver).
  size_t min_per_round = 2000;
  size_t vertices_per_sliver = 200;
  // Threads for the parallel passes (0: the hardware's, at most 8); the
  // result does not depend on it. mu must then be thread-safe.
  int threads = Options().threads;
};

struct SliverStats {
  size_t slivers_before = 0, slivers_after = 0;  // inside tets below target
  size_t moves = 0;                              // accepted vertex moves
  int rounds = 0;
};

// Inputs:  points      3 per vertex (moved in place)
//          kinds       per vertex (optimize): interior and surface vertices
//                      move; crease and corner vertices stay
//          dt          the Delaunay tetrahedralization of points (rebuilt)
//          tree        the input surface (inside tests, projection)
//          mu          the sizing field; edge_scale * mu is the edge length
// Output:  points and dt updated; the figures of the run.
SliverStats remove_slivers(std::vector<double>& points, const std::vector<uint8_t>& kinds,
                           vtm_delaunay::Delaunay& dt, const AabbTree& tree,
                           const SizingFunction& mu, double edge_scale,
                           const SliverOptions& options = {});

}  // namespace vtm
