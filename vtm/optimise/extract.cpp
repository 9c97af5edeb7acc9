// Compiled as part of vtm.cpp. Final mesh extraction (§3.7).
#include "extract.h"

#include <algorithm>
#include <cmath>

#include "../domain/inside.h"
#include "../util/parallel.h"
#include "../report/quality.h"

namespace vtm {

namespace extract_detail {

using vtm_delaunay::Delaunay;
using vtm_delaunay::kInfinite;

// Boundary tets flatter than this (radius ratio) are peeled off.
constexpr double kPeelRadiusRatio = 0.45;

// The facet opposite slot f of a positively oriented tet, listed so that it
// is counterclockwise seen from outside the tet.
constexpr int kOutwardFacet[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

// Repairs the kept set so that its boundary is a closed 2-manifold.
class ManifoldRepair {
 public:
  ManifoldRepair(const Delaunay& dt, std::vector<uint8_t>& keep, ExtractStats& stats)
      : dt_(dt), keep_(keep), stats_(stats), queued_(dt.num_vertices(), 0) {}

  // cancel, if given, is polled every few thousand vertices (may throw).
  //
  // The work is a stack that starts with every vertex, 0 on the bottom.
  // Its initial part is kept implicit, as the vertices below initial_ (all
  // still queued): most of them have their tets all kept or all dropped
  // (every vertex away from the boundary) and fix() would only gather
  // their ring to find nothing. A vertex is worth a look only if it is on
  // a facet between a kept and a dropped tet (suspect_), at the start or
  // since a flip changed its tets; the others are skipped, as fix() would
  // return false on them. Same flips in the same order as with the whole
  // stack; the ring gathering was most of the extraction's time (bunny00
  // at 49K: the extraction took 0.45-0.51 s, now 0.32 s).
  void run(const Canceller* cancel) {
    const size_t n = dt_.num_vertices();
    mark_suspects();
    initial_ = uint32_t(n);
    // Each flip merges two groups around a vertex or an edge; the cap only
    // guards against a cycle that the merging argument says cannot happen.
    size_t budget = 20 * n + 1000;
    while (budget > 0) {
      uint32_t v;
      if (!work_.empty()) {
        v = work_.back();
        work_.pop_back();
        queued_[v] = 0;
      } else if (initial_ > 0) {
        v = --initial_;
        if (!suspect_[v]) {  // uniform: fix(v) would flip nothing
          --budget;
          continue;
        }
      } else {
        return;
      }
      if ((--budget & 4095) == 0) poll(cancel);
      if (fix(v)) push(v);
    }
    if (work_.empty() && initial_ == 0) return;
    // It cycled after all (seen on domains of `--repair` with sheets
    // thinner than the tets): from here on only kept tets are dropped, the
    // smallest group at each fault, so the kept set shrinks at every flip
    // and the loop ends. The implicit part of the stack made explicit first.
    std::vector<uint32_t> stack(initial_);
    for (uint32_t v = 0; v < initial_; ++v) stack[v] = v, queued_[v] = 1;
    stack.insert(stack.end(), work_.begin(), work_.end());
    work_.swap(stack);
    initial_ = 0;
    remove_only_ = true;
    for (uint32_t v = 0; v < uint32_t(n); ++v) push(v);
    for (size_t step = 0; !work_.empty(); ++step) {
      if ((step & 4095) == 0) poll(cancel);
      const uint32_t v = work_.back();
      work_.pop_back();
      queued_[v] = 0;
      if (fix(v)) push(v);
    }
  }

 private:
  // The vertices of the facets between a kept and a dropped tet: the only
  // ones whose tets are not all kept or all dropped (the tets around a
  // vertex are connected through the facets holding it).
  void mark_suspects() {
    suspect_.assign(dt_.num_vertices(), 0);
    const uint32_t slots = uint32_t(dt_.num_tet_slots());
    for (uint32_t t = 0; t < slots; ++t) {
      if (dt_.is_free(t)) continue;
      for (int f = 0; f < 4; ++f) {
        if (keep_[dt_.tet_neighbor(t, f)] == keep_[t]) continue;
        for (int k = 0; k < 4; ++k) {
          const uint32_t w = dt_.tet_vertex(t, k);
          if (k != f && w != kInfinite) suspect_[w] = 1;
        }
      }
    }
  }
  void push(uint32_t v) {
    if (v == kInfinite) return;
    if (v < initial_) {  // still queued from the start; its tets changed
      suspect_[v] = 1;
      return;
    }
    if (queued_[v]) return;
    queued_[v] = 1;
    work_.push_back(v);
  }
  bool flippable(uint32_t t) const { return dt_.is_finite(t); }
  bool remove_only_ = false;
  void flip(const std::vector<uint32_t>& group) {
    for (uint32_t t : group) {
      keep_[t] = !keep_[t];
      ++(keep_[t] ? stats_.manifold_added : stats_.manifold_removed);
      for (int k = 0; k < 4; ++k) push(dt_.tet_vertex(t, k));
    }
  }
  // Flips the smallest flippable group among those of a state that has
  // more than one group. Returns whether it flipped anything.
  bool flip_smallest(const std::vector<std::vector<uint32_t>>& groups) {
    size_t in_groups = 0, out_groups = 0;
    for (const auto& g : groups) (keep_[g[0]] ? in_groups : out_groups) += 1;
    const std::vector<uint32_t>* best = nullptr;
    for (const auto& g : groups) {
      const bool in = keep_[g[0]];
      if (remove_only_ ? !in : (in ? in_groups : out_groups) < 2) continue;
      if (!std::all_of(g.begin(), g.end(), [&](uint32_t t) { return flippable(t); })) continue;
      if (!best || g.size() < best->size()) best = &g;
    }
    if (!best) return false;
    flip(*best);
    return true;
  }

  // Fixes one fault at v, if any; returns whether it flipped something.
  // The tets around v, all kept or all dropped, form one group around v and
  // one run around each of its edges: nothing to fix (most vertices, those
  // away from the boundary). The ring stays valid for fix_edges when
  // fix_vertex flips nothing.
  bool fix(uint32_t v) {
    dt_.tets_around_vertex(v, ring_);
    if (ring_.empty()) return false;
    bool uniform = true;
    for (uint32_t t : ring_) uniform = uniform && keep_[t] == keep_[ring_[0]];
    return !uniform && (fix_vertex(v) || fix_edges(v));
  }

  // Around vertex v (its tets in ring_), the kept tets and the others must
  // each form one group connected through facets at v.
  bool fix_vertex(uint32_t v) {
    label_.assign(ring_.size(), -1);
    std::vector<std::vector<uint32_t>> groups;
    for (size_t i = 0; i < ring_.size(); ++i) {
      if (label_[i] >= 0) continue;
      const int id = int(groups.size());
      groups.emplace_back();
      std::vector<size_t> stack{i};
      label_[i] = id;
      while (!stack.empty()) {
        const size_t a = stack.back();
        stack.pop_back();
        const uint32_t t = ring_[a];
        groups[id].push_back(t);
        for (int f = 0; f < 4; ++f) {
          if (dt_.tet_vertex(t, f) == v) continue;  // that facet misses v
          const uint32_t nb = dt_.tet_neighbor(t, f);
          if (keep_[nb] != keep_[t]) continue;
          const size_t b = size_t(std::find(ring_.begin(), ring_.end(), nb) - ring_.begin());
          if (label_[b] < 0) {
            label_[b] = id;
            stack.push_back(b);
          }
        }
      }
    }
    if (groups.size() <= 2) return false;
    return flip_smallest(groups);
  }

  // Around each edge (v, w) (v's tets in ring_), kept and other tets must
  // form at most one run each in the cyclic order.
  bool fix_edges(uint32_t v) {
    std::vector<uint32_t> others;
    for (uint32_t t : ring_) {
      bool mixed = false;
      for (int f = 0; f < 4 && !mixed; ++f) mixed = keep_[dt_.tet_neighbor(t, f)] != keep_[t];
      if (!mixed) continue;
      for (int k = 0; k < 4; ++k) {
        const uint32_t w = dt_.tet_vertex(t, k);
        if (w != v && w != kInfinite && w > v) others.push_back(w);
      }
    }
    std::sort(others.begin(), others.end());
    others.erase(std::unique(others.begin(), others.end()), others.end());
    for (uint32_t w : others) {
      edge_ring(v, w);
      if (cycle_.size() < 4) continue;
      // Runs of equal state, cyclically.
      std::vector<std::vector<uint32_t>> runs;
      const size_t m = cycle_.size();
      size_t start = 0;
      while (start < m && keep_[cycle_[start]] == keep_[cycle_[(start + m - 1) % m]]) ++start;
      if (start == m) continue;  // all one state
      for (size_t i = 0; i < m; ++i) {
        const uint32_t t = cycle_[(start + i) % m];
        if (i == 0 || keep_[t] != keep_[runs.back()[0]]) runs.emplace_back();
        runs.back().push_back(t);
      }
      if (runs.size() > 2 && flip_smallest(runs)) return true;
    }
    return false;
  }

  // The tets around edge (v, w) in cyclic order, into cycle_.
  void edge_ring(uint32_t v, uint32_t w) {
    cycle_.clear();
    uint32_t t0 = vtm_delaunay::kNone;
    for (uint32_t t : ring_) {
      for (int k = 0; k < 4; ++k)
        if (dt_.tet_vertex(t, k) == w) t0 = t;
      if (t0 != vtm_delaunay::kNone) break;
    }
    if (t0 == vtm_delaunay::kNone) return;
    uint32_t t = t0, prev = vtm_delaunay::kNone;
    do {
      cycle_.push_back(t);
      // Of the two facets of t holding the edge, cross the one not leading back.
      uint32_t next = vtm_delaunay::kNone;
      for (int f = 0; f < 4; ++f) {
        const uint32_t x = dt_.tet_vertex(t, f);
        if (x == v || x == w) continue;
        const uint32_t nb = dt_.tet_neighbor(t, f);
        if (nb != prev) {
          next = nb;
          break;
        }
      }
      prev = t;
      t = next;
    } while (t != t0 && t != vtm_delaunay::kNone && cycle_.size() < 10000);
  }

  const Delaunay& dt_;
  std::vector<uint8_t>& keep_;
  ExtractStats& stats_;
  std::vector<uint8_t> queued_, suspect_;
  uint32_t initial_ = 0;  // vertices below it: the start's stack, still queued
  std::vector<uint32_t> work_, ring_, cycle_;
  std::vector<int> label_;
};

// Is every tet around the edge (a, b) of tet t kept (t excepted)? Walks the
// ring of tets around the edge through the facets that hold it.
bool edge_ring_kept(const Delaunay& dt, const std::vector<uint8_t>& keep, uint32_t t, uint32_t a,
                    uint32_t b) {
  uint32_t cur = t, prev = vtm_delaunay::kNone;
  for (int steps = 0; steps < 10000; ++steps) {
    uint32_t next = vtm_delaunay::kNone;
    for (int f = 0; f < 4; ++f) {
      const uint32_t x = dt.tet_vertex(cur, f);
      if (x == a || x == b) continue;
      const uint32_t nb = dt.tet_neighbor(cur, f);
      if (nb != prev) {
        next = nb;
        break;
      }
    }
    if (next == vtm_delaunay::kNone || next == t) return true;
    if (!keep[next]) return false;
    prev = cur;
    cur = next;
  }
  return false;
}

// Peels the flat tets that lie on the boundary with two faces (a sliver
// capping a boundary edge, as the CCVT leaves where four boundary vertices
// are nearly cocircular): removing one swaps the two boundary faces for the
// other two, which stays a manifold boundary when the edge those two share
// is not already on the boundary. Repeats while something was peeled.
size_t peel_boundary_slivers(const Delaunay& dt, const std::vector<double>& points,
                             std::vector<uint8_t>& keep, double max_radius_ratio) {
  size_t peeled = 0;
  const uint32_t slots = uint32_t(dt.num_tet_slots());
  for (int round = 0; round < 8; ++round) {
    size_t this_round = 0;
    for (uint32_t t = 0; t < slots; ++t) {
      if (!keep[t]) continue;
      int open[4], n_open = 0, closed[4], n_closed = 0;
      for (int f = 0; f < 4; ++f)
        (keep[dt.tet_neighbor(t, f)] ? closed[n_closed++] : open[n_open++]) = f;
      if (n_open != 2) continue;
      const auto v = dt.tet_vertices(t);
      // Flat by radius ratio, or a thin wedge (small dihedral angle; the
      // sine relative to the regular tet's, as in sliver.cpp).
      const TetShape shape = tet_shape(&points[3 * size_t(v[0])], &points[3 * size_t(v[1])],
                                       &points[3 * size_t(v[2])], &points[3 * size_t(v[3])]);
      const double rr =
          std::min(shape.radius_ratio,
                   std::sin(shape.min_dihedral * 3.141592653589793 / 180.0) / 0.9428090415820634);
      if (!(rr < max_radius_ratio)) continue;
      // The new boundary faces are the closed ones; they share the edge of
      // the two vertices opposite the open faces.
      (void)closed;
      const uint32_t a = v[size_t(open[0])], b = v[size_t(open[1])];
      if (!edge_ring_kept(dt, keep, t, a, b)) continue;
      keep[t] = 0;
      ++this_round;
    }
    peeled += this_round;
    if (this_round == 0) break;
  }
  return peeled;
}

}  // namespace extract_detail

int kept_by_extraction(const AabbTree& tree, const double* a, const double* b, const double* c,
                       const double* d, double threshold) {
  double center[3];
  vtm_delaunay::circumcenter(a, b, c, d, center);
  const double r =
      std::sqrt((center[0] - a[0]) * (center[0] - a[0]) + (center[1] - a[1]) * (center[1] - a[1]) +
                (center[2] - a[2]) * (center[2] - a[2]));
  if (!std::isfinite(r)) return 0;
  if (inside(tree, center)) return 1;
  return tree.closest(center, threshold * threshold * r * r).distance < threshold * r ? 2 : 0;
}

// Islands: pieces of kept tets (joined through facets) beyond the input's
// count of components, each with fewer than kIslandShare of the kept tets,
// smallest first (ties by first tet). They are bits of parts thinner than
// the tets, cut off from their part; the boundary repair leaves the pieces
// vertex-disjoint, so dropping one keeps the boundary a closed 2-manifold.
size_t drop_islands(const vtm_delaunay::Delaunay& dt, std::vector<uint8_t>& keep,
                    size_t components) {
  using namespace extract_detail;
  const uint32_t slots = uint32_t(keep.size());
  std::vector<uint32_t> piece(slots, vtm_delaunay::kNone);
  std::vector<std::pair<size_t, uint32_t>> sizes;  // (tets, first tet) per piece
  std::vector<uint32_t> stack;
  size_t kept = 0;
  for (uint32_t t = 0; t < slots; ++t) {
    if (!keep[t] || piece[t] != vtm_delaunay::kNone) continue;
    const uint32_t id = uint32_t(sizes.size());
    size_t count = 0;
    piece[t] = id;
    stack.assign(1, t);
    while (!stack.empty()) {
      const uint32_t u = stack.back();
      stack.pop_back();
      ++count;
      for (int f = 0; f < 4; ++f) {
        const uint32_t w = dt.tet_neighbor(u, f);
        if (w < slots && keep[w] && piece[w] == vtm_delaunay::kNone) {
          piece[w] = id;
          stack.push_back(w);
        }
      }
    }
    sizes.emplace_back(count, t);
    kept += count;
  }
  if (sizes.size() <= components) return 0;
  std::vector<uint32_t> order(sizes.size());
  for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return sizes[a] < sizes[b]; });
  std::vector<uint8_t> drop(sizes.size(), 0);
  size_t dropped = 0, left = sizes.size();
  for (uint32_t i : order) {
    if (left <= components || double(sizes[i].first) >= kIslandShare * double(kept)) break;
    drop[i] = 1;
    ++dropped;
    --left;
  }
  if (dropped == 0) return 0;
  for (uint32_t t = 0; t < slots; ++t)
    if (keep[t] && drop[piece[t]]) keep[t] = 0;
  return dropped;
}

TetMesh extract_mesh(const vtm_delaunay::Delaunay& dt, const std::vector<double>& points,
                     const AabbTree& tree, double threshold, ExtractStats* stats_out,
                     std::vector<uint32_t>* source, int threads, size_t components,
                     const Canceller* cancel) {
  using namespace extract_detail;
  ExtractStats stats;
  const uint32_t slots = uint32_t(dt.num_tet_slots());
  // The keep rule per tet, in parallel (each tet writes its own byte).
  std::vector<uint8_t> rule(slots, 0);
  parallel_for(slots, threads_or_all(threads), 8192, [&](size_t begin, size_t end) {
    for (size_t t = begin; t < end; ++t) {
      if ((t & 8191) == 0) poll(cancel);
      if (!dt.is_finite(uint32_t(t))) continue;
      const auto v = dt.tet_vertices(uint32_t(t));
      rule[t] = uint8_t(kept_by_extraction(tree, &points[3 * size_t(v[0])],
                                           &points[3 * size_t(v[1])], &points[3 * size_t(v[2])],
                                           &points[3 * size_t(v[3])], threshold));
    }
  });
  std::vector<uint8_t> keep(slots, 0);
  for (uint32_t t = 0; t < slots; ++t) {
    keep[t] = rule[t] != 0;
    stats.kept_inside += rule[t] == 1;
    stats.kept_near += rule[t] == 2;
  }
  poll(cancel);
  ManifoldRepair(dt, keep, stats).run(cancel);
  poll(cancel);
  stats.peeled = peel_boundary_slivers(dt, points, keep, kPeelRadiusRatio);
  poll(cancel);
  if (stats.peeled) ManifoldRepair(dt, keep, stats).run(cancel);
  poll(cancel);
  if (components > 0) stats.islands_dropped = drop_islands(dt, keep, components);
  poll(cancel);

  TetMesh mesh;
  if (source) source->clear();
  std::vector<uint32_t> index(dt.num_vertices(), vtm_delaunay::kNone);
  auto use = [&](uint32_t v) {
    if (index[v] == vtm_delaunay::kNone) {
      index[v] = uint32_t(mesh.num_vertices());
      if (source) source->push_back(v);
      mesh.points.insert(mesh.points.end(), &points[3 * size_t(v)], &points[3 * size_t(v)] + 3);
    }
    return index[v];
  };
  for (uint32_t t = 0; t < slots; ++t) {
    if ((t & 65535) == 0) poll(cancel);
    if (!keep[t]) continue;
    const auto v = dt.tet_vertices(t);
    for (int k = 0; k < 4; ++k) mesh.tets.push_back(use(v[k]));
    for (int f = 0; f < 4; ++f) {
      if (keep[dt.tet_neighbor(t, f)]) continue;
      for (int k = 0; k < 3; ++k) mesh.triangles.push_back(use(v[kOutwardFacet[f][k]]));
    }
  }
  mesh.tet_refs.assign(mesh.num_tets(), 1);
  mesh.triangle_refs.assign(mesh.triangles.size() / 3, 1);
  stats.unused_vertices = dt.num_vertices() - mesh.num_vertices();
  if (stats_out) *stats_out = stats;
  return mesh;
}

}  // namespace vtm
