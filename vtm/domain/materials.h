// Several materials in one mesh (issue 16): the input surfaces as one
// complex of unique triangles, each with the materials on its two sides,
// and the label of any point.
//
// The rule (vtm.h, "Several materials"): a point belongs to the innermost
// surface containing it, the one of smallest enclosed volume; a void's
// inside, where it is innermost, is no material (label 0, as outside).
// Triangles of different surfaces with the same three vertex positions are
// one triangle of the complex (an interface). A triangle with the same
// label on both sides (a surface wholly inside a void, say) bounds nothing
// and is left out.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "../../vtm.h"
#include "aabb_tree.h"
#include "surface_check.h"

namespace vtm {

// The label of a point: the inside tests of every surface, the smallest
// first. Each surface's tree answers by exact ray parity (inside.h), so
// the label is defined (and exact) for every point.
class MaterialLabeler {
 public:
  // surfaces: the checked materials then the voids; labels: the label of
  // each (0 for a void); volumes: what each encloses.
  void build(const std::vector<Surface>& surfaces, const std::vector<int>& labels,
             const std::vector<double>& volumes);
  int label(const double p[3]) const;
  // Is p inside surface i (in the order given to build)?
  bool inside_surface(size_t i, const double p[3]) const;
  size_t num_surfaces() const { return trees_.size(); }

 private:
  std::vector<AabbTree> trees_;  // smallest volume first
  std::vector<int> labels_;
  std::vector<size_t> position_;  // surface i's tree: trees_[position_[i]]
};

struct MaterialComplex {
  // Unique triangles over the welded vertices of all surfaces: the outer
  // boundary first (triangles [0, boundary_triangles)), then the
  // interfaces. Each is oriented with its normal toward the smaller of its
  // two labels (outward on the boundary: outside is 0), so that every
  // manifold edge of the complex joins two consistently oriented triangles.
  Surface surface;
  size_t boundary_triangles = 0;
  // Per triangle: the larger label (behind it) and the smaller (in front).
  std::vector<int> behind, front;
  // Per triangle its ref: boundary_ref(behind) or interface_ref(front, behind).
  std::vector<int> refs;
  // The outer boundary alone (the first boundary_triangles triangles),
  // checked as a closed surface: volume, components, box.
  SurfaceReport report;
  std::vector<MaterialInfo> materials;  // per label, from 1
  MaterialLabeler labeler;
  std::vector<std::string> repairs;  // what check_surface repaired, per surface
};

// Builds the complex.
// Inputs:  materials  closed surfaces (labels 1, 2, ... in order)
//          voids      closed surfaces whose inside is removed
//          threads    for the crossing test (0: the hardware's)
// Output:  the complex (see MaterialComplex).
// Errors:  Error(BadInput): a surface check_surface refuses (named "material
//          i" or "void i"); two surfaces that cross, overlap without
//          coinciding or touch along faces triangulated differently, naming
//          both surfaces and a triangle of each (input indices); no
//          material left (every region void); more than kMaxMaterials.
MaterialComplex build_material_complex(const std::vector<Surface>& materials,
                                       const std::vector<Surface>& voids, int threads = 0);

}  // namespace vtm
