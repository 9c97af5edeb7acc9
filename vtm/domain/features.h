// Sharp features of a triangle surface (§3.2, piecewise smooth domains):
// crease edges, crease polylines and corners, as plain flat arrays.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "../../vtm.h"

namespace vtm {

// The undirected edges of a surface and the triangles on each side.
struct EdgeAdjacency {
  std::vector<uint32_t> edges;       // 2 per edge: vertex a < vertex b, sorted by (a, b)
  std::vector<uint32_t> edge_faces;  // 2 per edge: the triangles on it; the
                                     // second is kNoFace on a border edge
  std::vector<uint32_t> face_edges;  // 3 per triangle: edge k joins corners k and k+1
  std::vector<uint8_t> manifold;     // 1 per edge: 1 when exactly two triangles share it
  size_t num_edges() const { return edges.size() / 2; }
};
constexpr uint32_t kNoFace = 0xFFFFFFFFu;

// Builds the edge adjacency of a surface.
// Inputs:  s  a triangle surface (any; valid ones give manifold = 1 everywhere)
// Output:  the unique edges, sorted, with their triangles (by increasing
//          index) and each triangle's three edges. An edge with three or more
//          triangles keeps the first two and has manifold = 0, as has a
//          border edge (one triangle).
// Complexity: O(T log T) for T triangles (one sort of the half-edges).
EdgeAdjacency edge_adjacency(const Surface& s);

// The indices in adj of the edges listed in pairs (2 per edge, a < b, as
// Features::edges), in the order of pairs; pairs that are no edge of adj
// are skipped.
std::vector<uint32_t> edge_indices(const EdgeAdjacency& adj, const std::vector<uint32_t>& pairs);

// The sharp features of a surface. Polyline p has the vertices
// polyline_vertices[polyline_offsets[p] .. polyline_offsets[p+1]) in order
// along the crease, and the crease edges between consecutive ones at
// polyline_edges[polyline_offsets[p] - p .. polyline_offsets[p+1] - p - 1)
// (one fewer); a closed loop repeats its first vertex at its end.
struct Features {
  std::vector<uint32_t> edges;             // 2 per crease edge: a < b, sorted by (a, b)
  std::vector<uint32_t> polyline_offsets;  // num_polylines() + 1, from 0
  std::vector<uint32_t> polyline_vertices;
  std::vector<uint32_t> polyline_edges;  // indices into edges (edge i = edges[2i], edges[2i+1])
  std::vector<uint32_t> corners;         // sorted vertex indices
  // What the filters did (detect_features with FeatureOptions): edges sharp
  // between their two triangles, those of them not sharp at the mesh's
  // scale, and those dropped as short isolated creases.
  size_t candidate_edges = 0, smooth_at_scale = 0, short_dropped = 0;
  // Of them, those of polylines running closer than kCrowdedDistance target
  // edges to another crease over most of their length (dropped), and the
  // target edge length at which they would all stay (about; 0: none).
  size_t crowded_dropped = 0;
  double crowded_keep_scale = 0;

  size_t num_edges() const { return edges.size() / 2; }
  size_t num_polylines() const {
    return polyline_offsets.empty() ? 0 : polyline_offsets.size() - 1;
  }
  // First and one-past-last index into polyline_edges for polyline p.
  size_t polyline_edge_begin(size_t p) const { return polyline_offsets[p] - p; }
  size_t polyline_edge_end(size_t p) const { return polyline_offsets[p + 1] - p - 1; }
  bool polyline_closed(size_t p) const {
    return polyline_vertices[polyline_offsets[p]] == polyline_vertices[polyline_offsets[p + 1] - 1];
  }
};

// Detects the sharp features of a surface.
// Inputs:  s              a closed, manifold, oriented surface
//          angle_degrees  an edge is a crease when the angle between the
//                         normals of its two triangles exceeds this (default
//                         20); 0 or less turns feature detection off
// Output:  crease edges; polylines = maximal chains of crease edges whose
//          inner vertices lie on exactly two crease edges, running from
//          corner to corner (or closed loops through no corner, starting at
//          their smallest vertex index); corners = vertices on exactly one
//          crease edge (ends of a crease) or on three or more.
//          Edges that are not shared by exactly two triangles (borders or
//          non-manifold edges of an invalid surface) count as creases, so
//          that they are kept; edges next to a zero-area triangle (no
//          normal) do not. Deterministic: depends only on the input arrays.
//          Noise filter: an open polyline whose two ends touch no other
//          crease and whose length is below min_isolated_length times the
//          bounding-box diagonal is dropped (scanned models such as
//          bunny00.off have hundreds of such one- or two-edge "creases" at
//          20 degrees; fitting them would pin vertices on noise). 0 keeps
//          every crease.
// Complexity: O(T log T).
Features detect_features(const Surface& s, double angle_degrees = Options().feature_angle,
                         double min_isolated_length = 0.05);

// How detect_features judges an edge.
struct FeatureOptions {
  // The crease angle (degrees); 0 or less turns detection off.
  double angle_degrees = Options().feature_angle;
  // The target edge length of the mesh, or 0. When > 0 an edge that is
  // sharp between its two triangles is a crease only if it is sharp at this
  // scale too: the mean normals of the surface on its two sides, over a
  // patch reaching `scale` from the edge's midpoint (at least 3/4 of its
  // length; never across a hard fold, kHardAngle), differ by more than the
  // angle plus kSpreadWeight times the spread of the normals within each
  // side (the bending the surface has there anyway; once the spread for an
  // edge that is itself a hard fold). Scan noise averages out over the
  // patch; the facets of a coarsely tessellated curved surface bend as much
  // within a side as across the edge; a machined crease has flat (or gently
  // curved) sides and keeps its full angle. Isolated open creases shorter
  // than two target edges are dropped too.
  double scale = 0;
  // As in detect_features above.
  double min_isolated_length = 0.05;
  // Threads for the judging (0: the hardware's); the result does not
  // depend on it.
  int threads = 0;
  // Triangles from this index on are made up (the caps of holes that
  // `--repair` adds): no edge of theirs is a crease.
  size_t smooth_from = SIZE_MAX;
  // Is an edge of one triangle (a border) a crease? Not on the boundary
  // `--repair` keeps: its borders are gaps (cuts along self-intersections,
  // T-junctions where degenerate triangles were dropped), not folds.
  bool border_creases = true;
};
Features detect_features(const Surface& s, const FeatureOptions& options);

namespace features_detail {
// Unit normal (0 for a zero-area triangle), centroid and area per triangle;
// the angle between the normals of each manifold edge's two triangles
// (radians, 0 on other edges), per edge of adj.
struct FaceFrames {
  std::vector<double> normal, centroid, area, edge_angle;
};
FaceFrames face_frames(const Surface& s, const EdgeAdjacency& adj);
// Patches do not grow across edges sharper than this (radians, 60 degrees).
constexpr double kHardAngle = 1.0471975511965976;
// The patch of crease_at_scale stops growing at this many triangles.
constexpr size_t kMaxPatchFaces = 4096;
constexpr double kSpreadWeight = 2.0;
// Creases closer than this many target edges to another crease over at
// least kCrowdedShare of their length are dropped; at most this many
// samples are spent judging that (beyond: no crease is judged crowded).
constexpr double kCrowdedDistance = 0.3;
constexpr double kCrowdedShare = 0.5;
constexpr size_t kMaxCrowdingSamples = size_t(1) << 22;
struct ScaleAngles {
  double jump = 0;    // radians between the two sides' mean normals
  double spread = 0;  // radians: the larger side's mean angle to its own mean normal
  size_t faces = 0;   // triangles in the patch
};
// Judges the manifold edge e of adj at the given radius (see
// FeatureOptions::scale). stamp (one entry per triangle, never holding
// `mark` on entry) and queue are scratch space.
ScaleAngles crease_at_scale(const Surface& s, const EdgeAdjacency& adj, const FaceFrames& frames,
                            uint32_t e, double radius, std::vector<uint32_t>& stamp, uint32_t mark,
                            std::vector<uint32_t>& queue);
}  // namespace features_detail

}  // namespace vtm
