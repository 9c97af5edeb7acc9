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

#include "../../vtm.h"
#include "../util/cancel.h"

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

// The boundary and the interfaces of the regions (materials, by
// mesh.tet_refs; see "Several materials in one mesh" in vtm.h): the facets
// of exactly one tet, oriented counterclockwise seen from outside it, with
// ref boundary_ref(its label), and the facets shared by two tets of
// different labels a and b, oriented as a face of the tet of the larger
// label (counterclockwise seen from outside that tet: the normal points
// toward the smaller label), with ref interface_ref(a, b); 3 indices each,
// in the order of their tets (as boundary_triangles). refs, if given,
// receives one ref per triangle. With tet_refs empty (label 0) or all
// equal, the triangles are boundary_triangles(mesh). Facets in more than
// two tets are left out. Requires valid vertex indices (see check_mesh).
std::vector<uint32_t> region_triangles(const TetMesh& mesh, std::vector<int>* refs = nullptr);

// For each triangle of mesh.triangles, the tet it is a facet of: the one it
// is oriented outward of when there is one, else any; kNoTet for a triangle
// that is no tet's facet. Requires valid vertex indices (see check_mesh).
constexpr uint32_t kNoTet = 0xffffffffu;
std::vector<uint32_t> triangle_tets(const TetMesh& mesh);

// check_mesh (the validity of a mesh) is declared in vtm.h.

// The connected pieces of a mesh: tets are connected when they share a
// facet. Requires valid vertex indices (see check_mesh). Linear time;
// cancel, if given, is polled every few thousand tets.
size_t connected_pieces(const TetMesh& mesh, const Canceller* cancel = nullptr);

// QualityReport, QualityOptions and quality_report are declared in vtm.h.

// The report as aligned text (title, counts, statistics, histograms as bar
// rows "[0.70, 0.75)   1234  ####", a table of the materials when there
// are two or more, surface distance, validity, times).
void print_quality_report(FILE* out, const QualityReport& report);

// The report as one JSON object (ending with a newline): "vertices",
// "tets", "boundary_triangles", "volume", "radius_ratio": {"min", "mean",
// "histogram"}, "slivers", "dihedral": {"min", "max", "histogram"},
// "inverted", "valid", "problems", then "notes": [...] when there are any,
// "materials": [{"label", "tets", "volume", "radius_ratio": {"min",
// "mean"}, "dihedral_min", "slivers"}, ...] when there are two or more,
// "surface_distance": {"mean_percent", "max_percent"} when computed and
// "time": {...} when any phase was added.
// Doubles are printed with 17 significant digits.
std::string quality_report_json(const QualityReport& report);

}  // namespace vtm
