// The energy minimisation (paper §2.2-2.3 and §3.5): alternate the global
// Delaunay connectivity and the optimal vertex positions, interior vertices
// by Eq. 8 (ODT), boundary vertices by the CCVT quadrature of the boundary.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "../../delaunay/delaunay.h"
#include "../../vtm.h"
#include "../domain/aabb_tree.h"
#include "../domain/quadrature.h"
#include "../util/cancel.h"

namespace vtm {

// The relative sizing field mu, as a function of position (the sizing grid
// or a user's function).
using SizingFunction = std::function<double(const double*)>;

// The defaults of the fields that vtm::Options also has are Options' own
// (one place for every default); the mesher sets them from the caller's.
struct OdtOptions {
  int max_iterations = Options().iterations;
  // Stop when no vertex moves more than tolerance times the target edge
  // length (edge_scale * mu, or mu when edge_scale is 0) at its position.
  double tolerance = Options().tolerance;
  // The edge length the budget asks for, in units of mu: a good mesh has
  // edges of about edge_scale * mu(x) near x. 0 = unknown (no balancing).
  double edge_scale = 0;
  // Boundary balancing (a form of the paper's teleportation, §3.6): the
  // CCVT captures every vertex that comes near the boundary and never lets
  // one go, so the boundary ends up denser than the interior. Every
  // `balance_every` iterations up to `balance_until` (a fraction of
  // max_iterations), the boundary vertices beyond the count a triangular
  // lattice of edge edge_scale * mu would have (times balance_factor) are
  // moved, those with the smallest restricted Voronoi areas first, to the
  // centroids of the largest interior tets. The Delaunay of a good interior
  // has longer edges than the lattice estimate, so the best factor is below
  // 1: 0.7 measured best on the torus, fandisk and joint. 0 turns it off.
  int balance_every = 5;
  double balance_until = 0.6;
  double balance_factor = 0.7;
  // Surface vertices: the paper moves them to the centroid of their
  // quadrature samples (CCVT). That spaces them well but ignores the tets:
  // blended with weight boundary_odt with the Eq. 8 position over their
  // inside tets, then projected onto the surface, the tets along the
  // boundary come out markedly better (torus 1K: mean radius ratio 0.865 ->
  // 0.887). 0 gives the paper's rule.
  double boundary_odt = 0.5;
  // The capture threshold: from the second iteration on, an interior
  // vertex becomes a boundary vertex only if its samples cover at least
  // capture_area times the hexagonal cell of the lattice of edge
  // edge_scale * mu (relative to mu^2). An interior vertex near the surface
  // often takes a sliver of it (a few % of a cell), jumps most of an edge
  // onto the surface, and leaves a hole in the interior layer and a crowd
  // on the surface: slivers on both sides, and a boundary that keeps
  // growing after balancing ends (bunny00 at 49K, K = 1: some 10 such
  // captures per iteration to the last one). Below the threshold its
  // samples are left out of that iteration's CCVT. 0 gives the paper's
  // rule (any sample makes a boundary vertex).
  double capture_area = Options().capture_area;
  // Over-relaxation of the interior moves (beyond the paper): for the first
  // over_relaxation_until (a fraction of max_iterations) iterations, an
  // interior vertex goes over_relaxation times its Eq. 8 step, x + w (x* - x).
  // Like over-relaxed Lloyd iterations, this converges in fewer iterations;
  // w > 1 to the end keeps the vertices from settling, hence the cut-off
  // (measured in the README's table of the tricks). 1 gives the paper's
  // update.
  double over_relaxation = Options().over_relaxation;
  double over_relaxation_until = 0.75;
  // Selective optimisation (§3.6): once the bulk of the vertices (the 90th
  // percentile of the moves) moves less than selective_move edge lengths,
  // and boundary balancing is over, each iteration updates only the
  // vertices of tets with an interior vertex and radius ratio below
  // selective_ratio, and
  // their Delaunay neighbours; the quadrature re-assigns only the samples
  // of vertices next to one that moved. Off: selective_move = 0.
  double selective_move = Options().selective_move;
  double selective_ratio = 0.3;
  // Teleportation (§3.6): every teleport_every iterations after boundary
  // balancing, up to teleport_until (a fraction of max_iterations), the
  // interior vertices with the smallest Voronoi cells relative to mu (the
  // densest spots) move to the centroids of the interior tets (four
  // interior vertices) with the worst radius ratio, if below
  // teleport_ratio; at most max(1, n / 1000) per round. 0 turns it off.
  int teleport_every = Options().teleport_every;
  double teleport_until = 0.8;
  double teleport_ratio = 0.3;
  // Threads for the data-parallel passes (0: the hardware's, at most 8).
  // The result does not depend on it.
  int threads = 0;
  // May mu be called from several threads at once? (The sizing grid may; a
  // user's function is called from one thread only.)
  bool mu_thread_safe = false;
  // Called after each iteration with its number (from 1) and the largest
  // relative move; returning false stops the optimisation.
  std::function<bool(int, double)> on_iteration;
  // Polled between the steps of each iteration and within the long ones
  // (may throw); the Delaunay's own interrupt is the caller's to set.
  const Canceller* cancel = nullptr;
};

// What one iteration did, for the report and the benchmarks.
struct OdtIteration {
  double max_move = 0;          // largest move / target edge length
  size_t boundary = 0;          // vertices that received boundary samples
  size_t pinned = 0;            // vertices pinned to corners
  size_t balanced = 0;          // boundary vertices moved into the interior
  size_t teleported = 0;        // vertices teleported to bad interior tets
  size_t captured = 0;          // interior vertices that became boundary vertices
  bool balancing_over = false;  // after the last boundary-balancing iteration (balance_until)
  size_t refused = 0;           // interior vertices kept interior by capture_area
  size_t updated = 0;           // vertices whose position was recomputed (all, unless selective)
  size_t walks = 0;             // quadrature samples that searched their nearest vertex
  bool selective = false;       // a selective iteration
  // Seconds: the Delaunay's own time (with threads >= 2, it overlaps the
  // last iteration's update, which is then counted up to its last move).
  double seconds_delaunay = 0, seconds_quadrature = 0, seconds_update = 0;
};

// The boundary as the optimisation sees it: quadrature samples with their
// weights already divided by the sizing field (surface ds / mu^4, crease
// dl / mu^3), the corners, and the surface's tree for inside tests.
struct OdtBoundary {
  std::vector<double> surface_points, surface_weights;
  std::vector<double> surface_areas;  // ds / mu^2 per surface sample
  std::vector<float>
      surface_normals;  // 3 per surface sample: its triangle's unit normal (may be empty)
  std::vector<double> crease_points, crease_weights;
  std::vector<uint32_t> crease_elements;  // per crease sample: its crease edge
  std::vector<double> crease_segments;    // 6 per crease edge: its two ends
  std::vector<double> corners;            // 3 per corner
  const AabbTree* tree = nullptr;
};

// Weights the quadrature samples by the sizing field. The crease edges'
// ends (6 doubles per edge of features, in its order) let crease vertices
// be projected onto their creases; the triangles' unit normals (3 per
// triangle) tell two-sided vertices; both may be empty.
// q is taken by value: its points move into the result (pass it moved).
// cancel, if given, is polled every few thousand samples. threads: how
// many threads may call mu at once (1 unless mu is thread-safe); the
// weights are the same on any count.
OdtBoundary make_odt_boundary(Quadrature q, const SizingFunction& mu, const AabbTree& tree,
                              std::vector<double> crease_segments = {},
                              const std::vector<float>& triangle_normals = {},
                              const Canceller* cancel = nullptr, unsigned threads = 1);

// Runs the minimisation from the given points.
// Inputs:  points    3n coordinates, the initial sites (inside the domain)
//          boundary  the weighted quadrature and the surface tree
//          mu        the sizing field
//          options   iteration cap, tolerance, callback
// Output:  points moved in place; dt holds the Delaunay triangulation of the
//          final points; the per-iteration record is returned.
// The interior update averages the circumcenters c_j of the tets around a
// vertex with weights |T_j| / mu^3(centroid_j) (Eq. 8). Guard: a circumcenter
// farther from its tet's centroid than the tet's longest edge (flat tets,
// hull tets, whose circumcenters run off) is pulled back onto that ball, so
// one bad tet cannot throw a vertex out; a vertex whose update would leave
// the domain keeps its position (it will pick up boundary samples, or its
// neighbours will move, at the next iteration).
// The Delaunay graph of dt (Delaunay::vertex_graph): vertex v's
// neighbours are adj[start[v] .. start[v+1]).
struct VertexGraph {
  std::vector<uint32_t> start, adj;
  vtm_delaunay::Delaunay::GraphScratch scratch;  // kept from one build to the next
  void build(const vtm_delaunay::Delaunay& dt, unsigned threads = 1) {
    dt.vertex_graph(start, adj, threads, &scratch);
  }
};

// What a vertex was at the last iteration (the quadrature decides).
enum VertexKind : uint8_t {
  kInteriorVertex = 0,
  kSurfaceVertex = 1,
  kCreaseVertex = 2,
  kCornerVertex = 3
};

// If kinds is given, it receives the kind of every vertex at the last
// iteration. If sample_owners is given, it receives each quadrature
// sample's nearest vertex at the last iteration; when it comes in with one
// entry per sample (the owners of an earlier run whose vertices are the
// first ones of points), the first iteration walks from those instead of
// searching a kd-tree.
std::vector<OdtIteration> optimize(std::vector<double>& points, const OdtBoundary& boundary,
                                   const SizingFunction& mu, const OdtOptions& options,
                                   vtm_delaunay::Delaunay& dt,
                                   std::vector<uint8_t>* kinds = nullptr,
                                   std::vector<uint32_t>* sample_owners = nullptr);

// Delaunay refinement (§3.6): where to add `count` vertices. Ranks the
// finite tets whose circumcenter lies inside the domain by circumradius /
// mu(circumcenter), largest first, and returns the circumcenters of the
// first `count` (3 doubles each; fewer if there are not enough such tets).
// Ties are broken by tet slot, so the result is deterministic.
std::vector<double> refinement_sites(const vtm_delaunay::Delaunay& dt,
                                     const std::vector<double>& points, const SizingFunction& mu,
                                     const AabbTree& tree, size_t count);

}  // namespace vtm
