// The stages of vtm::mesh that other commands share (`vtm inspect`,
// `vtm sizing`): the prepared domain and its sizing field.
#pragma once

#include <memory>

#include "../vtm.h"
#include "domain/aabb_tree.h"
#include "domain/features.h"
#include "domain/lfs.h"
#include "domain/materials.h"
#include "domain/repair.h"
#include "sizing/sizing_field.h"
#include "domain/surface_check.h"
#include "util/cancel.h"

namespace vtm {

// The input boundary, ready for meshing (§3.1-3.2).
struct Domain {
  Surface surface;       // validated and repaired (welded, oriented)
  SurfaceReport report;  // counts, volume, bounding box, repairs
  AabbTree tree;         // distances and inside tests
  Features features;     // creases and corners (options.feature_angle)
  LocalFeatureSize lfs;  // control mesh, poles, lfs
  // With options.repair, for an input check_surface refuses (issue 17): the
  // surface above is the boundary the repair kept (with its holes' fans),
  // the domain {w >= 1/2} of the input's winding number, which the tree
  // asks for its inside tests, and the report says what the repair saw
  // (report.components counted on its grid). Null / zero otherwise.
  std::shared_ptr<const WindingNumber> winding;
  RepairReport repair;
  // With several materials (issue 16): the surface above is the complex
  // (outer boundary first, then the interfaces), the tree holds all of it
  // and asks `outer` (the boundary alone) for its inside tests, and
  // `materials` labels the tets. Null otherwise.
  std::shared_ptr<const AabbTree> outer;
  std::shared_ptr<const MaterialComplex> materials;
};

// Validates and repairs the surface (with options.repair, a surface that
// fails the validation is meshed by its winding number: see Domain), finds
// its features and builds the lfs
// (unless with_lfs is false: then domain.lfs stays empty and info's lfs
// figures 0). Fills info's repairs, crease/corner counts and lfs figures.
// cancel, if given, is polled between the steps and in the lfs (may throw).
// Errors: Error(BadInput) naming the first offending element.
Domain prepare_domain(const Surface& input, const Options& options, MeshInfo& info,
                      bool with_lfs = true, const Canceller* cancel = nullptr);

// The same for several materials (vtm.h, "Several materials"): the complex
// of their surfaces (build_material_complex), its features and lfs.
Domain prepare_material_domain(const std::vector<Surface>& materials,
                               const std::vector<Surface>& voids, const Options& options,
                               MeshInfo& info, bool with_lfs = true,
                               const Canceller* cancel = nullptr);

// The scale at which sharp features are judged (FeatureOptions::scale):
// options.edge_length when set, else the edge length of a uniform mesh of
// options.vertices vertices filling the enclosed volume.
double feature_scale(const SurfaceReport& report, const Options& options);

// The vertex count at which feature_scale would be `scale` (its inverse),
// rounded up to a thousand; 0 when scale is 0.
size_t vertices_for_scale(const SurfaceReport& report, double scale);

// Inside flags of every node of grid g (1 inside the domain), by exact ray
// parity along the grid's x-lines (inside_line); by the winding number when
// the tree has one, then on `threads` threads (0: the hardware's).
std::vector<uint8_t> inside_flags(const GridSpec& g, const AabbTree& tree,
                                  const Canceller* cancel = nullptr, int threads = 1);

// The sizing field on a grid sized for `budget` vertices: fast marching
// from the lfs samples with options.gradation, or options.sizing sampled at
// the nodes; with gradation 0 the constant min lfs (1 if domain.lfs is
// empty). Fills info.grid.
SizingGrid build_sizing(const Domain& domain, const Options& options, size_t budget, MeshInfo& info,
                        const Canceller* cancel = nullptr);

}  // namespace vtm
