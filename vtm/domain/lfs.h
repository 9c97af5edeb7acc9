// Local feature size of the boundary (§3.2): the control mesh (a Delaunay
// tetrahedralization of a dense sampling of the surface), its poles (the
// discrete medial axis, Amenta & Bern 1998), a static kd-tree over the
// poles, and lfs(x) = distance from x to the nearest pole.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "../../delaunay/delaunay.h"
#include "../../vtm.h"
#include "../util/cancel.h"

namespace vtm {

struct LfsOptions {
  // Sampling rule: a triangle whose local lfs estimate is lambda gets samples
  // at most kappa * lambda apart. 1/3 keeps the poles near the medial axis,
  // and is coarse enough not to resolve the small dihedral angles of a
  // faceted smooth surface (a spacing h near an edge of dihedral theta puts
  // poles at depth ~h / theta; with h = lambda / 3 that stays >= lambda for
  // theta up to 19 degrees).
  double kappa = 0.5;
  // Edges whose dihedral angle (between the face normals) exceeds this are
  // sharp creases, as in detect_features; 0 makes every edge smooth.
  double feature_angle_degrees = Options().feature_angle;
  // The creases the mesher fits (vertex pairs a < b sorted by (a, b), as
  // Features::edges), or null. When given, they are the sharp edges instead
  // of the angle test, and the medial sheets that only they make are no
  // poles: see build.
  const std::vector<uint32_t>* creases = nullptr;
  // Refinement rounds after the first (vertices-only) control mesh; stops
  // earlier when no triangle needs more samples.
  int max_rounds = 4;
  // Spacing floor sqrt(A / max_samples) for a surface of area A: bounds the
  // control mesh near sharp creases, where lfs tends to zero and no finite
  // sampling converges. About max_samples samples at most, plus the vertices.
  size_t max_samples = 500000;
  // The cap of the control samples of any round, beyond the vertices, as
  // bounded before they are made: surfaces that need more (one triangle
  // 10^6 times longer than the rest: a wrong coordinate) get Error(BadInput)
  // instead of taking the machine's memory. Fat triangles at the spacing
  // floor need about 4 * max_samples.
  size_t max_control_samples = 10 * max_samples;
  // Threads for the lfs queries of the control samples (0: the hardware's);
  // the result does not depend on it.
  int threads = 0;
  const Canceller* cancel = nullptr;  // polled in the long steps (may throw)
};

// The local feature size of a surface. Built once, then queried (const,
// thread-safe queries).
class LocalFeatureSize {
 public:
  LocalFeatureSize();
  ~LocalFeatureSize();
  LocalFeatureSize(LocalFeatureSize&&) noexcept;
  LocalFeatureSize& operator=(LocalFeatureSize&&) noexcept;

  // Builds the control mesh, its poles and the kd-tree.
  // Inputs:  s        a closed, manifold, outward-oriented surface
  //          options  the sampling rule
  // Output:  the structure, ready for queries. The control mesh samples the
  //          surface with: its vertices; then, round after round, every
  //          triangle whose longest edge exceeds h_t = max(kappa * lambda_t,
  //          sqrt(A / max_samples)) gets samples: its edges are cut into
  //          pieces at most h apart (h = the smaller h_t of the edge's two
  //          triangles), and its inside gets rows of points parallel to its
  //          longest edge, ceil(height / h_t) rows, at most h_t apart along
  //          each row (so thin triangles get only their edge samples).
  //          lambda_t is the median of the current lfs estimates at the
  //          triangle's samples (vertices, edge and inside samples): the
  //          median, not the minimum, so the zero lfs at a sharp crease does
  //          not drive a whole coarse triangle to the floor. A triangle is
  //          resampled only when h_t shrinks by 20% or more, so rounds stop.
  //          Fine smooth meshes (edges < lfs / 3) get no extra samples at all:
  //          the vertices already sample the smooth shape they approximate.
  //          Poles per control vertex v (Amenta-Bern): first pole = the
  //          circumcenter of largest radius among v's finite tets, or, when v
  //          is on the convex hull, a pole at infinity along the mean outward
  //          normal of v's hull facets (not stored); second pole = the
  //          circumcenter of largest radius among v's tets on the other side,
  //          dot(c - v, first pole direction) < 0. Tets too flat for their
  //          circumcenter to be computed reliably (cocircular samples on a
  //          plane: the computed centre is rounding noise, or inf/NaN) are
  //          skipped; a flat tet's true Voronoi vertex set is a segment whose
  //          ends are circumcenters of other tets, so nothing is lost.
  //          With options.creases, a pole whose tet's samples lie on two or
  //          more smooth patches (faces joined across non-crease edges) that
  //          pairwise share a vertex, with no two of their faces facing each
  //          other (normals 120 degrees or more apart), is dropped: it lies
  //          on the medial sheet a crease or corner makes, where lfs tends
  //          to zero at any sampling. What is left measures the distance to
  //          non-adjacent parts and the curvature of each patch (the feature
  //          size of a piecewise smooth surface), so a box gets half its
  //          side, not zero at its edges, and a thin plate its thickness.
  //          Deterministic.
  // Errors:  throws Error(BadInput) for a surface with fewer than 4
  //          non-coplanar points or non-finite coordinates, or one that
  //          needs more than options.max_control_samples samples (naming
  //          the triangle that asks for the most, and the memory).
  // Complexity: O(n log n) per round in the number n of control samples.
  void build(const Surface& s, const LfsOptions& options = {});

  // lfs at a point: the distance to the nearest pole. Meant for points on the
  // surface, defined everywhere.
  double operator()(const double p[3]) const;
  // lfs at n points xyz[3i..3i+2], written to out[i], on up to `threads`
  // threads (0: the hardware's).
  void evaluate(const double* xyz, size_t n, double* out, int threads = 1) const;

  // The poles, 3 doubles each (finite ones only).
  const std::vector<double>& poles() const { return poles_; }
  size_t num_poles() const { return poles_.size() / 3; }
  // The control mesh: its samples (the surface vertices first, in order, then
  // the supersamples) and their lfs estimates.
  const std::vector<double>& samples() const { return samples_; }
  size_t num_samples() const { return samples_.size() / 3; }
  const std::vector<double>& sample_lfs() const { return sample_lfs_; }
  const vtm_delaunay::Delaunay& control_mesh() const { return control_; }
  // Rounds of the control mesh that were built (1 = vertices only).
  int rounds() const { return rounds_; }

 private:
  struct Tree;
  std::vector<double> poles_, samples_, sample_lfs_;
  vtm_delaunay::Delaunay control_;
  std::unique_ptr<Tree> tree_;
  double fallback_ = 0;  // lfs when there is no pole: the bounding box diagonal
  int rounds_ = 0;
};

// The poles of a Delaunay tetrahedralization (Amenta-Bern, as described for
// LocalFeatureSize::build), each stored once, in tet slot order.
// Inputs:  dt  a built Delaunay tetrahedralization
//          xyz its points, 3 per vertex (the array dt was built from)
//          keep  if set, a pole tet (its 4 vertices) is kept only when
//                keep says so
// Output:  3 doubles per pole.
std::vector<double> compute_poles(const vtm_delaunay::Delaunay& dt, const double* xyz,
                                  const std::function<bool(const uint32_t*)>& keep = {});

}  // namespace vtm
