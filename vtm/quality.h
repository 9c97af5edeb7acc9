// Mesh quality and validity: the shape of single tetrahedra (radius ratio,
// dihedral angles, volume), the validity of a whole TetMesh (orientation,
// facet sharing, a closed 2-manifold boundary), and a report of both with
// histograms and, given the input surface, the distance between the mesh
// boundary and that surface. Printed as aligned text or as one JSON object.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "../vtm.h"

namespace vtm {

// ---- one tetrahedron -----------------------------------------------------
// Points are 3 doubles each. Computed in floating point (not exact).

// Signed volume: positive for a right-handed (positively oriented) tet.
double tet_volume(const double* a, const double* b, const double* c, const double* d);

// Radius ratio 3 * inradius / circumradius, in [0, 1]: 1 for the regular
// tetrahedron, 0 for a flat one. Independent of the orientation.
double tet_radius_ratio(const double* a, const double* b, const double* c, const double* d);

// The six interior dihedral angles in degrees, at the edges in the order
// ab, ac, ad, bc, bd, cd. Independent of the orientation; a flat tet has
// angles of 0 and 180 degrees.
void tet_dihedral_angles(const double* a, const double* b, const double* c, const double* d,
                         double degrees[6]);

struct TetShape {
  double volume = 0;        // signed, as tet_volume
  double radius_ratio = 0;  // as tet_radius_ratio
  double dihedral[6] = {};  // as tet_dihedral_angles
  double min_dihedral = 0, max_dihedral = 0;
};
TetShape tet_shape(const double* a, const double* b, const double* c, const double* d);

// ---- a whole mesh --------------------------------------------------------

// The boundary of the tets: the facets that belong to exactly one tet,
// oriented counterclockwise seen from outside that tet (3 indices each), in
// the order of their tets. Requires valid vertex indices (see check_mesh).
std::vector<uint32_t> boundary_triangles(const TetMesh& mesh);

// Validity of a mesh. Returns the problems found, one sentence each, empty
// when the mesh is valid; indices are 0-based as in TetMesh. Checked:
// array sizes; finite coordinates; vertex indices in range; every tet
// positively oriented (exact orient3d); no facet in more than two tets, and
// the two tets of an interior facet on opposite sides of it; the boundary
// (facets in exactly one tet) a closed 2-manifold: every boundary edge in
// exactly two boundary triangles, once in each direction, and the boundary
// triangles around every boundary vertex a single fan; every vertex used by a
// tet; when mesh.triangles is not empty, that it is the computed boundary
// (as a set of oriented triangles, each once); refs arrays of the right size.
// At most max_per_kind messages of each kind are listed, then a count of the
// rest. When indices are out of range only the index problems are reported.
std::vector<std::string> check_mesh(const TetMesh& mesh, size_t max_per_kind = 10);

// The connected pieces of a mesh: tets are connected when they share a
// facet. Requires valid vertex indices (see check_mesh).
size_t connected_pieces(const TetMesh& mesh);

// Everything `vtm quality` reports about a mesh.
struct QualityReport {
  static constexpr int kRadiusRatioBins = 20;  // over [0, 1], 0.05 wide
  static constexpr int kDihedralBins = 18;     // over [0, 180] degrees, 10 wide
  static constexpr double kSliverRadiusRatio = 0.25;

  std::string name;  // shown in the title (e.g. the file name); may be empty
  size_t vertices = 0, tets = 0, boundary_triangles = 0;
  double volume = 0;  // sum of the signed tet volumes

  // Radius ratio over the tets. The last bin is closed: [0.95, 1].
  double radius_ratio_min = 0, radius_ratio_mean = 0;
  std::array<size_t, kRadiusRatioBins> radius_ratio_histogram{};
  size_t slivers = 0;  // tets with radius ratio < kSliverRadiusRatio

  // Dihedral angles: all six of every tet, so the histogram sums to 6 * tets.
  double dihedral_min = 0, dihedral_max = 0;
  std::array<size_t, kDihedralBins> dihedral_histogram{};

  size_t inverted = 0;                // tets with exact orient3d <= 0
  std::vector<std::string> problems;  // check_mesh; empty when valid
  // Remarks that do not make the mesh invalid: with
  // QualityOptions::triangles_must_be_boundary false, how the listed
  // triangles differ from the boundary of the tets.
  std::vector<std::string> notes;

  // Distance between the mesh boundary and the input surface, in percent of
  // the diagonal of the input's bounding box (see quality_report).
  bool has_surface_distance = false;
  double distance_mean_percent = 0, distance_max_percent = 0;

  // Phases timed by the caller, in the order added: printed as a "time"
  // section and as the JSON object "time": {"phase": seconds, ...}.
  std::vector<std::pair<std::string, double>> times;
  void add_time(const std::string& phase, double seconds) { times.emplace_back(phase, seconds); }
};

// Computes the report of a mesh: counts, shape statistics, check_mesh, and,
// when input is given (a non-empty surface), the surface distance. The
// distance is symmetric and sampled: the 7 points (corners, edge midpoints,
// centroid) of every boundary triangle of the mesh are measured to the input
// and those of every input triangle to the mesh boundary; the mean is the
// area-weighted mean over both directions pooled (the 7 samples weighted
// 1/20, 2/15, 9/20, a rule exact for cubic integrands), the max the largest
// sample (the Hausdorff distance, sampled). Geometry is skipped when
// check_mesh finds indices out of range. Throws Error(BadInput) when the
// input surface has an index out of range.
QualityReport quality_report(const TetMesh& mesh, const Surface* input = nullptr);

// Options of quality_report.
struct QualityOptions {
  // true (vtm's own meshes): mesh.triangles, when not empty, must be exactly
  // the boundary of the tets, as check_mesh requires. false (meshes from
  // other programs, whose files list surface triangles with their own
  // orientation or on internal interfaces too): only the tets decide
  // validity, and the differences between the listed triangles and the
  // boundary go to QualityReport::notes.
  bool triangles_must_be_boundary = true;
};
// quality_report with options; the two-argument form uses QualityOptions().
QualityReport quality_report(const TetMesh& mesh, const Surface* input, const QualityOptions& options);

// The report as aligned text (title, counts, statistics, histograms as bar
// rows "[0.70, 0.75)   1234  ####", surface distance, validity, times).
void print_quality_report(FILE* out, const QualityReport& report);

// The report as one JSON object (ending with a newline): "vertices",
// "tets", "boundary_triangles", "volume", "radius_ratio": {"min", "mean",
// "histogram"}, "slivers", "dihedral": {"min", "max", "histogram"},
// "inverted", "valid", "problems", then "notes": [...] when there are any,
// "surface_distance": {"mean_percent", "max_percent"} when computed and
// "time": {...} when any phase was added.
// Doubles are printed with 17 significant digits.
std::string quality_report_json(const QualityReport& report);

}  // namespace vtm
