// Compiled as part of vtm.cpp. Mesh improvement by edge removal and
// smoothing; the algorithm is described in improve.h.
#include "improve.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "../../delaunay/predicates.h"
#include "../report/quality.h"
#include "../util/parallel.h"

namespace vtm {

namespace improve_detail {

constexpr uint32_t kNoVertex = std::numeric_limits<uint32_t>::max();
constexpr int kRingLimit = 7;  // the dynamic programme's tables are sized for it

// An edge whose tets are all at least this round is not tried: no removal
// of such an edge raised the mean on the bench models (every accepted one
// had a tet below 0.8), and the dynamic programme is most of a sweep's cost.
constexpr double kFlipCandidate = 0.85;

// Finite-difference step and line search of the smoothing, in units of the
// vertex's mean edge length: the first step is a fifth of an edge (a tenth
// on the surface, where the projection bends it), halved down to 1/1000.
constexpr double kGradientStep = 1e-5;
constexpr double kFirstStep = 0.2;
constexpr double kFirstSurfaceStep = 0.1;
constexpr double kLastStep = 1e-3;

// The elements (`per` vertex indices each) around every vertex, as
// compressed rows: element indices of vertex v are of[first[v] .. first[v+1]).
void vertex_rows(const std::vector<uint32_t>& elements, size_t per, size_t num_vertices,
                 std::vector<uint32_t>& first, std::vector<uint32_t>& of) {
  first.assign(num_vertices + 1, 0);
  for (uint32_t v : elements) ++first[v + 1];
  for (size_t v = 0; v < num_vertices; ++v) first[v + 1] += first[v];
  of.resize(elements.size());
  std::vector<uint32_t> fill(first.begin(), first.end() - 1);
  for (size_t i = 0; i < elements.size(); ++i) of[fill[elements[i]]++] = uint32_t(i / per);
}

class Improver {
 public:
  Improver(TetMesh& mesh, const std::vector<VertexFreedom>& freedom, const AabbTree* tree,
           const ImproveOptions& options)
      : mesh_(mesh),
        points_(mesh.points),
        freedom_(freedom),
        tree_(tree),
        options_(options),
        nv_(mesh.num_vertices()) {
    tets_ = mesh.tets;
    const size_t nt = tets_.size() / 4;
    refs_ = mesh.tet_refs.size() == nt ? mesh.tet_refs : std::vector<int>(nt, 0);
    quality_.resize(nt);
    parallel_for(nt, threads_or_all(options_.threads), 16384, [&](size_t begin, size_t end) {
      for (size_t t = begin; t < end; ++t) {
        if ((t & 65535) == 0) poll(options_.cancel);
        quality_[t] = tet_quality(&tets_[4 * t]);
      }
    });
    dead_.assign(nt, 0);
    // Boundary triangles around each vertex, for the surface normals.
    vertex_rows(mesh.triangles, 3, nv_, tri_first_, tri_of_);
  }

  ImproveStats run() {
    ImproveStats stats;
    summary(&stats.mean_before, &stats.min_before);
    for (int round = 0; round < options_.rounds; ++round) {
      size_t flips = 0, moves = 0;
      // Every vertex is a candidate in the first sweep of each kind; later
      // sweeps look only where the previous one changed something.
      touched_.assign(nv_, 1);
      for (int pass = 0; pass < options_.flip_passes; ++pass) {
        const size_t f = flip_pass();
        flips += f;
        if (f == 0) break;
      }
      touched_.assign(nv_, 1);
      for (int pass = 0; pass < options_.smoothing_passes; ++pass) moves += smoothing_pass();
      stats.flips += flips;
      stats.moves += moves;
      if (flips == 0 && moves == 0) break;
    }
    compact();
    mesh_.tets = tets_;
    if (!mesh_.tet_refs.empty()) mesh_.tet_refs = refs_;
    summary(&stats.mean_after, &stats.min_after);
    return stats;
  }

 private:
  const double* point(uint32_t v) const { return &points_[3 * size_t(v)]; }

  double tet_quality(const uint32_t* t) const {
    return tet_radius_ratio(point(t[0]), point(t[1]), point(t[2]), point(t[3]));
  }

  bool positive(uint32_t a, uint32_t b, uint32_t c, uint32_t d) const {
    return vtm_delaunay::orient3d(point(a), point(b), point(c), point(d)) > 0;
  }

  void summary(double* mean, double* min) const {
    double sum = 0, lo = 1;
    size_t n = 0;
    for (size_t t = 0; t < quality_.size(); ++t) {
      if (dead_[t]) continue;
      sum += quality_[t];
      lo = std::min(lo, quality_[t]);
      ++n;
    }
    *mean = n ? sum / double(n) : 0;
    *min = n ? lo : 0;
  }

  // Drops the dead tets, keeping the order of the others.
  void compact() {
    size_t out = 0;
    for (size_t t = 0; t < dead_.size(); ++t) {
      if (dead_[t]) continue;
      std::copy(&tets_[4 * t], &tets_[4 * t] + 4, &tets_[4 * out]);
      quality_[out] = quality_[t];
      refs_[out] = refs_[t];
      ++out;
    }
    tets_.resize(4 * out);
    quality_.resize(out);
    refs_.resize(out);
    dead_.assign(out, 0);
  }

  // The tets of every vertex, after dropping the dead ones; only when
  // edge removals have changed the tets since the last time.
  void update_incidence() {
    if (!tets_changed_) return;
    compact();
    vertex_rows(tets_, 4, nv_, first_, incident_);
    tets_changed_ = false;
  }

  bool contains(uint32_t t, uint32_t v) const {
    const uint32_t* q = &tets_[4 * size_t(t)];
    return q[0] == v || q[1] == v || q[2] == v || q[3] == v;
  }

  void add_tet(uint32_t a, uint32_t b, uint32_t c, uint32_t d, int ref, double q) {
    tets_.insert(tets_.end(), {a, b, c, d});
    refs_.push_back(ref);
    quality_.push_back(q);
    dead_.push_back(0);
    tets_changed_ = true;
  }

  // ---- edge removal ------------------------------------------------------

  // One sweep over the interior edges between touched vertices, each lower
  // vertex first. Tets made by this sweep are not in the incidence lists; an
  // edge with a dead tet in its list is skipped (every old edge of a new tet
  // had one, and its new edges are in no list), so each decision sees the
  // mesh as it is. The vertices of the new tets are the next sweep's
  // touched ones: only their edges can have changed.
  size_t flip_pass() {
    update_incidence();
    double mean, lo;
    summary(&mean, &lo);
    const int max_ring = std::min(options_.max_ring, kRingLimit);
    std::vector<uint32_t> seen(nv_, kNoVertex);
    std::vector<uint8_t> next(nv_, 0);
    size_t flips = 0;
    uint32_t ring_tets[kRingLimit + 1];
    for (uint32_t a = 0; a < nv_; ++a) {
      if ((a & 1023) == 0) poll(options_.cancel);
      if (!touched_[a]) continue;
      for (uint32_t i = first_[a]; i < first_[a + 1]; ++i) {
        const uint32_t t = incident_[i];
        for (int k = 0; k < 4; ++k) {
          const uint32_t b = tets_[4 * size_t(t) + k];
          if (b <= a || seen[b] == a || !touched_[b]) continue;
          seen[b] = a;
          int count = 0;
          bool stale = false;
          double worst = 1;
          for (uint32_t j = first_[a]; j < first_[a + 1] && count <= max_ring; ++j) {
            const uint32_t u = incident_[j];
            if (!contains(u, b)) continue;
            stale |= dead_[u] != 0;
            worst = std::min(worst, quality_[u]);
            if (count < max_ring) ring_tets[count] = u;
            ++count;
          }
          if (stale || count < 3 || count > max_ring || worst >= kFlipCandidate) continue;
          if (!remove_edge(a, b, ring_tets, count, mean)) continue;
          ++flips;
          for (int j = 0; j < count; ++j)
            for (int m = 0; m < 4; ++m) next[tets_[4 * size_t(ring_tets[j]) + m]] = 1;
        }
      }
    }
    touched_ = std::move(next);
    return flips;
  }

  // Tries to replace the k tets around edge ab; true if it did.
  bool remove_edge(uint32_t a, uint32_t b, const uint32_t* ts, int k, double mean) {
    // The link of ab: per tet the two other vertices (x, y), ordered so that
    // (a, b, x, y) is an even permutation of the positively oriented tet.
    uint32_t link[kRingLimit][2] = {};  // (all k rows set below; zeroed for the compiler)
    const int ref = refs_[ts[0]];
    double old_score = 0, old_min = 1;
    for (int i = 0; i < k; ++i) {
      const uint32_t* q = &tets_[4 * size_t(ts[i])];
      if (refs_[ts[i]] != ref) return false;
      int pos[4], n = 2;
      for (int p = 0; p < 4; ++p) {
        if (q[p] == a)
          pos[0] = p;
        else if (q[p] == b)
          pos[1] = p;
        else
          pos[n++] = p;
      }
      int inversions = 0;
      for (int x = 0; x < 4; ++x)
        for (int y = x + 1; y < 4; ++y) inversions += pos[x] > pos[y];
      link[i][0] = q[pos[inversions % 2 == 0 ? 2 : 3]];
      link[i][1] = q[pos[inversions % 2 == 0 ? 3 : 2]];
      old_score += quality_[ts[i]] - mean;
      old_min = std::min(old_min, quality_[ts[i]]);
    }
    // Chain the link into the ring around ab; a boundary edge's link is open.
    uint32_t ring[kRingLimit + 1];
    bool used[kRingLimit] = {};
    ring[0] = link[0][0];
    ring[1] = link[0][1];
    used[0] = true;
    for (int step = 1; step < k; ++step) {
      int next = -1;
      for (int i = 0; i < k && next < 0; ++i)
        if (!used[i] && link[i][0] == ring[step]) next = i;
      if (next < 0) return false;
      used[next] = true;
      ring[step + 1] = link[next][1];
    }
    if (ring[k] != ring[0]) return false;
    for (int i = 0; i < k; ++i)
      for (int j = i + 1; j < k; ++j)
        if (ring[i] == ring[j]) return false;

    // Dynamic programme over the ring polygon: best[i][j] is the best score
    // of a triangulation of ring[i..j] (its triangles coned to a and b).
    // A triangle (i, l, j) gives the tets (r_l, r_i, r_j, a), (r_i, r_l, r_j, b).
    constexpr double kInvalid = -std::numeric_limits<double>::infinity();
    double best[kRingLimit][kRingLimit] = {};  // (rows 0..k-1 set below)
    int split[kRingLimit][kRingLimit];
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) best[i][j] = j - i < 2 ? 0.0 : kInvalid, split[i][j] = -1;
    for (int width = 2; width < k; ++width) {
      for (int i = 0; i + width < k; ++i) {
        const int j = i + width;
        for (int l = i + 1; l < j; ++l) {
          if (best[i][l] == kInvalid || best[l][j] == kInvalid) continue;
          const uint32_t ri = ring[i], rl = ring[l], rj = ring[j];
          if (!positive(rl, ri, rj, a) || !positive(ri, rl, rj, b)) continue;
          const uint32_t up[4] = {rl, ri, rj, a}, down[4] = {ri, rl, rj, b};
          const double q1 = tet_quality(up), q2 = tet_quality(down);
          if (q1 < old_min || q2 < old_min) continue;
          const double score = q1 + q2 - 2 * mean + best[i][l] + best[l][j];
          if (score > best[i][j]) best[i][j] = score, split[i][j] = l;
        }
      }
    }
    if (!(best[0][k - 1] > old_score + 1e-12)) return false;

    for (int i = 0; i < k; ++i) dead_[ts[i]] = 1;
    int stack[2 * kRingLimit][2], top = 0;
    stack[top][0] = 0, stack[top][1] = k - 1, ++top;
    while (top > 0) {
      --top;
      const int i = stack[top][0], j = stack[top][1];
      if (j - i < 2) continue;
      const int l = split[i][j];
      const uint32_t ri = ring[i], rl = ring[l], rj = ring[j];
      const uint32_t up[4] = {rl, ri, rj, a}, down[4] = {ri, rl, rj, b};
      add_tet(rl, ri, rj, a, ref, tet_quality(up));
      add_tet(ri, rl, rj, b, ref, tet_quality(down));
      stack[top][0] = i, stack[top][1] = l, ++top;
      stack[top][0] = l, stack[top][1] = j, ++top;
    }
    return true;
  }

  // ---- smoothing ---------------------------------------------------------

  // Colours the free vertices so that no two of a colour share a tet:
  // greedily in index order, each the smallest colour none of its smaller
  // neighbours has. The vertices of one colour then move independently,
  // each reading only vertices of other colours and writing only its own
  // point and the radius ratios of its own tets. Into colour_first_ /
  // by_colour_: the vertices of colour c, in index order, are
  // by_colour_[colour_first_[c] .. colour_first_[c + 1]).
  void colour_free_vertices() {
    constexpr uint32_t kNoColour = kNoVertex;
    std::vector<uint32_t> colour(nv_, kNoColour), used;
    uint32_t colours = 0;
    for (uint32_t v = 0; v < nv_; ++v) {
      if (freedom_[v] == VertexFreedom::fixed || first_[v] == first_[v + 1]) continue;
      for (uint32_t i = first_[v]; i < first_[v + 1]; ++i)
        for (int m = 0; m < 4; ++m) {
          const uint32_t c = colour[tets_[4 * size_t(incident_[i]) + m]];
          if (c != kNoColour) used[c] = v;
        }
      uint32_t c = 0;
      while (c < colours && used[c] == v) ++c;
      if (c == colours) used.push_back(kNoVertex), ++colours;
      colour[v] = c;
    }
    colour_first_.assign(colours + 1, 0);
    for (uint32_t v = 0; v < nv_; ++v)
      if (colour[v] != kNoColour) ++colour_first_[colour[v] + 1];
    for (uint32_t c = 0; c < colours; ++c) colour_first_[c + 1] += colour_first_[c];
    by_colour_.resize(colour_first_[colours]);
    std::vector<uint32_t> fill(colour_first_.begin(), colour_first_.end() - 1);
    for (uint32_t v = 0; v < nv_; ++v)
      if (colour[v] != kNoColour) by_colour_[fill[colour[v]]++] = v;
  }

  // One sweep over the touched free vertices, colour by colour (on all
  // threads; the same moves on any count). A vertex that moves touches its
  // tets' vertices for the next sweep: only their stars have changed.
  size_t smoothing_pass() {
    const bool recolour = tets_changed_ || colour_first_.empty();
    update_incidence();
    if (recolour) colour_free_vertices();
    std::vector<uint8_t> moved(nv_, 0);
    const unsigned threads = threads_or_all(options_.threads);
    for (size_t c = 0; c + 1 < colour_first_.size(); ++c) {
      const uint32_t* members = by_colour_.data() + colour_first_[c];
      const size_t count = colour_first_[c + 1] - colour_first_[c];
      parallel_for(count, threads, 512, [&](size_t begin, size_t end) {
        std::vector<double> scratch;
        for (size_t i = begin; i < end; ++i) {
          if ((i & 1023) == 0) poll(options_.cancel);
          const uint32_t v = members[i];
          if (touched_[v]) moved[v] = smooth_vertex(v, scratch);
        }
      });
    }
    std::vector<uint8_t> next(nv_, 0);
    size_t moves = 0;
    for (uint32_t v = 0; v < nv_; ++v) {
      if (!moved[v]) continue;
      ++moves;
      for (uint32_t i = first_[v]; i < first_[v + 1]; ++i)
        for (int m = 0; m < 4; ++m) next[tets_[4 * size_t(incident_[i]) + m]] = 1;
    }
    touched_ = std::move(next);
    return moves;
  }

  // The sum and the minimum of the radius ratios of v's tets as the points
  // stand, each kept in star_rr; false if one of them is not positively
  // oriented.
  bool star_quality(uint32_t v, double* sum, double* min, std::vector<double>& star_rr) const {
    *sum = 0;
    *min = 1;
    star_rr.clear();
    for (uint32_t i = first_[v]; i < first_[v + 1]; ++i) {
      const uint32_t* q = &tets_[4 * size_t(incident_[i])];
      if (!positive(q[0], q[1], q[2], q[3])) return false;
      const double r = tet_quality(q);
      star_rr.push_back(r);
      *sum += r;
      *min = std::min(*min, r);
    }
    return true;
  }

  // The sum of the radius ratios of v's tets with v at p (no orientation test).
  double star_sum_at(uint32_t v, const double* p) {
    double* x = &points_[3 * size_t(v)];
    const double keep[3] = {x[0], x[1], x[2]};
    std::copy(p, p + 3, x);
    double sum = 0;
    for (uint32_t i = first_[v]; i < first_[v + 1]; ++i)
      sum += tet_quality(&tets_[4 * size_t(incident_[i])]);
    std::copy(keep, keep + 3, x);
    return sum;
  }

  // star_rr: scratch, the radius ratios of a trial position's tets.
  bool smooth_vertex(uint32_t v, std::vector<double>& star_rr) {
    double* x = &points_[3 * size_t(v)];
    const double start[3] = {x[0], x[1], x[2]};
    double sum0 = 0, min0 = 1;
    for (uint32_t i = first_[v]; i < first_[v + 1]; ++i) {
      sum0 += quality_[incident_[i]];
      min0 = std::min(min0, quality_[incident_[i]]);
    }
    const double edge =
        mean_star_edge(points_, tets_, incident_.data() + first_[v], first_[v + 1] - first_[v], v);
    if (edge == 0) return false;

    // Forward differences: the sum at the start is known.
    double g[3];
    const double h = kGradientStep * edge;
    for (int k = 0; k < 3; ++k) {
      double p[3] = {start[0], start[1], start[2]};
      p[k] = start[k] + h;
      g[k] = (star_sum_at(v, p) - sum0) / h;
    }
    const bool on_surface = freedom_[v] == VertexFreedom::on_surface;
    if (on_surface) {
      double n[3] = {0, 0, 0};
      for (uint32_t i = tri_first_[v]; i < tri_first_[v + 1]; ++i) {
        const uint32_t* f = &mesh_.triangles[3 * size_t(tri_of_[i])];
        const double *p0 = point(f[0]), *p1 = point(f[1]), *p2 = point(f[2]);
        const double u[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
        const double w[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
        n[0] += u[1] * w[2] - u[2] * w[1];
        n[1] += u[2] * w[0] - u[0] * w[2];
        n[2] += u[0] * w[1] - u[1] * w[0];
      }
      const double nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
      if (!(nn > 0) || tree_ == nullptr) return false;
      const double gn = (g[0] * n[0] + g[1] * n[1] + g[2] * n[2]) / nn;
      for (int k = 0; k < 3; ++k) g[k] -= gn * n[k];
    }
    const double length = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    if (!(length > 0) || !std::isfinite(length)) return false;

    for (double step = (on_surface ? kFirstSurfaceStep : kFirstStep) * edge;
         step > kLastStep * edge; step *= 0.5) {
      for (int k = 0; k < 3; ++k) x[k] = start[k] + step * g[k] / length;
      if (on_surface) {
        const AabbTree::Closest c = tree_->closest(x);
        if (c.triangle == AabbTree::kNone) break;
        std::copy(c.point, c.point + 3, x);
      }
      double sum, min;
      if (star_quality(v, &sum, &min, star_rr) && sum > sum0 && min >= min0) {
        for (uint32_t i = first_[v]; i < first_[v + 1]; ++i)
          quality_[incident_[i]] = star_rr[i - first_[v]];
        return true;
      }
    }
    std::copy(start, start + 3, x);
    return false;
  }

  TetMesh& mesh_;
  std::vector<double>& points_;
  const std::vector<VertexFreedom>& freedom_;
  const AabbTree* tree_;
  const ImproveOptions& options_;
  const size_t nv_;
  std::vector<uint32_t> tets_;
  std::vector<int> refs_;
  std::vector<double> quality_;
  std::vector<uint8_t> dead_;
  std::vector<uint8_t> touched_;                    // per vertex: a candidate of the next sweep
  std::vector<uint32_t> first_, incident_;          // vertex -> live tets
  std::vector<uint32_t> colour_first_, by_colour_;  // free vertices by colour
  bool tets_changed_ = true;                        // first_ / incident_ out of date
  std::vector<uint32_t> tri_first_, tri_of_;        // vertex -> boundary triangles
};

}  // namespace improve_detail

double mean_star_edge(const std::vector<double>& points, const std::vector<uint32_t>& tets,
                      const uint32_t* incident, size_t count, uint32_t v) {
  const double* x = &points[3 * size_t(v)];
  double edge = 0;
  int edges = 0;
  for (size_t i = 0; i < count; ++i)
    for (int k = 0; k < 4; ++k) {
      const double* y = &points[3 * size_t(tets[4 * size_t(incident[i]) + size_t(k)])];
      const double d2 = (x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) +
                        (x[2] - y[2]) * (x[2] - y[2]);
      if (d2 > 0) edge += std::sqrt(d2), ++edges;
    }
  return edges > 0 ? edge / edges : 0.0;
}

ImproveStats improve_mesh(TetMesh& mesh, const std::vector<VertexFreedom>& freedom,
                          const AabbTree* tree, const ImproveOptions& options) {
  using namespace improve_detail;
  if (freedom.size() != mesh.num_vertices())
    throw Error(Error::Code::Internal, "improve_mesh: one freedom per vertex expected");
  return Improver(mesh, freedom, tree, options).run();
}

}  // namespace vtm
