// Several materials (issue 16) as bench_mesh --materials measures them:
// CGAL Mesh_3 on the input complex, and the per-material figures of a
// labelled tet mesh, computed by the same vtm code for both meshers.
//
// CGAL's domain is a Polyhedral_complex_mesh_domain_3 made from
// vtm::build_material_complex's output (the unique triangles of all the
// surfaces, each with the labels on its two sides): the triangles grouped
// by their pair of labels, one patch (a Polyhedron) per pair, its two
// incident subdomain indices the labels (0 outside). CGAL's Is_in_domain
// gives a point behind a patch triangle (the negative side of its plane)
// the first index of the pair and a point in front the second; the
// complex's triangles face the smaller label, so the pair is (behind,
// front). A cell's subdomain index is then its material's label. Features:
// detect_features(angle), which also protects the patches' borders (the
// curves where three or more patches meet), or detect_borders() alone for
// angle 0. The criteria, the refinement (make_mesh_3 without perturb and
// exude), the optimisers (odt, perturb, exude) and the size search are
// cgal_peer.h's.
//
// Include after cgal_peer.h (which turns CGAL's assertions off first).
// Header only (inline), in namespace bench.
#pragma once

#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polyhedral_complex_mesh_domain_3.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bench/bench_util.h"
#include "bench/cgal_peer.h"
#include "vtm.h"
#include "vtm/domain/materials.h"
#include "vtm/report/quality.h"

namespace bench {

using ComplexDomain = CGAL::Polyhedral_complex_mesh_domain_3<K>;
using ComplexTr =
    CGAL::Mesh_triangulation_3<ComplexDomain, CGAL::Default, CGAL::Sequential_tag>::type;
using ComplexC3t3 = CGAL::Mesh_complex_3_in_triangulation_3<ComplexTr, ComplexDomain::Corner_index,
                                                            ComplexDomain::Curve_index>;

// ---- the per-material figures ----------------------------------------------

constexpr int kMaxBenchMaterials = 8;

struct MaterialFigures {
  double vertices = 0, tets = 0, volume = 0;
  double rr_min = 0, rr_mean = 0, dih_min = 0, slivers = 0;
  double problems = 0;  // check_mesh of the material's sub-mesh
};

// A run on several materials: Run's figures are the whole mesh's, mat[l -
// 1] those of label l. Plain data, sent back from the child as Run is.
struct MaterialRun : Run {
  int materials = 0;
  MaterialFigures mat[kMaxBenchMaterials];
  double unlabelled = 0;  // tets whose label is not in [1, materials]
  char first_material_problem[256] = "";
};

// The tets of one label as a mesh of their own, vertices renumbered.
inline vtm::TetMesh sub_mesh(const vtm::TetMesh& mesh, const std::vector<int>& labels, int label) {
  vtm::TetMesh out;
  std::vector<uint32_t> id(mesh.num_vertices(), UINT32_MAX);
  for (size_t t = 0; t < mesh.num_tets(); ++t) {
    if (labels[t] != label) continue;
    for (int k = 0; k < 4; ++k) {
      const uint32_t v = mesh.tets[4 * t + k];
      if (id[v] == UINT32_MAX) {
        id[v] = uint32_t(out.points.size() / 3);
        out.points.insert(out.points.end(), &mesh.points[3 * v], &mesh.points[3 * v] + 3);
      }
      out.tets.push_back(id[v]);
    }
  }
  return out;
}

// The figures of a mesh whose tet t is of material mesh.tet_refs[t] (1 ..
// materials; all 1 when empty): the whole mesh's by fill_quality on the mesh
// as given (its validity is check_mesh's: with several materials every
// material's own boundary a closed 2-manifold, and mesh.triangles, when
// given, the boundary and the interfaces with their refs; the distance from
// its boundary to `boundary`, the outer boundary of the input), then per
// material its tets' shapes (tet_shape) and the validity of its sub-mesh
// alone (check_mesh).
inline void fill_materials(const vtm::TetMesh& mesh, int materials, const vtm::Surface& boundary,
                           MaterialRun& r) {
  if (materials > kMaxBenchMaterials) throw std::runtime_error("too many materials for the bench");
  std::vector<int> labels = mesh.tet_refs;
  if (labels.empty()) labels.assign(mesh.num_tets(), 1);
  if (labels.size() != mesh.num_tets()) throw std::runtime_error("one label per tet expected");
  fill_quality(mesh, boundary, r);
  r.materials = materials;
  for (int l = 0; l < materials; ++l) {
    r.mat[l] = MaterialFigures();
    r.mat[l].rr_min = r.mat[l].dih_min = 1e300;
  }
  const double* P = mesh.points.data();
  for (size_t t = 0; t < mesh.num_tets(); ++t) {
    const int l = labels[t];
    if (l < 1 || l > materials) {
      r.unlabelled += 1;
      continue;
    }
    const uint32_t* v = &mesh.tets[4 * t];
    const vtm::TetShape s = vtm::tet_shape(P + 3 * v[0], P + 3 * v[1], P + 3 * v[2], P + 3 * v[3]);
    MaterialFigures& m = r.mat[l - 1];
    m.tets += 1;
    m.volume += s.volume;
    m.rr_min = std::min(m.rr_min, s.radius_ratio);
    m.rr_mean += s.radius_ratio;
    m.dih_min = std::min(m.dih_min, s.min_dihedral);
    if (s.radius_ratio < vtm::QualityReport::kSliverRadiusRatio) m.slivers += 1;
  }
  for (int l = 0; l < materials; ++l) {
    MaterialFigures& m = r.mat[l];
    if (m.tets > 0) {
      m.rr_mean /= m.tets;
    } else {
      m.rr_min = m.dih_min = 0;
    }
    const vtm::TetMesh sub = sub_mesh(mesh, labels, l + 1);
    m.vertices = double(sub.num_vertices());
    const std::vector<std::string> problems = vtm::check_mesh(sub);
    m.problems = double(problems.size());
    if (!problems.empty() && !r.first_material_problem[0])
      std::snprintf(r.first_material_problem, sizeof r.first_material_problem, "material %d: %s",
                    l + 1, problems[0].c_str());
  }
}

// ---- the input complex -------------------------------------------------------

// The outer boundary of the complex (its first boundary_triangles
// triangles), for the surface distance.
inline vtm::Surface complex_boundary(const vtm::MaterialComplex& mc) {
  vtm::Surface s;
  s.points = mc.surface.points;
  s.triangles.assign(mc.surface.triangles.begin(),
                     mc.surface.triangles.begin() + 3 * mc.boundary_triangles);
  return s;
}

// The volume of each material's region (label l at [l - 1]), by the
// divergence theorem over the complex: a triangle's signed volume counts
// for the label behind it and against the one in front.
inline std::vector<double> region_volumes(const vtm::MaterialComplex& mc) {
  std::vector<double> out(mc.materials.size(), 0.0);
  const vtm::Surface& s = mc.surface;
  for (size_t t = 0; t < s.num_triangles(); ++t) {
    const double* a = &s.points[3 * s.triangles[3 * t]];
    const double* b = &s.points[3 * s.triangles[3 * t + 1]];
    const double* c = &s.points[3 * s.triangles[3 * t + 2]];
    const double v = (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                      a[2] * (b[0] * c[1] - b[1] * c[0])) /
                     6.0;
    const int behind = mc.behind[t], front = mc.front[t];
    if (behind >= 1 && size_t(behind) <= out.size()) out[behind - 1] += v;
    if (front >= 1 && size_t(front) <= out.size()) out[front - 1] -= v;
  }
  return out;
}

// CGAL's patches: one Polyhedron per pair of labels, with its incident
// subdomains (behind, front).
struct Patches {
  std::vector<Polyhedron> polyhedra;
  std::vector<std::pair<int, int>> sides;
};

inline Patches make_patches(const vtm::MaterialComplex& mc) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  std::map<std::pair<int, int>, std::vector<size_t>> groups;  // (front, behind) -> triangles
  for (size_t t = 0; t < mc.surface.num_triangles(); ++t)
    groups[{mc.front[t], mc.behind[t]}].push_back(t);
  Patches out;
  for (const auto& g : groups) {
    std::vector<K::Point_3> points;
    std::vector<std::array<size_t, 3>> faces;
    std::map<uint32_t, size_t> id;
    for (size_t t : g.second) {
      std::array<size_t, 3> f;
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = mc.surface.triangles[3 * t + k];
        auto it = id.find(v);
        if (it == id.end()) {
          it = id.emplace(v, points.size()).first;
          const double* p = &mc.surface.points[3 * v];
          points.emplace_back(p[0], p[1], p[2]);
        }
        f[k] = it->second;
      }
      faces.push_back(f);
    }
    if (!PMP::is_polygon_soup_a_polygon_mesh(faces))
      throw std::runtime_error("the patch between labels " + std::to_string(g.first.first) +
                               " and " + std::to_string(g.first.second) +
                               " is not a manifold surface: CGAL cannot take it as a Polyhedron");
    out.polyhedra.emplace_back();
    PMP::polygon_soup_to_polygon_mesh(points, faces, out.polyhedra.back());
    out.sides.emplace_back(g.first.second, g.first.first);
  }
  return out;
}

// The domain of the patches; features as in the header comment.
inline void add_features(ComplexDomain& domain, double feature_angle) {
  if (feature_angle > 0)
    domain.detect_features(feature_angle);
  else
    domain.detect_borders();
}

// The refinement alone at size s: the vertex count of the complex.
inline void cgal_materials_count(const vtm::MaterialComplex& mc, double feature_angle, double s,
                                 Run& r) {
  const Patches p = make_patches(mc);
  ComplexDomain domain(p.polyhedra.begin(), p.polyhedra.end(), p.sides.begin(), p.sides.end());
  add_features(domain, feature_angle);
  const Clock::time_point t0 = Clock::now();
  const ComplexC3t3 c3t3 = refine<ComplexC3t3>(domain, s);
  r.total = since(t0);
  r.size = s;
  r.vertices = double(complex_vertex_count(c3t3));
}

// The full run at size s, timed from making the patches (the complex is
// the input) to the end of exude; the figures after the clock stops.
inline void run_cgal_materials(const vtm::MaterialComplex& mc, double feature_angle, double s,
                               MaterialRun& r) {
  r.size = s;
  const Marker m = start();
  Clock::time_point t = Clock::now();
  const Patches p = make_patches(mc);
  r.add_phase("patches", since(t));
  t = Clock::now();
  ComplexDomain domain(p.polyhedra.begin(), p.polyhedra.end(), p.sides.begin(), p.sides.end());
  add_features(domain, feature_angle);
  r.add_phase(feature_angle > 0 ? "domain+features" : "domain+borders", since(t));
  t = Clock::now();
  ComplexC3t3 c3t3 = refine<ComplexC3t3>(domain, s);
  r.add_phase("make_mesh_3", since(t));
  optimise(c3t3, domain, r);
  stop(m, r);
  std::vector<int> labels;
  vtm::TetMesh mesh = to_tetmesh(c3t3, &labels);
  mesh.tet_refs = std::move(labels);
  fill_materials(mesh, int(mc.materials.size()), complex_boundary(mc), r);
}

// The size search on the complex.
inline Tuned tune_cgal_materials(const vtm::MaterialComplex& mc, double feature_angle, size_t n,
                                 double volume) {
  return tune_size([&](double s, Run& r) { cgal_materials_count(mc, feature_angle, s, r); }, n,
                   volume);
}

}  // namespace bench
