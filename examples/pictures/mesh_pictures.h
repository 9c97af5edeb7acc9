// Pictures of a tet mesh as SVG, for judging it at a glance as the paper's
// figures do: the radius-ratio and dihedral-angle histograms of a quality
// report (optionally two reports overlaid, as in the paper's Fig. 15), and
// a cutaway view of the tets on one side of a plane, faces coloured by the
// radius ratio of their tet.
//
// Both files are deterministic (the same input gives the same bytes) and
// written atomically (temporary file + rename).
#pragma once

#include <cstddef>
#include <limits>
#include <string>

#include "../../vtm.h"
#include "../../vtm/report/quality.h"

namespace vtm {

// Writes the histograms of a quality report as one SVG picture: a panel of
// the radius ratio (QualityReport::kRadiusRatioBins bins over [0, 1]) and a
// panel of the dihedral angles (kDihedralBins bins over [0, 180] degrees),
// each with axes, ticks and labels, one bar per bin with its count above it,
// and vertical marker lines with labels: the min and the mean radius ratio,
// the min and the max dihedral angle. The title names the report
// (QualityReport::name) and gives its counts.
//
// Inputs:
//   path  the output file (.svg)
//   a     the report to draw
//   b     optional second report, overlaid: each bin then has two bars side
//         by side (a in blue, b in orange), a legend names both reports, the
//         vertical axis is the percentage of each report's total (tets for
//         the radius ratio, angles for the dihedral angles) so meshes of
//         different sizes compare, and b's markers are drawn dashed.
// Output: the file. The bars of a are the rects of the groups with ids
//         "rr-a" (radius ratio) and "dh-a" (dihedral angles), those of b
//         "rr-b" and "dh-b": always one rect per bin, empty bins with
//         height 0.
// Errors: Error(CannotCreate) when the file cannot be written.
void write_histogram_svg(const std::string& path, const QualityReport& a,
                         const QualityReport* b = nullptr);

// The SVG text of write_histogram_svg, without writing it.
std::string histogram_svg(const QualityReport& a, const QualityReport* b = nullptr);

// Options of write_cutaway_svg.
struct CutawayOptions {
  // The cutting plane {x : normal . x = offset}; the tets whose centroid
  // lies strictly on its negative side (normal . c < offset) are kept. The
  // normal need not be unit length. A NaN offset puts the plane through the
  // centre of the bounding box of the mesh's vertices.
  double normal[3] = {1, 0, 0};
  double offset = std::numeric_limits<double>::quiet_NaN();
  // The direction the viewer looks along (from the eye into the scene),
  // any length; the default looks down obliquely onto the cut face of the
  // default plane. The picture's up is the projection of +z (of +y when
  // the view is along z).
  double view[3] = {-1, -0.6, -0.8};
  // The canvas in pixels (a legend strip on the right included).
  int width = 800, height = 600;
};

// Writes a cutaway view of a tet mesh as SVG: the tets kept by the plane of
// `options`, seen in orthographic projection along options.view. Drawn are
// the faces of the kept set that can be seen: its boundary facets (in
// exactly one kept tet) whose outward normal points towards the viewer
// (back faces culled; a face seen exactly edge-on is culled too), painted
// back to front (painter's algorithm: by decreasing depth of the face's
// centroid, ties broken by the sorted vertex indices of the face). Each face
// is a polygon of the group with id "faces", filled by colour_map of the
// radius ratio of its tet (0 dark purple .. 1 yellow) with a little Lambert
// shading, its edges stroked thin and dark; a colour-scale legend of the
// radius ratio and a caption (the plane, the counts) complete the picture.
// The outward side of a face is found from the opposite vertex of its tet,
// so inverted tets are drawn too. Coordinates have 2 decimals and faces
// carry no ids, so 10^5 tets give well under a few MB.
//
// Inputs:
//   path     the output file (.svg)
//   m        the mesh (only points and tets are used)
//   options  see CutawayOptions
// Output: the file; with no tet kept, a picture saying so.
// Errors: Error(Usage) for a normal or view that is zero or not finite, a
//         non-finite offset other than NaN, or a canvas smaller than
//         200 x 150 or larger than 20000 x 20000; Error(BadInput) for a tet
//         with a vertex index out of range or a non-finite coordinate used
//         by a tet; Error(CannotCreate) when the file cannot be written.
void write_cutaway_svg(const std::string& path, const TetMesh& m,
                       const CutawayOptions& options = CutawayOptions());

// The SVG text of write_cutaway_svg, without writing it; if faces is given,
// the number of faces drawn.
std::string cutaway_svg(const TetMesh& m, const CutawayOptions& options = CutawayOptions(),
                        size_t* faces = nullptr);

}  // namespace vtm
