// CGAL Mesh_3 (5.5, the Debian libcgal-dev peer) as the benchmarks run it,
// shared by bench_mesh and the sweep: the OFF read into a Polyhedron, a
// Polyhedral_mesh_domain_with_features_3 (detect_features at a given angle,
// or none), make_mesh_3 with no_perturb(), no_exude() and the criteria
//   facet_angle 25, cell_radius_edge_ratio 3,
//   cell_size = facet_size = s, edge_size = g_cgal.edge * s,
//   facet_distance = g_cgal.distance * s,
// then odt_optimize_mesh_3 (100 iterations), perturb_mesh_3 and
// exude_mesh_3 with their defaults; s found by tune_cgal's secant search on
// the refinement alone. The details and the reasons: bench_mesh.cpp's
// header comment. CGAL is a benchmark peer only, never an engine dependency.
//
// Include this header first: it turns CGAL's assertions off (NDEBUG) before
// any CGAL header is read. Header only (inline), in namespace bench.
#pragma once

// CGAL as its users build it for speed: without its assertions.
#ifndef NDEBUG
#define NDEBUG
#endif

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_polyhedron_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Polyhedral_mesh_domain_with_features_3.h>
#include <CGAL/exude_mesh_3.h>
#include <CGAL/make_mesh_3.h>
#include <CGAL/odt_optimize_mesh_3.h>
#include <CGAL/perturb_mesh_3.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "bench/bench_util.h"
#include "vtm.h"
#include "vtm/mesher.h"
#include "vtm/report/quality.h"

namespace bench {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Polyhedron = CGAL::Mesh_polyhedron_3<K>::type;
using CgalDomain = CGAL::Polyhedral_mesh_domain_with_features_3<K>;
using Tr = CGAL::Mesh_triangulation_3<CgalDomain, CGAL::Default, CGAL::Sequential_tag>::type;
using C3t3 =
    CGAL::Mesh_complex_3_in_triangulation_3<Tr, CgalDomain::Corner_index, CgalDomain::Curve_index>;
using Criteria = CGAL::Mesh_criteria_3<Tr>;

constexpr int kOdtIterations = 100;
constexpr double kTuneTolerance = 0.015;  // |n - N| / N accepted by the search
constexpr int kTunePasses = 8;

// CGAL's criteria as multiples of the uniform size s (bench_mesh's --cgal-*).
struct CgalParams {
  double edge = 1.0;      // edge_size = edge * s
  double distance = 0.1;  // facet_distance = distance * s
  bool manifold = false;  // make_mesh_3(..., manifold())
};
inline CgalParams g_cgal;

// --cgal-graded: on a graded model CGAL gets vtm's own sizing field (the
// grid vtm::build_sizing makes for the same budget and K), scaled so that
// its mean of mu^-3 over the inside nodes is 1: CGAL's sizes are then
// s * mu(x) / mu_ref, and the size search tunes s as in the uniform case.
// The field is built in each CGAL child before its clock starts (an input,
// as a user's sizing function would be).
inline bool g_cgal_graded = false;
inline double g_grade_k = 0;  // the model's gradation (0: uniform, no field)
inline size_t g_grade_n = 0;  // its budget
inline const vtm::SizingGrid* g_field = nullptr;
inline double g_field_ref = 1;

inline void load_field(const std::string& path) {
  if (!g_cgal_graded || !(g_grade_k > 0) || g_field) return;
  vtm::Options o;
  o.vertices = g_grade_n;
  o.gradation = g_grade_k;
  vtm::MeshInfo info;
  const vtm::Domain d = vtm::prepare_domain(vtm::read_surface(path), o, info);
  static const vtm::SizingGrid grid = vtm::build_sizing(d, o, g_grade_n, info);
  double sum = 0, count = 0;
  for (size_t i = 0; i < grid.mu.size(); ++i)
    if (grid.inside[i]) {
      sum += 1.0 / (double(grid.mu[i]) * grid.mu[i] * grid.mu[i]);
      count += 1;
    }
  if (!(sum > 0)) throw std::runtime_error(path + ": empty sizing grid");
  g_field_ref = std::cbrt(count / sum);
  g_field = &grid;
}

// CGAL's sizing-field concept (MeshDomainField_3): factor * mu(p) / mu_ref.
struct GradedSize {
  double factor;
  template <class Point, class Index>
  double operator()(const Point& p, int, const Index&) const {
    const double q[3] = {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())};
    return factor * g_field->eval(q) / g_field_ref;
  }
};

struct PtrHash {
  size_t operator()(const void* p) const { return std::hash<const void*>()(p); }
};

// The cells in the complex as a vtm::TetMesh: vertices renumbered in order
// of first use, tets positively oriented; with labels, each cell's
// subdomain index there too (in the order of the tets). Any C3t3 (the
// single domain's, the polyhedral complex's of cgal_materials.h).
template <class C3>
vtm::TetMesh to_tetmesh(const C3& c3t3, std::vector<int>* labels = nullptr) {
  vtm::TetMesh out;
  std::unordered_map<const void*, uint32_t, PtrHash> id;
  const auto& tr = c3t3.triangulation();
  auto point = tr.geom_traits().construct_point_3_object();
  for (auto c = c3t3.cells_in_complex_begin(); c != c3t3.cells_in_complex_end(); ++c) {
    if (labels) labels->push_back(int(c3t3.subdomain_index(c)));
    uint32_t t[4];
    for (int i = 0; i < 4; ++i) {
      const auto v = c->vertex(i);
      auto it = id.find(&*v);
      if (it == id.end()) {
        it = id.emplace(&*v, uint32_t(out.points.size() / 3)).first;
        const K::Point_3 p = point(v->point());
        out.points.push_back(p.x());
        out.points.push_back(p.y());
        out.points.push_back(p.z());
      }
      t[i] = it->second;
    }
    const double* P = out.points.data();
    if (vtm::tet_volume(P + 3 * t[0], P + 3 * t[1], P + 3 * t[2], P + 3 * t[3]) < 0)
      std::swap(t[0], t[1]);
    out.tets.insert(out.tets.end(), t, t + 4);
  }
  return out;
}

template <class C3>
size_t complex_vertex_count(const C3& c3t3) {
  std::unordered_map<const void*, char, PtrHash> seen;
  for (auto c = c3t3.cells_in_complex_begin(); c != c3t3.cells_in_complex_end(); ++c)
    for (int i = 0; i < 4; ++i) seen.emplace(&*c->vertex(i), 0);
  return seen.size();
}

inline Polyhedron read_polyhedron(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  Polyhedron poly;
  in >> poly;
  if (in.fail() || poly.empty()) throw std::runtime_error(path + ": CGAL cannot read it as OFF");
  if (!CGAL::is_triangle_mesh(poly)) throw std::runtime_error(path + ": not a triangle mesh");
  return poly;
}

// Any Mesh_criteria_3 (Cr: the single domain's by default).
template <class Cr = Criteria>
Cr criteria(double s) {
  namespace P = CGAL::parameters;
  if (g_field)
    return Cr(P::edge_size = GradedSize{g_cgal.edge * s}, P::facet_angle = 25,
              P::facet_size = GradedSize{s}, P::facet_distance = GradedSize{g_cgal.distance * s},
              P::cell_radius_edge_ratio = 3, P::cell_size = GradedSize{s});
  return Cr(P::edge_size = g_cgal.edge * s, P::facet_angle = 25, P::facet_size = s,
            P::facet_distance = g_cgal.distance * s, P::cell_radius_edge_ratio = 3,
            P::cell_size = s);
}

// The refinement, without the optimisers (C3 and D: any complex and its
// domain, the single domain's by default).
template <class C3 = C3t3, class D = CgalDomain>
C3 refine(const D& domain, double s) {
  namespace P = CGAL::parameters;
  using Cr = CGAL::Mesh_criteria_3<typename C3::Triangulation>;
  if (g_cgal.manifold)
    return CGAL::make_mesh_3<C3>(domain, criteria<Cr>(s), P::no_perturb(), P::no_exude(),
                                 P::manifold());
  return CGAL::make_mesh_3<C3>(domain, criteria<Cr>(s), P::no_perturb(), P::no_exude());
}

inline const char* code_name(CGAL::Mesh_optimization_return_code c) {
  switch (c) {
    case CGAL::BOUND_REACHED:
      return "bound";
    case CGAL::TIME_LIMIT_REACHED:
      return "time limit";
    case CGAL::CANT_IMPROVE_ANYMORE:
      return "can't improve";
    case CGAL::CONVERGENCE_REACHED:
      return "converged";
    case CGAL::MAX_ITERATION_NUMBER_REACHED:
      return "max iterations";
    case CGAL::ALL_VERTICES_FROZEN:
      return "all frozen";
    default:
      return "error";
  }
}

// The refinement alone at size s: the vertex count of the complex.
// feature_angle: detect_features' angle in degrees; 0 detects none.
inline void cgal_count(const std::string& path, double feature_angle, double s, Run& r) {
  load_field(path);
  Polyhedron poly = read_polyhedron(path);
  CgalDomain domain(poly);
  if (feature_angle > 0) domain.detect_features(feature_angle);
  const Clock::time_point t0 = Clock::now();
  C3t3 c3t3 = refine(domain, s);
  r.total = since(t0);
  r.size = s;
  r.vertices = double(complex_vertex_count(c3t3));
}

// The optimisers after the refinement, each a phase of r, their return
// codes in r.codes: odt (kOdtIterations), perturb, exude. Any complex and
// its domain.
template <class C3, class D>
void optimise(C3& c3t3, const D& domain, Run& r) {
  namespace P = CGAL::parameters;
  Clock::time_point t = Clock::now();
  const auto odt =
      CGAL::odt_optimize_mesh_3(c3t3, domain, P::max_iteration_number = kOdtIterations);
  r.add_phase("odt", since(t));
  t = Clock::now();
  const auto perturb = CGAL::perturb_mesh_3(c3t3, domain);
  r.add_phase("perturb", since(t));
  t = Clock::now();
  const auto exude = CGAL::exude_mesh_3(c3t3);
  r.add_phase("exude", since(t));
  std::snprintf(r.codes, sizeof r.codes, "odt: %s, perturb: %s, exude: %s", code_name(odt),
                code_name(perturb), code_name(exude));
}

// The full run at size s, timed from reading the file to the end of exude;
// the quality report (against the file's surface) after the clock stops.
inline void run_cgal(const std::string& path, double feature_angle, double s, Run& r) {
  r.size = s;
  load_field(path);
  const Marker m = start();
  Clock::time_point t = Clock::now();
  Polyhedron poly = read_polyhedron(path);
  r.add_phase("read", since(t));
  t = Clock::now();
  CgalDomain domain(poly);
  if (feature_angle > 0) domain.detect_features(feature_angle);
  r.add_phase(feature_angle > 0 ? "domain+features" : "domain", since(t));
  t = Clock::now();
  C3t3 c3t3 = refine(domain, s);
  r.add_phase("make_mesh_3", since(t));
  optimise(c3t3, domain, r);
  stop(m, r);
  const vtm::TetMesh mesh = to_tetmesh(c3t3);
  const vtm::Surface surface = vtm::read_surface(path);
  fill_quality(mesh, surface, r);
}

struct Tuned {
  bool ok = false;
  std::string error;
  double size = 0;
  std::vector<std::pair<double, double>> passes;  // (s, vertices), in order
  double seconds = 0;
};

// Secant search on log n = a - p log s for n = N, each pass a child that
// runs count(s, r): the refinement alone at size s, its vertex count in
// r.vertices. volume: the domain's, for the first guess. timeout_s > 0
// bounds the whole search: a pass still running then is killed and the
// search fails with "timeout".
inline Tuned tune_size(const std::function<void(double, Run&)>& count, size_t n, double volume,
                       double timeout_s = 0) {
  Tuned out;
  const Clock::time_point t0 = Clock::now();
  // First guess: a face-centred cubic packing of edge L has sqrt(2)/L^3
  // vertices per volume; CGAL's sizes bound circumradii, and its meshes
  // came out (torus, 1000 vertices) at s of about 0.86 L.
  double s = 0.86 * std::cbrt(std::sqrt(2.0) * volume / double(n));
  double best_err = 1e300;
  for (int pass = 0; pass < kTunePasses; ++pass) {
    double left = 0;
    if (timeout_s > 0) {
      left = timeout_s - since(t0);
      if (!(left > 0)) {
        out.error = "timeout (size search)";
        return out;
      }
    }
    Run r = in_child([&](Run& c) { count(s, c); }, left);
    if (!r.ok) {
      out.error = r.error;
      return out;
    }
    out.passes.emplace_back(s, r.vertices);
    const double err = std::fabs(r.vertices - double(n)) / double(n);
    if (err < best_err) {
      best_err = err;
      out.size = s;
    }
    if (err <= kTuneTolerance) break;
    double p = 3;
    const size_t k = out.passes.size();
    if (k >= 2) {
      const auto& a = out.passes[k - 2];
      const auto& b = out.passes[k - 1];
      if (a.first != b.first && a.second > 0 && b.second > 0) {
        const double est = -std::log(b.second / a.second) / std::log(b.first / a.first);
        if (std::isfinite(est)) p = std::min(4.0, std::max(1.5, est));
      }
    }
    s *= std::pow(std::max(r.vertices, 1.0) / double(n), 1.0 / p);
  }
  out.ok = true;
  out.seconds = since(t0);
  return out;
}

// The search for one surface file (cgal_count's passes).
inline Tuned tune_cgal(const std::string& path, double feature_angle, size_t n, double volume,
                       double timeout_s = 0) {
  return tune_size([&](double s, Run& r) { cgal_count(path, feature_angle, s, r); }, n, volume,
                   timeout_s);
}

}  // namespace bench
