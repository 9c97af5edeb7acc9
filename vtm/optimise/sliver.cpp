// Compiled as part of vtm.cpp. Sliver removal by local vertex moves (see
// sliver.h).
#include "sliver.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "extract.h"
#include "../domain/inside.h"
#include "../util/parallel.h"
#include "../report/quality.h"
#include "../util/random.h"
#include "../util/vec3.h"

namespace vtm {

namespace sliver_detail {

class Remover {
 public:
  Remover(const std::vector<double>& points, const std::vector<uint8_t>& kinds,
          const AabbTree& tree, const SizingFunction& mu, double edge_scale)
      : points_(points), kinds_(kinds), tree_(tree), mu_(mu), edge_scale_(edge_scale) {}

  // Is a tet judged? Those with an interior vertex; and of the tets of
  // four boundary vertices, those whose centroid lies inside the domain
  // and deeper than a tenth of an edge, and that the extraction keeps
  // (kept_by_extraction). That leaves out the outside tets and the
  // flat caps on the surface, which the extraction drops or peels
  // (extract.cpp), and keeps the wedges across a crease, which stay. (Flat
  // caps a little deeper than the tenth, with their circumcenters far out,
  // used to count: they are never in the output, yet as the worst judged
  // tets they decided which round's state was the best.)
  bool counts(const uint32_t* v, const double* const* p) const {
    for (int k = 0; k < 4; ++k)
      if (kinds_[v[k]] == kInteriorVertex) return true;
    double g[3];
    for (int k = 0; k < 3; ++k) g[k] = 0.25 * (p[0][k] + p[1][k] + p[2][k] + p[3][k]);
    const double depth = 0.1 * edge_scale_ * mu_(g);
    return inside(tree_, g) && tree_.closest(g, depth * depth).triangle == AabbTree::kNone &&
           kept_by_extraction(tree_, p[0], p[1], p[2], p[3]) != 0;
  }

  // counts() remembered per vertex set while one vertex's candidates are
  // tried: a small move does not take a deep tet to the surface.
  bool counts_cached(const uint32_t* v, const double* const* p) {
    for (int k = 0; k < 4; ++k)
      if (kinds_[v[k]] == kInteriorVertex) return true;
    std::array<uint32_t, 4> key{v[0], v[1], v[2], v[3]};
    std::sort(key.begin(), key.end());
    for (const auto& [k, in] : cache_)
      if (k == key) return in;
    const bool in = counts(v, p);
    cache_.emplace_back(key, in);
    return in;
  }

  // The local Delaunay of the ring without v (ring[0]), built once per
  // vertex: each position of v is then one insertion into a copy, much
  // cheaper than a new triangulation of the whole ring.
  bool build_without_v(const std::vector<uint32_t>& ring, const std::vector<double>& xyz) {
    try {
      without_v_.build(xyz.data() + 3, ring.size() - 1);
    } catch (const vtm_delaunay::Error&) {
      return false;
    }
    return true;
  }

  // The counted tets of the local Delaunay of the ring's points, v at x,
  // with all vertices in {v} + 1-ring: (key of the sorted ring indices,
  // radius ratio), sorted by key. False for a degenerate neighbourhood.
  bool local_tets(const std::vector<uint32_t>& ring, const std::vector<double>& xyz,
                  const double* x, std::vector<std::pair<uint64_t, double>>& out) {
    out.clear();
    local_ = without_v_;
    uint32_t at;
    try {
      at = local_.insert(x);
    } catch (const vtm_delaunay::Error&) {
      return false;
    }
    if (local_.duplicate_of(at) != at) return false;
    // Local index j is ring index j + 1; v, inserted last, is ring index 0.
    const uint32_t v_local = at;
    const uint32_t slots = uint32_t(local_.num_tet_slots());
    for (uint32_t t = 0; t < slots; ++t) {
      if (!local_.is_finite(t)) continue;
      auto q = local_.tet_vertices(t);
      bool near = true;
      for (uint32_t& j : q) {
        j = j == v_local ? 0 : j + 1;
        near &= j < first_ring_;
      }
      if (!near) continue;
      const double* p[4];
      uint32_t global[4];
      for (int k = 0; k < 4; ++k) {
        p[k] = q[k] == 0 ? x : &xyz[3 * size_t(q[k])];
        global[k] = ring[q[k]];
      }
      if (!counts_cached(global, p)) continue;
      std::sort(q.begin(), q.end());
      const uint64_t key =
          uint64_t(q[0]) << 48 | uint64_t(q[1]) << 32 | uint64_t(q[2]) << 16 | uint64_t(q[3]);
      out.emplace_back(key, tet_radius_ratio(p[0], p[1], p[2], p[3]));
    }
    std::sort(out.begin(), out.end());
    return true;
  }

  // How much a candidate improves on the base: the worst tet among those
  // the move creates minus the worst among those it destroys (tets not
  // incident to v that both have are unchanged and left out).
  static double gain(const std::vector<std::pair<uint64_t, double>>& base,
                     const std::vector<std::pair<uint64_t, double>>& cand) {
    double worst_base = 2, worst_cand = 2;
    size_t i = 0, j = 0;
    auto has_v = [](uint64_t key) { return (key >> 48) == 0; };  // v is local index 0, the smallest
    while (i < base.size() || j < cand.size()) {
      if (j == cand.size() || (i < base.size() && base[i].first < cand[j].first)) {
        worst_base = std::min(worst_base, base[i++].second);
      } else if (i == base.size() || cand[j].first < base[i].first) {
        worst_cand = std::min(worst_cand, cand[j++].second);
      } else {
        if (has_v(base[i].first)) {
          worst_base = std::min(worst_base, base[i].second);
          worst_cand = std::min(worst_cand, cand[j].second);
        }
        ++i;
        ++j;
      }
    }
    return worst_cand - worst_base;
  }

  // Looks for a better place for vertex v; true if found (in out). The
  // points are only read. ring() is then v's 2-ring, v first.
  bool improve(uint32_t v, const VertexGraph& g, uint64_t salt, int directions, const double* away,
               double out[3]) {
    // The 2-ring (v first, then the 1-ring): moving v re-triangulates its
    // old star and its new one, whose vertices are all in {v} + 1-ring;
    // the 2-ring around them makes that local Delaunay the global one.
    ring_.assign(1, v);
    mark_.resize(points_.size() / 3, 0);
    mark_[v] = 1;
    for (uint32_t i = g.start[v]; i < g.start[v + 1]; ++i) {
      const uint32_t u = g.adj[i];
      if (!mark_[u]) {
        mark_[u] = 1;
        ring_.push_back(u);
      }
    }
    first_ring_ = ring_.size();
    for (size_t r = 1; r < first_ring_; ++r) {
      const uint32_t u = ring_[r];
      for (uint32_t i = g.start[u]; i < g.start[u + 1]; ++i) {
        const uint32_t w = g.adj[i];
        if (!mark_[w]) {
          mark_[w] = 1;
          ring_.push_back(w);
        }
      }
    }
    for (uint32_t u : ring_) mark_[u] = 0;
    xyz_.resize(3 * ring_.size());
    for (size_t r = 0; r < ring_.size(); ++r)
      for (int k = 0; k < 3; ++k)
        xyz_[3 * r + size_t(k)] = points_[3 * size_t(ring_[r]) + size_t(k)];

    cache_.clear();
    const double* p0 = &points_[3 * size_t(v)];
    if (!build_without_v(ring_, xyz_) || !local_tets(ring_, xyz_, p0, base_)) return false;
    const double step = edge_scale_ * mu_(p0);
    const bool on_surface = kinds_[v] == kSurfaceVertex;
    double normal[3] = {0, 0, 0};
    if (on_surface) {
      const AabbTree::Closest c = tree_.closest(p0);
      if (c.triangle == AabbTree::kNone) return false;
      const double* t = tree_.triangle_points(c.triangle);
      const double u[3] = {t[3] - t[0], t[4] - t[1], t[5] - t[2]};
      const double w[3] = {t[6] - t[0], t[7] - t[1], t[8] - t[2]};
      normal[0] = u[1] * w[2] - u[2] * w[1];
      normal[1] = u[2] * w[0] - u[0] * w[2];
      normal[2] = u[0] * w[1] - u[1] * w[0];
      const double len =
          std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
      if (!(len > 0)) return false;
      for (double& x : normal) x /= len;
    }
    SplitMix64 rng(salt);
    double best = 0, best_p[3] = {p0[0], p0[1], p0[2]};
    for (double size : {0.04, 0.1, 0.2}) {
      for (int d = -2; d < directions; ++d) {
        // First away from the sliver's opposite face and towards it, then
        // uniform directions; tangential for surface vertices.
        double dir[3];
        double len2;
        do {
          if (d < 0) {
            for (int k = 0; k < 3; ++k) dir[k] = d == -2 ? away[k] : -away[k];
          } else {
            for (double& x : dir) x = 2 * rng.uniform() - 1;
          }
          if (on_surface) {
            const double dn = dir[0] * normal[0] + dir[1] * normal[1] + dir[2] * normal[2];
            for (int k = 0; k < 3; ++k) dir[k] -= dn * normal[k];
          }
          len2 = dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2];
          if (d < 0 && !(len2 > 1e-12)) break;
        } while (!(len2 > 1e-6 && len2 <= 1) && d >= 0);
        if (!(len2 > 1e-12)) continue;
        const double f = size * step / std::sqrt(len2);
        double q[3] = {p0[0] + f * dir[0], p0[1] + f * dir[1], p0[2] + f * dir[2]};
        if (on_surface) {
          const AabbTree::Closest c = tree_.closest(q);
          std::copy(c.point, c.point + 3, q);
        } else if (!inside(tree_, q)) {
          continue;
        }
        if (!local_tets(ring_, xyz_, q, cand_)) continue;
        const double w = gain(base_, cand_);
        if (w > best) {
          best = w;
          std::copy(q, q + 3, best_p);
        }
      }
      if (best > 0) break;  // the smallest step that helps
    }
    if (!(best > 1e-3)) return false;
    std::copy(best_p, best_p + 3, out);
    return true;
  }
  const std::vector<uint32_t>& ring() const { return ring_; }

  // The judged tets of dt below the target, worst first (ties by slot).
  std::vector<std::pair<double, uint32_t>> slivers(const vtm_delaunay::Delaunay& dt, double target,
                                                   unsigned threads) const {
    const uint32_t slots = uint32_t(dt.num_tet_slots());
    std::vector<double> ratio(slots, 2.0);  // 2: not a sliver
    parallel_for(slots, threads, 16384, [&](size_t begin, size_t end) {
      for (size_t t = begin; t < end; ++t) {
        if (!dt.is_finite(uint32_t(t))) continue;
        const auto q = dt.tet_vertices(uint32_t(t));
        const double* p[4];
        for (int k = 0; k < 4; ++k) p[k] = &points_[3 * size_t(q[k])];
        const double r = tet_radius_ratio(p[0], p[1], p[2], p[3]);
        if (r < target && counts(q.data(), p)) ratio[t] = r;
      }
    });
    std::vector<std::pair<double, uint32_t>> out;
    for (uint32_t t = 0; t < slots; ++t)
      if (ratio[t] < 2.0) out.emplace_back(ratio[t], t);
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  const std::vector<double>& points_;
  const std::vector<uint8_t>& kinds_;
  const AabbTree& tree_;
  const SizingFunction& mu_;
  double edge_scale_;
  vtm_delaunay::Delaunay without_v_, local_;
  std::vector<uint32_t> ring_, tets_;
  std::vector<double> xyz_;
  std::vector<uint8_t> mark_;
  size_t first_ring_ = 0;
  std::vector<std::pair<uint64_t, double>> base_, cand_;
  std::vector<std::pair<std::array<uint32_t, 4>, bool>> cache_;
};

// One sliver's try: the vertices that found nothing, and the one that moves.
struct Attempt {
  uint32_t tried[4];
  int failed = 0;
  uint32_t vertex = vtm_delaunay::kNone;
  double position[3];
  std::vector<uint32_t> ring;  // the moving vertex's 2-ring
};

// Judged tets below the target as Remover::slivers lists them: (radius
// ratio, slot), worst first.
using Slivers = std::vector<std::pair<double, uint32_t>>;

// How good the mesh is, to keep the best state seen: a round can also make
// a new sliver somewhere, and the last round is not always the best.
// States are ranked by their judged tets below the report's sliver bar,
// then by the worst one, then by those below the target. (Ranked by the
// worst tet first, a big mesh with one sliver no round can fix, and a worst
// tet that wobbles by 1e-4 from round to round, threw all its rounds away:
// 10^6 vertices, 24K moves undone.)
struct MeshState {
  size_t below_bar = SIZE_MAX;
  double worst = -1;
  size_t count = SIZE_MAX;
  bool better_than(const MeshState& o) const {
    if (below_bar != o.below_bar) return below_bar < o.below_bar;
    if (worst != o.worst) return worst > o.worst;
    return count < o.count;
  }
};

MeshState state_of(const Slivers& bad, double target) {
  MeshState st;
  st.below_bar =
      size_t(std::lower_bound(bad.begin(), bad.end(),
                              std::make_pair(QualityReport::kSliverRadiusRatio, uint32_t(0))) -
             bad.begin());
  st.worst = bad.empty() ? target : bad.front().first;
  st.count = bad.size();
  return st;
}

// The unit normal of the face of tet q opposite q[k], oriented away from
// it (towards q[k]); zero for a flat face.
void away_from_opposite_face(const std::vector<double>& points, const std::array<uint32_t, 4>& q,
                             int k, double away[3]) {
  const double* a = &points[3 * size_t(q[(k + 1) % 4])];
  const double* b = &points[3 * size_t(q[(k + 2) % 4])];
  const double* c = &points[3 * size_t(q[(k + 3) % 4])];
  const double* x = &points[3 * size_t(q[k])];
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]},
               w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  vec3::cross(u, w, away);
  if ((x[0] - a[0]) * away[0] + (x[1] - a[1]) * away[1] + (x[2] - a[2]) * away[2] < 0)
    for (int i = 0; i < 3; ++i) away[i] = -away[i];
  const double len = std::sqrt(away[0] * away[0] + away[1] * away[1] + away[2] * away[2]);
  if (len > 0)
    for (int i = 0; i < 3; ++i) away[i] /= len;
}

// The rounds of moves of one remove_slivers run, and what they share: the
// vertex graph of the round, and per vertex the locks and the sequence
// numbers of its last move and last failure.
class MoveRounds {
 public:
  MoveRounds(std::vector<double>& points, const std::vector<uint8_t>& kinds, const AabbTree& tree,
             const SizingFunction& mu, double edge_scale, const SliverOptions& options,
             unsigned threads)
      : points_(points),
        kinds_(kinds),
        tree_(tree),
        mu_(mu),
        edge_scale_(edge_scale),
        options_(options),
        threads_(threads),
        locked_(points.size() / 3),
        conflict_(points.size() / 3),
        moved_at_(points.size() / 3, 0),
        failed_at_(points.size() / 3, 0) {}

  // Moves vertices of the slivers bad of dt (the points' tetrahedralization)
  // in passes over the slivers not yet served. Each sliver in parallel: its
  // free vertices in turn until one finds a better place, judged on the
  // points as the pass found them. Then in order, worst sliver first
  // (take_moves). Returns the number of moves; dt is left to rebuild.
  size_t run(const vtm_delaunay::Delaunay& dt, const Slivers& bad, int round) {
    graph_.build(dt);
    std::fill(locked_.begin(), locked_.end(), 0);
    size_t moved = 0;
    // The worst slivers first, at most per_round of them: each costs a few
    // dozen local triangulations, and a big mesh can have tens of thousands.
    const size_t per_round =
        std::max(options_.min_per_round, points_.size() / 3 / options_.vertices_per_sliver);
    std::vector<size_t> pending(std::min(bad.size(), per_round));
    for (size_t i = 0; i < pending.size(); ++i) pending[i] = i;
    // At most kPasses passes: dense clusters of slivers would need one pass
    // per move; what is left waits for the next round.
    constexpr int kPasses = 4;
    for (int pass = 0; pass < kPasses && !pending.empty(); ++pass) {
      std::vector<Attempt> attempts(pending.size());
      parallel_for(pending.size(), threads_, 16, [&](size_t begin, size_t end) {
        Remover remover(points_, kinds_, tree_, mu_, edge_scale_);
        for (size_t i = begin; i < end; ++i)
          attempt(remover, dt.tet_vertices(bad[pending[i]].second), round, attempts[i]);
      });
      moved += take_moves(attempts, pending);
    }
    return moved;
  }

 private:
  // A vertex that found no better place is not tried again until it or a
  // neighbour has moved (sequence numbers of moves): the same neighbourhood
  // would most likely fail again, and most of the work is such retries.
  bool worth_trying(uint32_t v) const {
    if (locked_[v] || (kinds_[v] != kInteriorVertex && kinds_[v] != kSurfaceVertex)) return false;
    if (failed_at_[v] == 0) return true;
    bool changed = moved_at_[v] > failed_at_[v];
    for (uint32_t i = graph_.start[v]; i < graph_.start[v + 1] && !changed; ++i)
      changed = moved_at_[graph_.adj[i]] > failed_at_[v];
    return changed;
  }

  // One sliver's try (tet q): its vertices in turn until one finds a better
  // place. The points are only read.
  void attempt(Remover& remover, const std::array<uint32_t, 4>& q, int round, Attempt& out) const {
    for (int k = 0; k < 4; ++k) {
      const uint32_t v = q[k];
      if (!worth_trying(v)) continue;
      const uint64_t salt =
          options_.seed * 0x9E3779B97F4A7C15ull + uint64_t(round) * 1000003ull + v;
      double away[3];
      away_from_opposite_face(points_, q, k, away);
      if (remover.improve(v, graph_, salt, options_.directions, away, out.position)) {
        out.vertex = v;
        out.ring = remover.ring();
        return;
      }
      out.tried[out.failed++] = v;
    }
  }

  // Takes the moves of a pass's attempts (for the slivers pending), in
  // order: a move is taken unless a move of this pass lies in its 2-ring
  // (it was judged on a neighbourhood that has changed: the next pass
  // judges it again); a taken move locks its 1-ring for the round, as the
  // graph around it is stale until the rebuild. Leaves in pending the
  // slivers to try again; returns the number of moves taken.
  size_t take_moves(const std::vector<Attempt>& attempts, std::vector<size_t>& pending) {
    // A failure dates from the pass's start: a move taken below, earlier
    // in the order, changes the neighbourhood it was judged on.
    const uint64_t judged = sequence_ + 1;
    std::vector<size_t> again;
    std::vector<uint32_t> touched;  // the 2-rings of this pass's moves
    size_t moved = 0;
    for (size_t i = 0; i < attempts.size(); ++i) {
      const Attempt& a = attempts[i];
      for (int k = 0; k < a.failed; ++k) failed_at_[a.tried[k]] = judged;
      if (a.vertex == vtm_delaunay::kNone) continue;
      if (conflict_[a.vertex]) {
        again.push_back(pending[i]);
        continue;
      }
      std::copy(a.position, a.position + 3, &points_[3 * size_t(a.vertex)]);
      moved_at_[a.vertex] = sequence_ += 2;
      for (uint32_t u : a.ring) {
        if (!conflict_[u]) touched.push_back(u);
        conflict_[u] = 1;
      }
      locked_[a.vertex] = 1;
      for (uint32_t j = graph_.start[a.vertex]; j < graph_.start[a.vertex + 1]; ++j)
        locked_[graph_.adj[j]] = 1;
      ++moved;
    }
    for (uint32_t u : touched) conflict_[u] = 0;
    pending.swap(again);
    return moved;
  }

  std::vector<double>& points_;
  const std::vector<uint8_t>& kinds_;
  const AabbTree& tree_;
  const SizingFunction& mu_;
  const double edge_scale_;
  const SliverOptions& options_;
  const unsigned threads_;
  VertexGraph graph_;
  std::vector<uint8_t> locked_, conflict_;
  std::vector<uint64_t> moved_at_, failed_at_;
  uint64_t sequence_ = 0;
};

}  // namespace sliver_detail

// Rounds of moves (MoveRounds), each followed by a rebuild, until no
// sliver is left or no move is taken; then back to the best state seen.
SliverStats remove_slivers(std::vector<double>& points, const std::vector<uint8_t>& kinds,
                           vtm_delaunay::Delaunay& dt, const AabbTree& tree,
                           const SizingFunction& mu, double edge_scale,
                           const SliverOptions& options) {
  using namespace sliver_detail;
  SliverStats stats;
  if (!(edge_scale > 0) || kinds.size() != points.size() / 3) return stats;
  const unsigned threads = threads_or_all(options.threads);
  const Remover scan(points, kinds, tree, mu, edge_scale);
  MoveRounds rounds(points, kinds, tree, mu, edge_scale, options, threads);
  std::vector<double> best_points;
  MeshState best;
  for (int round = 0; round < options.rounds; ++round) {
    const Slivers bad = scan.slivers(dt, options.target, threads);
    if (round == 0) stats.slivers_before = bad.size();
    stats.slivers_after = bad.size();
    const MeshState now = state_of(bad, options.target);
    if (now.better_than(best)) {
      best = now;
      best_points = points;
    }
    if (bad.empty()) break;
    const size_t moved = rounds.run(dt, bad, round);
    stats.moves += moved;
    stats.rounds = round + 1;
    dt.rebuild(points.data());
    if (moved == 0) break;
  }
  Slivers bad = scan.slivers(dt, options.target, threads);
  if (best.better_than(state_of(bad, options.target))) {
    points = best_points;
    dt.rebuild(points.data());
    bad = scan.slivers(dt, options.target, threads);
  }
  stats.slivers_after = bad.size();
  return stats;
}

}  // namespace vtm
