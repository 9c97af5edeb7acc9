// The optimiser of vtm/optimise/odt.cpp as a state and its phases, for odt.cpp and
// its tests (tests/test_odt.cpp). Internal: not part of vtm.h.
//
// One iteration of the loop of §3.5 (optimize() is its driver):
//
//   triangulate             the Delaunay of the current points (§2.2)
//   boundary_quadrature     the boundary vertices and their CCVT sums (§3.5):
//     bound_nearby_moves      how far each vertex's neighbourhood moved, its safe radius
//     assign_sample_owners    each quadrature sample's nearest vertex
//     sum_boundary_samples    per vertex, the CCVT sums of its samples
//     refuse_small_captures   the capture threshold
//     pin_corners             corners take their nearest vertex
//     mark_boundary_vertices  boundary or interior, for this iteration
//   compute_tet_terms       per tet, the terms of Eq. 8
//   sum_odt_terms           per vertex, the Eq. 8 sums over its star
//   plan_relocations        boundary balancing and teleportation (§3.6)
//   set_destinations        where the relocated vertices go
//   select_active_vertices  selective optimisation (§3.6)
//   move_vertices           every vertex to its target (vertex_target),
//                           the next Delaunay built alongside
//   finish_iteration        the largest move, the switch to selective
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "odt.h"

namespace vtm {

namespace odt_detail {

// Where a tet stands, for the quality-driven tricks. A cap has four
// boundary vertices and its centroid inside: on a curved boundary such
// tets are flat by nature, and the extraction peels most.
enum TetClass : uint8_t { kInteriorTet = 0, kMixedTet = 1, kCapTet = 2, kOutsideTet = 3 };

// Everything one run of the optimiser keeps between its phases. The sums
// are 4 doubles per vertex: the weighted sum of positions (x, y, z) and
// the sum of the weights, so that a vertex's target is sum / weight.
struct OdtState {
  // The run's inputs, kept by reference. start_owners: the sample owners
  // of an earlier run (see optimize), or null.
  OdtState(std::vector<double>& points, const OdtBoundary& boundary, const SizingFunction& mu,
           const OdtOptions& options, vtm_delaunay::Delaunay& dt,
           std::vector<uint8_t>* kinds = nullptr,
           const std::vector<uint32_t>* start_owners = nullptr);

  std::vector<double>& points;  // 3 per vertex: the current positions
  const OdtBoundary& boundary;
  const SizingFunction& mu;
  const OdtOptions& options;
  vtm_delaunay::Delaunay& dt;   // the Delaunay of points, once triangulated
  std::vector<uint8_t>* kinds;  // if not null: each vertex's VertexKind

  // Per-run constants.
  const size_t n;           // vertices
  const bool blend;         // boundary vertices blend in Eq. 8 (boundary_odt > 0)
  const int balance_last;   // the last iteration that may balance
  const int teleport_last;  // the last iteration that may teleport
  const double edge_unit;   // moves are measured in edge_unit * mu
  const unsigned threads;
  const unsigned mu_threads;  // threads that may call mu at once
  const bool start_owners;    // owner came in from an earlier run

  // This iteration (set by begin_iteration).
  int iteration = 0;
  bool balance_now = false, teleport_now = false;
  bool need_rr = false;  // tet radius ratios and classes wanted
  bool relax = false;    // interior moves over-relaxed
  bool selective = false;

  // The boundary quadrature. Per sample (surface, then crease): its nearest
  // vertex, and how much the vertices may move before that can change.
  std::vector<uint32_t> owner;
  std::vector<float> slack;
  std::vector<uint32_t> corner_owner;  // per corner: its nearest vertex
  VertexGraph graph;                   // the Delaunay neighbours

  // Per vertex.
  std::vector<double> surface, crease;   // CCVT sums of its samples
  std::vector<double> interior;          // Eq. 8 sums over its star
  std::vector<double> inner;             // the same over its inside tets only
  std::vector<double> area;              // restricted Voronoi area / mu^2
  std::vector<double> normal_sum;        // 3 per vertex: sum of area * normal
  std::vector<uint32_t> crease_edge;     // 3 per vertex: its samples' crease edges
  std::vector<int32_t> pin;              // the corner it is pinned to, or -1
  std::vector<uint8_t> is_boundary;      // surface, crease or corner vertex
  std::vector<uint8_t> seed, active;     // selective: near a bad tet
  std::vector<double> next, move, step;  // new position, move in edge units, move
  std::vector<float> near_step;          // the largest step around it
  std::vector<double> safe2;             // (half its nearest neighbour's distance)^2

  // Per tet slot: clamped circumcenter (3), weight |T| / mu^3, whether it
  // counts for the inner sums, radius ratio and TetClass (when need_rr).
  std::vector<double> tet_center, tet_weight, tet_rr;
  std::vector<uint8_t> tet_inside, tet_class;

  // Relocations of this iteration: per vertex its index in centroids
  // (kNone: none), empty when nothing is relocated.
  std::vector<uint32_t> destination;
  std::vector<double> centroids;

  // dt already holds the Delaunay of points (built during the last moves).
  bool rebuilt = false;
  double next_delaunay_seconds = 0;

  // Do v's surface samples face one way (see kOneSided)?
  bool one_sided(size_t v) const;
  // Is v's position recomputed this iteration (see selective)?
  bool updates(size_t v) const;
  // Has v a boundary vertex among its Delaunay neighbours?
  bool next_to_boundary(size_t v) const;
};

// The phases, in the order of an iteration.
OdtIteration begin_iteration(OdtState& s, int iteration);
void triangulate(OdtState& s, OdtIteration& it);
void boundary_quadrature(OdtState& s, OdtIteration& it);  // the next six, in order
void bound_nearby_moves(OdtState& s);
void assign_sample_owners(OdtState& s, OdtIteration& it);
void sum_boundary_samples(OdtState& s);
void refuse_small_captures(OdtState& s, OdtIteration& it);
void pin_corners(OdtState& s, OdtIteration& it);
void mark_boundary_vertices(OdtState& s, OdtIteration& it);
void compute_tet_terms(OdtState& s);
void sum_odt_terms(OdtState& s);
std::vector<uint32_t> plan_relocations(OdtState& s, OdtIteration& it);
void set_destinations(OdtState& s, const std::vector<uint32_t>& plan);
void select_active_vertices(OdtState& s);
// p = where vertex v goes this iteration, from its sums (before any
// relocation): its corner, crease or surface target, or Eq. 8.
void vertex_target(const OdtState& s, size_t v, double* p);
// it.seconds_update counts from t0.
void move_vertices(OdtState& s, OdtIteration& it, std::chrono::steady_clock::time_point t0);
void finish_iteration(OdtState& s, OdtIteration& it);

// The guard on Eq. 8's circumcenters (flat tets and hull tets have theirs
// run off): a circumcenter farther than sqrt(longest2) from the centroid g
// is pulled back onto that ball, onto g itself when the distance overflows.
void clamp_circumcenter(const double g[3], double longest2, double center[3]);

}  // namespace odt_detail

}  // namespace vtm
