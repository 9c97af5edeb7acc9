// Compiled as part of vtm.cpp. The quality floor: peeling and worst-tet
// smoothing of the bad tets left after the improvement (worst_tets.h).
#include "worst_tets.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <unordered_map>

#include "../../delaunay/predicates.h"
#include "../report/quality.h"
#include "../util/vec3.h"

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
constexpr uint32_t kNoTet = 0xffffffffu;
// The vertex that closes the mesh over its boundary, in the link condition.
constexpr uint32_t kOutsideVertex = 0xffffffffu;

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
    poll(options_.cancel);
    count_faces();
    for (int pass = 0; pass < options_.passes; ++pass) {
      poll(options_.cancel);
      const size_t peeled = peel_pass();
      poll(options_.cancel);
      const size_t flipped = flip_pass();
      poll(options_.cancel);
      stats.flips += flipped;
      // From the second pass on, the crease and corner vertices of the bad
      // tets left give up their feature: they may slide on the surface.
      const size_t released = pass > 0 ? release_fixed() : 0;
      stats.released += released;
      // From the third, short edges of bad tets may collapse.
      const size_t collapsed = pass > 1 ? collapse_pass() : 0;
      stats.collapses += collapsed;
      poll(options_.cancel);
      const size_t moves = smoothing_pass();
      stats.peeled += peeled;
      stats.moves += moves;
      if (peeled + flipped + collapsed + moves + released == 0) break;
    }
    if (stats.peeled + stats.flips + stats.collapses > 0) stats.dropped_vertices = finish();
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

  // The live tets of every face and of every vertex (the stars, kept
  // current by replace from here on), and the boundary faces of every edge.
  void count_faces() {
    faces_.clear();
    boundary_edges_.clear();
    stars_.assign(nv_, {});
    for (size_t t = 0; t < dead_.size(); ++t) {
      if (dead_[t]) continue;
      const uint32_t* q = &mesh_.tets[4 * t];
      for (int k = 0; k < 4; ++k) {
        ++faces_[opposite(q, k)];
        stars_[q[k]].push_back(uint32_t(t));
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

  // With several materials: is v in tets of two of them (on an interface)?
  // Such a vertex is never collapsed away nor its tets peeled, so that the
  // interfaces and every material's sub-mesh stay as they are.
  bool mixed_vertex(uint32_t v) const {
    if (mesh_.tet_refs.size() != dead_.size()) return false;
    for (uint32_t t : stars_[v])
      if (mesh_.tet_refs[t] != mesh_.tet_refs[stars_[v].front()]) return true;
    return false;
  }

  // One sweep over the bad tets in index order; true for those removed.
  size_t peel_pass() {
    size_t peeled = 0;
    for (size_t t = 0; t < dead_.size(); ++t) {
      if (dead_[t]) continue;
      const uint32_t* q = &mesh_.tets[4 * t];
      if (!bad(q)) continue;
      if (mixed_vertex(q[0]) || mixed_vertex(q[1]) || mixed_vertex(q[2]) || mixed_vertex(q[3]))
        continue;
      int on_boundary[4], nb = 0;
      for (int k = 0; k < 4; ++k) nb += on_boundary[k] = is_boundary(opposite(q, k));
      bool remove = false;
      if (nb == 3) {
        // The three boundary faces meet at the corner opposite the fourth
        // face; that corner must have no other tet.
        int apex = 0;
        while (on_boundary[apex]) ++apex;
        remove = stars_[q[apex]].size() == 1;
      } else if (nb == 2) {
        // Boundary faces opposite corners c and d share the edge of the two
        // other corners; cd must not be a boundary edge.
        int c = -1, d = -1;
        for (int k = 0; k < 4; ++k)
          if (on_boundary[k]) (c < 0 ? c : d) = k;
        remove = boundary_edge_count(q[c], q[d]) == 0;
      }
      if (!remove) continue;
      replace({uint32_t(t)}, {}, {});
      ++peeled;
    }
    return peeled;
  }

  // ---- flips -------------------------------------------------------------

  // A bad tet whose vertices cannot move (all on the boundary, or on
  // creases) may still be a bad connection of good vertices. Two flips,
  // tried on the bad tets only, each accepted when every new tet is
  // positively oriented (exact test) and the worst badness of the new tets
  // is above that of the old ones:
  //  - 2-3: the bad tet abcd and its neighbour abce across an interior face
  //    abc become abde, bcde, cade (edge de through triangle abc);
  //  - 3-2: the three tets around an interior edge ab of the bad tet,
  //    abcd, abde, abec, become cdea, cdeb (triangle cde across ab).
  // The boundary faces do not change; both tets' regions must agree.

  bool has_vertex(uint32_t t, uint32_t v) const {
    const uint32_t* q = &mesh_.tets[4 * size_t(t)];
    return q[0] == v || q[1] == v || q[2] == v || q[3] == v;
  }

  int region(uint32_t t) const {
    return mesh_.tet_refs.size() == dead_.size() ? mesh_.tet_refs[t] : 0;
  }

  // Replaces the tets old_tets by the tets new_tets (4 corners each, all of
  // old_tets' region) if that raises the worst badness; true if it did.
  bool try_replace(const std::vector<uint32_t>& old_tets, const std::vector<uint32_t>& new_tets) {
    if (!(worst_new(new_tets) > worst_old(old_tets))) return false;
    replace(old_tets, new_tets, std::vector<int>(new_tets.size() / 4, region(old_tets[0])));
    return true;
  }

  double worst_old(const std::vector<uint32_t>& old_tets) const {
    double worst = 1;
    for (uint32_t t : old_tets) worst = std::min(worst, badness(&mesh_.tets[4 * size_t(t)]));
    return worst;
  }

  // The worst badness of new tets, or -1 if one is not positively oriented.
  double worst_new(const std::vector<uint32_t>& new_tets) const {
    double worst = 1;
    for (size_t i = 0; i < new_tets.size(); i += 4) {
      if (!positive(&new_tets[i])) return -1;
      worst = std::min(worst, badness(&new_tets[i]));
    }
    return worst;
  }

  // Kills old_tets and appends new_tets with their regions, keeping the
  // stars, the face and vertex counts and the boundary edges up to date.
  void replace(const std::vector<uint32_t>& old_tets, const std::vector<uint32_t>& new_tets,
               const std::vector<int>& new_regions) {
    const bool has_refs = mesh_.tet_refs.size() == dead_.size();
    std::vector<std::pair<Face, int>> touched;  // faces and their count before
    auto count_of = [&](const Face& f) {
      const auto it = faces_.find(f);
      return it == faces_.end() ? 0 : it->second;
    };
    for (uint32_t t : old_tets) {
      dead_[t] = 1;
      const uint32_t* q = &mesh_.tets[4 * size_t(t)];
      for (int k = 0; k < 4; ++k) {
        std::vector<uint32_t>& star = stars_[q[k]];
        star.erase(std::find(star.begin(), star.end(), t));
        const Face f = opposite(q, k);
        touched.emplace_back(f, count_of(f));
        auto it = faces_.find(f);
        if (--it->second == 0) faces_.erase(it);
      }
    }
    for (size_t i = 0; i < new_tets.size(); i += 4) {
      const uint32_t t = uint32_t(dead_.size());
      mesh_.tets.insert(mesh_.tets.end(), &new_tets[i], &new_tets[i] + 4);
      dead_.push_back(0);
      if (has_refs) mesh_.tet_refs.push_back(new_regions[i / 4]);
      for (int k = 0; k < 4; ++k) {
        stars_[new_tets[i + size_t(k)]].push_back(t);
        const Face f = opposite(&new_tets[i], k);
        touched.emplace_back(f, count_of(f));
        ++faces_[f];
      }
    }
    // A face counted before its first change decides whether it was a
    // boundary face; its count now whether it is one.
    std::stable_sort(touched.begin(), touched.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    for (size_t i = 0; i < touched.size(); ++i) {
      if (i > 0 && touched[i].first == touched[i - 1].first) continue;
      const bool was = touched[i].second == 1, is = count_of(touched[i].first) == 1;
      if (was != is) mark_boundary(touched[i].first, is ? +1 : -1);
    }
  }

  // The live tet other than t with face (a, b, c), or kNoTet.
  uint32_t neighbour(uint32_t t, uint32_t a, uint32_t b, uint32_t c) const {
    for (uint32_t u : stars_[a])
      if (u != t && has_vertex(u, b) && has_vertex(u, c)) return u;
    return kNoTet;
  }

  bool flip23(uint32_t t) {
    const uint32_t* q = &mesh_.tets[4 * size_t(t)];
    for (int k = 0; k < 4; ++k) {
      if (is_boundary(opposite(q, k))) continue;
      // The face opposite corner d, as (x, y, z) with xyzd positive: the
      // corners after k in cyclic order are an odd permutation of q for
      // even k, so two of them swap.
      const uint32_t d = q[k];
      uint32_t f[3] = {q[(k + 1) % 4], q[(k + 2) % 4], q[(k + 3) % 4]};
      if (k % 2 == 0) std::swap(f[0], f[1]);
      const uint32_t u = neighbour(t, f[0], f[1], f[2]);
      if (u == kNoTet || region(u) != region(t)) continue;
      const uint32_t* r = &mesh_.tets[4 * size_t(u)];
      const uint32_t e = r[0] + r[1] + r[2] + r[3] - f[0] - f[1] - f[2];
      // Each directed edge xy of the face with the segment ed: xyed is
      // positive for all three exactly when ed crosses the face.
      std::vector<uint32_t> made;
      for (int i = 0; i < 3; ++i) made.insert(made.end(), {f[i], f[(i + 1) % 3], e, d});
      if (try_replace({t, u}, made)) return true;
    }
    return false;
  }

  bool flip32(uint32_t t) {
    const uint32_t* q = &mesh_.tets[4 * size_t(t)];
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        const uint32_t a = q[i], b = q[j];
        if (boundary_edge_count(a, b) != 0) continue;
        std::vector<uint32_t> ring;
        for (uint32_t u : stars_[a])
          if (has_vertex(u, b)) ring.push_back(u);
        if (ring.size() != 3) continue;
        if (region(ring[1]) != region(ring[0]) || region(ring[2]) != region(ring[0])) continue;
        // The ring's three vertices, ordered so that they see a on their
        // positive side; the flip is valid when b is on the other.
        uint32_t c[3], count = 0;
        for (uint32_t u : ring)
          for (int k = 0; k < 4; ++k) {
            const uint32_t w = mesh_.tets[4 * size_t(u) + size_t(k)];
            if (w != a && w != b && std::find(c, c + count, w) == c + count && count < 3)
              c[count++] = w;
          }
        if (count != 3) continue;
        const double side = vtm_delaunay::orient3d(point(c[0]), point(c[1]), point(c[2]), point(a));
        if (side == 0) continue;
        if (side < 0) std::swap(c[0], c[1]);
        if (try_replace(ring, {c[0], c[1], c[2], a, c[1], c[0], c[2], b})) return true;
      }
    return false;
  }

  // One sweep of op over the bad tets alive at its start, in index order;
  // how many times op changed the mesh.
  template <class Op>
  size_t bad_tet_sweep(Op op) {
    size_t changes = 0;
    const size_t nt = dead_.size();
    for (size_t t = 0; t < nt; ++t)
      if (!dead_[t] && bad(&mesh_.tets[4 * t])) changes += op(uint32_t(t));
    return changes;
  }

  size_t flip_pass() {
    return bad_tet_sweep([this](uint32_t t) { return flip23(t) || flip32(t); });
  }

  // ---- edge collapse -------------------------------------------------------

  // The last resort for a bad tet with a short edge ab, whose vertices the
  // smoothing could not separate: a is removed and its tets go to b (which
  // stays where it is); the tets of edge ab disappear. Accepted when the
  // complex stays a manifold (the link condition below), every new tet is
  // positively oriented and the worst badness over a's tets rises. a must
  // be movable, and on the boundary only if b is: the boundary keeps to
  // the surface. The mesh loses one vertex.

  bool boundary_vertex(uint32_t v) const {
    for (uint32_t t : stars_[v]) {
      const uint32_t* q = &mesh_.tets[4 * size_t(t)];
      for (int k = 0; k < 4; ++k)
        if (q[k] != v && is_boundary(opposite(q, k))) return true;
    }
    return false;
  }

  // The link of v in the mesh closed by kOutsideVertex over its boundary:
  // its vertices and its edges (edge keys), sorted.
  void link(uint32_t v, std::vector<uint32_t>* vertices, std::vector<uint64_t>* edges) const {
    vertices->clear();
    edges->clear();
    for (uint32_t t : stars_[v]) {
      const uint32_t* q = &mesh_.tets[4 * size_t(t)];
      uint32_t o[3], n = 0;
      for (int k = 0; k < 4; ++k)
        if (q[k] != v) o[n++] = q[k];
      for (int i = 0; i < 3; ++i) {
        vertices->push_back(o[i]);
        edges->push_back(edge_key(o[i], o[(i + 1) % 3]));
      }
      for (int k = 0; k < 4; ++k) {
        if (q[k] == v || !is_boundary(opposite(q, k))) continue;
        // The boundary face v c d closes with the outside vertex.
        vertices->push_back(kOutsideVertex);
        for (int i = 0; i < 3; ++i) {
          const uint32_t w = q[(k + 1 + i) % 4];
          if (w != v) edges->push_back(edge_key(w, kOutsideVertex));
        }
      }
    }
    std::sort(vertices->begin(), vertices->end());
    vertices->erase(std::unique(vertices->begin(), vertices->end()), vertices->end());
    std::sort(edges->begin(), edges->end());
    edges->erase(std::unique(edges->begin(), edges->end()), edges->end());
  }

  // The link condition for collapsing edge ab: what the links of a and b
  // share is the link of ab, so no two simplices become one.
  bool link_condition(uint32_t a, uint32_t b) {
    link(a, &link_vertices_a_, &link_edges_a_);
    link(b, &link_vertices_b_, &link_edges_b_);
    std::vector<uint32_t> ring_vertices;
    std::vector<uint64_t> ring_edges;
    for (uint32_t t : stars_[a]) {
      if (!has_vertex(t, b)) continue;
      const uint32_t* q = &mesh_.tets[4 * size_t(t)];
      uint32_t o[2], n = 0;
      for (int k = 0; k < 4; ++k)
        if (q[k] != a && q[k] != b) o[n++] = q[k];
      ring_vertices.insert(ring_vertices.end(), o, o + 2);
      ring_edges.push_back(edge_key(o[0], o[1]));
      for (int k = 0; k < 4; ++k)
        if (q[k] != a && q[k] != b && is_boundary(opposite(q, k))) {
          // Face a b c on the boundary, c the corner other than q[k].
          const uint32_t c = o[0] == q[k] ? o[1] : o[0];
          ring_vertices.push_back(kOutsideVertex);
          ring_edges.push_back(edge_key(c, kOutsideVertex));
        }
    }
    std::sort(ring_vertices.begin(), ring_vertices.end());
    std::sort(ring_edges.begin(), ring_edges.end());
    std::vector<uint32_t> shared_vertices;
    std::set_intersection(link_vertices_a_.begin(), link_vertices_a_.end(),
                          link_vertices_b_.begin(), link_vertices_b_.end(),
                          std::back_inserter(shared_vertices));
    for (uint32_t w : shared_vertices)
      if (!std::binary_search(ring_vertices.begin(), ring_vertices.end(), w)) return false;
    std::vector<uint64_t> shared_edges;
    std::set_intersection(link_edges_a_.begin(), link_edges_a_.end(), link_edges_b_.begin(),
                          link_edges_b_.end(), std::back_inserter(shared_edges));
    for (uint64_t e : shared_edges)
      if (!std::binary_search(ring_edges.begin(), ring_edges.end(), e)) return false;
    return true;
  }

  bool collapse(uint32_t a, uint32_t b) {
    if (freedom_[a] == VertexFreedom::fixed || mixed_vertex(a)) return false;
    if (boundary_vertex(a) && !boundary_vertex(b)) return false;
    if (!link_condition(a, b)) return false;
    std::vector<uint32_t> old_tets = stars_[a], new_tets;
    std::vector<int> regions;
    for (uint32_t t : old_tets) {
      if (has_vertex(t, b)) continue;
      const uint32_t* q = &mesh_.tets[4 * size_t(t)];
      for (int k = 0; k < 4; ++k) new_tets.push_back(q[k] == a ? b : q[k]);
      regions.push_back(region(t));
    }
    // A lone tet (a's only one is ab's) would vanish with its piece.
    if (new_tets.empty() || !(worst_new(new_tets) > worst_old(old_tets))) return false;
    replace(old_tets, new_tets, regions);
    return true;
  }

  // The shortest edge of bad tet t, if under half its longest, collapsed
  // one way or the other.
  bool collapse_shortest_edge(uint32_t t) {
    const uint32_t* q = &mesh_.tets[4 * size_t(t)];
    int si = 0, sj = 1;
    double shortest = std::numeric_limits<double>::infinity(), longest = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        double d[3];
        vec3::sub(point(q[i]), point(q[j]), d);
        const double l = vec3::norm(d);
        longest = std::max(longest, l);
        if (l < shortest) shortest = l, si = i, sj = j;
      }
    if (!(shortest < 0.5 * longest)) return false;
    const uint32_t a = q[si], b = q[sj];
    return collapse(a, b) || collapse(b, a);
  }

  size_t collapse_pass() {
    return bad_tet_sweep([this](uint32_t t) { return collapse_shortest_edge(t); });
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
    if (has_refs && had_triangle_refs) {  // materials: boundary and interfaces, with refs
      mesh_.triangles = region_triangles(mesh_, &mesh_.triangle_refs);
    } else {
      mesh_.triangles = boundary_triangles(mesh_);
      if (had_triangle_refs) mesh_.triangle_refs.assign(mesh_.triangles.size() / 3, 0);
    }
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
  std::vector<uint32_t> first_, incident_;            // vertex -> live tets
  std::vector<std::vector<uint32_t>> stars_;          // vertex -> live tets, kept current
  std::vector<uint32_t> link_vertices_a_, link_vertices_b_;
  std::vector<uint64_t> link_edges_a_, link_edges_b_;
};

}  // namespace worst_tets_detail

WorstTetStats repair_worst_tets(TetMesh& mesh, std::vector<VertexFreedom>& freedom,
                                const AabbTree* tree, const WorstTetOptions& options) {
  if (freedom.size() != mesh.num_vertices())
    throw Error(Error::Code::Internal, "repair_worst_tets: one freedom per vertex expected");
  return worst_tets_detail::WorstTetRepair(mesh, freedom, tree, options).run();
}

}  // namespace vtm
