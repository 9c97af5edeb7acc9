// Compiled as part of vtm.cpp. The quality floor: peeling and worst-tet
// smoothing of the bad tets left after the improvement (worst_tets.h).
#include "worst_tets.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "../delaunay/predicates.h"
#include "quality.h"
#include "vec3.h"

namespace vtm {

namespace worst_tets_detail {

using Face = std::array<uint32_t, 3>;  // sorted vertex indices

Face face_key(uint32_t a, uint32_t b, uint32_t c) {
  Face f{a, b, c};
  std::sort(f.begin(), f.end());
  return f;
}

struct FaceHash {
  size_t operator()(const Face& f) const {
    uint64_t h = f[0];
    h = h * 0x9E3779B97F4A7C15ull ^ f[1];
    h = h * 0x9E3779B97F4A7C15ull ^ f[2];
    return size_t(h ^ (h >> 29));
  }
};

uint64_t edge_key(uint32_t a, uint32_t b) {
  return a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a);
}

// The face of tet t opposite its corner k.
Face opposite(const uint32_t* t, int k) {
  return face_key(t[(k + 1) % 4], t[(k + 2) % 4], t[(k + 3) % 4]);
}

// Step sizes of the worst-tet smoothing, in units of the vertex's mean
// edge length, and the finite-difference step.
constexpr double kFirstStep = 0.2;
constexpr double kLastStep = 1e-3;
constexpr double kGradientStep = 1e-5;

class WorstTetRepair {
 public:
  WorstTetRepair(TetMesh& mesh, std::vector<VertexFreedom>& freedom, const AabbTree* tree,
                 const WorstTetOptions& options)
      : mesh_(mesh), freedom_(freedom), tree_(tree), options_(options), nv_(mesh.num_vertices()) {}

  WorstTetStats run() {
    WorstTetStats stats;
    const size_t nt = mesh_.num_tets();
    dead_.assign(nt, 0);
    for (size_t t = 0; t < nt; ++t) stats.bad_before += bad(&mesh_.tets[4 * t]);
    stats.bad_after = stats.bad_before;
    if (stats.bad_before == 0) return stats;
    count_faces();
    for (int pass = 0; pass < options_.passes; ++pass) {
      const size_t peeled = peel_pass();
      // From the second pass on, the crease and corner vertices of the bad
      // tets left give up their feature: they may slide on the surface.
      const size_t released = pass > 0 ? release_fixed() : 0;
      stats.released += released;
      const size_t moves = smoothing_pass();
      stats.peeled += peeled;
      stats.moves += moves;
      if (peeled == 0 && moves == 0 && released == 0) break;
    }
    if (stats.peeled > 0) stats.dropped_vertices = finish();
    stats.bad_after = 0;
    for (size_t t = 0; t < mesh_.num_tets(); ++t) stats.bad_after += bad(&mesh_.tets[4 * t]);
    return stats;
  }

 private:
  const double* point(uint32_t v) const { return &mesh_.points[3 * size_t(v)]; }

  double radius_ratio(const uint32_t* t) const {
    return tet_radius_ratio(point(t[0]), point(t[1]), point(t[2]), point(t[3]));
  }

  // How bad a tet is, as one number to raise: its radius ratio, or its
  // smallest dihedral angle scaled so that the two floors coincide.
  double badness(const uint32_t* t) const {
    const TetShape s = tet_shape(point(t[0]), point(t[1]), point(t[2]), point(t[3]));
    return std::min(s.radius_ratio,
                    s.min_dihedral * options_.min_radius_ratio / options_.min_dihedral_degrees);
  }

  bool bad(const uint32_t* t) const { return badness(t) < options_.min_radius_ratio; }

  bool positive(const uint32_t* t) const {
    return vtm_delaunay::orient3d(point(t[0]), point(t[1]), point(t[2]), point(t[3])) > 0;
  }

  // ---- peeling -------------------------------------------------------------

  void count_faces() {
    faces_.clear();
    boundary_edges_.clear();
    vertex_tets_.assign(nv_, 0);
    for (size_t t = 0; t < dead_.size(); ++t) {
      if (dead_[t]) continue;
      const uint32_t* q = &mesh_.tets[4 * t];
      for (int k = 0; k < 4; ++k) {
        ++faces_[opposite(q, k)];
        ++vertex_tets_[q[k]];
      }
    }
    for (const auto& [f, count] : faces_)
      if (count == 1) mark_boundary(f, +1);
  }

  void mark_boundary(const Face& f, int delta) {
    for (int k = 0; k < 3; ++k) boundary_edges_[edge_key(f[k], f[(k + 1) % 3])] += delta;
  }

  int boundary_edge_count(uint32_t a, uint32_t b) const {
    const auto it = boundary_edges_.find(edge_key(a, b));
    return it == boundary_edges_.end() ? 0 : it->second;
  }

  bool is_boundary(const Face& f) const {
    const auto it = faces_.find(f);
    return it != faces_.end() && it->second == 1;
  }

  void remove_tet(size_t t) {
    dead_[t] = 1;
    const uint32_t* q = &mesh_.tets[4 * t];
    for (int k = 0; k < 4; ++k) {
      --vertex_tets_[q[k]];
      const Face f = opposite(q, k);
      auto it = faces_.find(f);
      if (it->second == 1) {
        mark_boundary(f, -1);
        faces_.erase(it);
      } else {
        it->second = 1;
        mark_boundary(f, +1);
      }
    }
  }

  // One sweep over the bad tets in index order; true for those removed.
  size_t peel_pass() {
    size_t peeled = 0;
    for (size_t t = 0; t < dead_.size(); ++t) {
      if (dead_[t]) continue;
      const uint32_t* q = &mesh_.tets[4 * t];
      if (!bad(q)) continue;
      int on_boundary[4], nb = 0;
      for (int k = 0; k < 4; ++k) nb += on_boundary[k] = is_boundary(opposite(q, k));
      bool remove = false;
      if (nb == 3) {
        // The three boundary faces meet at the corner opposite the fourth
        // face; that corner must have no other tet.
        int apex = 0;
        while (on_boundary[apex]) ++apex;
        remove = vertex_tets_[q[apex]] == 1;
      } else if (nb == 2) {
        // Boundary faces opposite corners c and d share the edge of the two
        // other corners; cd must not be a boundary edge.
        int c = -1, d = -1;
        for (int k = 0; k < 4; ++k)
          if (on_boundary[k]) (c < 0 ? c : d) = k;
        remove = boundary_edge_count(q[c], q[d]) == 0;
      }
      if (!remove) continue;
      remove_tet(t);
      ++peeled;
    }
    return peeled;
  }

  // ---- worst-tet smoothing ---------------------------------------------

  void build_incidence() {
    first_.assign(nv_ + 1, 0);
    for (size_t t = 0; t < dead_.size(); ++t)
      if (!dead_[t])
        for (int k = 0; k < 4; ++k) ++first_[mesh_.tets[4 * t + size_t(k)] + 1];
    for (size_t v = 0; v < nv_; ++v) first_[v + 1] += first_[v];
    incident_.resize(first_[nv_]);
    std::vector<uint32_t> fill(first_.begin(), first_.end() - 1);
    for (size_t t = 0; t < dead_.size(); ++t)
      if (!dead_[t])
        for (int k = 0; k < 4; ++k) incident_[fill[mesh_.tets[4 * t + size_t(k)]]++] = uint32_t(t);
  }

  // The worst badness over v's tets; false if one is not positively oriented.
  bool star_worst(uint32_t v, double* worst) const {
    *worst = 1;
    for (uint32_t i = first_[v]; i < first_[v + 1]; ++i) {
      const uint32_t* q = &mesh_.tets[4 * size_t(incident_[i])];
      if (!positive(q)) return false;
      *worst = std::min(*worst, badness(q));
    }
    return true;
  }

  double star_worst_at(uint32_t v, const double* p) {
    double* x = &mesh_.points[3 * size_t(v)];
    const double keep[3] = {x[0], x[1], x[2]};
    std::copy(p, p + 3, x);
    double worst = 1;
    for (uint32_t i = first_[v]; i < first_[v + 1]; ++i)
      worst = std::min(worst, badness(&mesh_.tets[4 * size_t(incident_[i])]));
    std::copy(keep, keep + 3, x);
    return worst;
  }

  // The outward normal of the surface at boundary vertex v: the sum of its
  // boundary faces' area vectors (faces of one tet, oriented away from it).
  bool boundary_normal(uint32_t v, double* n) const {
    n[0] = n[1] = n[2] = 0;
    for (uint32_t i = first_[v]; i < first_[v + 1]; ++i) {
      const uint32_t* q = &mesh_.tets[4 * size_t(incident_[i])];
      for (int k = 0; k < 4; ++k) {
        if (q[k] == v || !is_boundary(opposite(q, k))) continue;
        // Face opposite corner k, oriented so that corner k is behind it.
        const uint32_t a = q[(k + 1) % 4], b = q[(k + 2) % 4], c = q[(k + 3) % 4];
        const double *pa = point(a), *pb = point(b), *pc = point(c), *pk = point(q[k]);
        const double u[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
        const double w[3] = {pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]};
        double m[3];
        vec3::cross(u, w, m);
        const double side =
            m[0] * (pk[0] - pa[0]) + m[1] * (pk[1] - pa[1]) + m[2] * (pk[2] - pa[2]);
        const double sign = side > 0 ? -1.0 : 1.0;
        for (int j = 0; j < 3; ++j) n[j] += sign * m[j];
      }
    }
    return n[0] * n[0] + n[1] * n[1] + n[2] * n[2] > 0;
  }

  bool smooth_vertex(uint32_t v) {
    double* x = &mesh_.points[3 * size_t(v)];
    const double start[3] = {x[0], x[1], x[2]};
    double worst0;
    if (!star_worst(v, &worst0)) return false;
    const double edge = mean_star_edge(mesh_.points, mesh_.tets, incident_.data() + first_[v],
                                       first_[v + 1] - first_[v], v);
    if (edge == 0) return false;
    double g[3];
    const double h = kGradientStep * edge;
    for (int k = 0; k < 3; ++k) {
      double p[3] = {start[0], start[1], start[2]};
      p[k] += h;
      g[k] = (star_worst_at(v, p) - worst0) / h;
    }
    const bool on_surface = freedom_[v] == VertexFreedom::on_surface;
    if (on_surface) {
      double n[3];
      if (tree_ == nullptr || !boundary_normal(v, n)) return false;
      const double gn =
          (g[0] * n[0] + g[1] * n[1] + g[2] * n[2]) / (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (int k = 0; k < 3; ++k) g[k] -= gn * n[k];
    }
    const double length = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    if (!(length > 0) || !std::isfinite(length)) return false;
    for (double step = kFirstStep * edge; step > kLastStep * edge; step *= 0.5) {
      for (int k = 0; k < 3; ++k) x[k] = start[k] + step * g[k] / length;
      if (on_surface) {
        const AabbTree::Closest c = tree_->closest(x);
        if (c.triangle == AabbTree::kNone) break;
        std::copy(c.point, c.point + 3, x);
      }
      double worst;
      if (star_worst(v, &worst) && worst > worst0) return true;
    }
    std::copy(start, start + 3, x);
    return false;
  }

  // Makes the fixed vertices of the bad tets movable: on the surface when
  // they are on the boundary, free otherwise. Returns how many.
  size_t release_fixed() {
    build_incidence();
    size_t released = 0;
    for (size_t t = 0; t < dead_.size(); ++t) {
      if (dead_[t] || !bad(&mesh_.tets[4 * t])) continue;
      for (int k = 0; k < 4; ++k) {
        const uint32_t v = mesh_.tets[4 * t + size_t(k)];
        if (freedom_[v] != VertexFreedom::fixed) continue;
        double n[3];
        freedom_[v] = boundary_normal(v, n) ? VertexFreedom::on_surface : VertexFreedom::free;
        ++released;
      }
    }
    return released;
  }

  // The movable vertices of the bad tets, in index order, each moved once.
  size_t smoothing_pass() {
    build_incidence();
    std::vector<uint8_t> candidate(nv_, 0);
    bool any = false;
    for (size_t t = 0; t < dead_.size(); ++t) {
      if (dead_[t] || !bad(&mesh_.tets[4 * t])) continue;
      for (int k = 0; k < 4; ++k) candidate[mesh_.tets[4 * t + size_t(k)]] = 1;
      any = true;
    }
    if (!any) return 0;
    size_t moves = 0;
    for (uint32_t v = 0; v < nv_; ++v)
      if (candidate[v] && freedom_[v] != VertexFreedom::fixed) moves += smooth_vertex(v);
    return moves;
  }

  // ---- the result ------------------------------------------------------

  // Drops the dead tets and the vertices left without tets, recomputes the
  // boundary triangles; returns the number of vertices dropped.
  size_t finish() {
    std::vector<uint32_t> tets;
    std::vector<int> refs;
    const bool has_refs = mesh_.tet_refs.size() == dead_.size();
    for (size_t t = 0; t < dead_.size(); ++t) {
      if (dead_[t]) continue;
      tets.insert(tets.end(), &mesh_.tets[4 * t], &mesh_.tets[4 * t] + 4);
      if (has_refs) refs.push_back(mesh_.tet_refs[t]);
    }
    std::vector<uint32_t> renumber(nv_, AabbTree::kNone);
    for (uint32_t v : tets) renumber[v] = 0;
    uint32_t next = 0;
    for (size_t v = 0; v < nv_; ++v)
      if (renumber[v] == 0) renumber[v] = next++;
    std::vector<double> points;
    std::vector<VertexFreedom> freedom;
    points.reserve(3 * size_t(next));
    for (size_t v = 0; v < nv_; ++v) {
      if (renumber[v] == AabbTree::kNone) continue;
      points.insert(points.end(), &mesh_.points[3 * v], &mesh_.points[3 * v] + 3);
      freedom.push_back(freedom_[v]);
    }
    for (uint32_t& v : tets) v = renumber[v];
    mesh_.points = std::move(points);
    mesh_.tets = std::move(tets);
    if (has_refs) mesh_.tet_refs = std::move(refs);
    freedom_ = std::move(freedom);
    const bool had_triangle_refs = !mesh_.triangle_refs.empty();
    mesh_.triangles = boundary_triangles(mesh_);
    if (had_triangle_refs) mesh_.triangle_refs.assign(mesh_.triangles.size() / 3, 0);
    return nv_ - size_t(next);
  }

  TetMesh& mesh_;
  std::vector<VertexFreedom>& freedom_;
  const AabbTree* tree_;
  const WorstTetOptions& options_;
  const size_t nv_;
  std::vector<uint8_t> dead_;
  std::unordered_map<Face, int, FaceHash> faces_;     // live tets per face
  std::unordered_map<uint64_t, int> boundary_edges_;  // boundary faces per edge
  std::vector<uint32_t> vertex_tets_;                 // live tets per vertex
  std::vector<uint32_t> first_, incident_;            // vertex -> live tets
};

}  // namespace worst_tets_detail

WorstTetStats repair_worst_tets(TetMesh& mesh, std::vector<VertexFreedom>& freedom,
                                const AabbTree* tree, const WorstTetOptions& options) {
  if (freedom.size() != mesh.num_vertices())
    throw Error(Error::Code::Internal, "repair_worst_tets: one freedom per vertex expected");
  return worst_tets_detail::WorstTetRepair(mesh, freedom, tree, options).run();
}

}  // namespace vtm
