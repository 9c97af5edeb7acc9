// Compiled as part of vtm.cpp. The ODT / CCVT minimisation loop (§3.5).
#include "odt_state.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <thread>

#include "../domain/inside.h"
#include "../util/kdtree.h"
#include "../util/parallel.h"
#include "../report/quality.h"

namespace vtm {

namespace odt_detail {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Weighted sums of positions per vertex: x, y, z, weight.
void accumulate(double* acc, const double* p, double w) {
  acc[0] += w * p[0];
  acc[1] += w * p[1];
  acc[2] += w * p[2];
  acc[3] += w;
}

// The volume, circumcenter and longest squared edge of a tet.
double tet_geometry(const double* a, const double* b, const double* c, const double* d,
                    double center[3], double* longest2) {
  const double six_volume = vtm_delaunay::circumcenter(a, b, c, d, center);
  const double* p[4] = {a, b, c, d};
  double m = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      double d2 = 0;
      for (int k = 0; k < 3; ++k) d2 += (p[i][k] - p[j][k]) * (p[i][k] - p[j][k]);
      m = std::max(m, d2);
    }
  *longest2 = m;
  return six_volume / 6;
}

double distance2(const double* a, const double* b) {
  return (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
         (a[2] - b[2]) * (a[2] - b[2]);
}

// The centroid g of tet q.
void tet_centroid(const double* points, const std::array<uint32_t, 4>& q, double g[3]) {
  const double *a = points + 3 * size_t(q[0]), *b = points + 3 * size_t(q[1]),
               *c = points + 3 * size_t(q[2]), *d = points + 3 * size_t(q[3]);
  for (int k = 0; k < 3; ++k) g[k] = 0.25 * (a[k] + b[k] + c[k] + d[k]);
}

// sqrt(3) / 2: the area of the hexagonal Voronoi cell of a triangular
// lattice of edge 1.
constexpr double kHexCell = 0.8660254037844386;

// The vertex nearest to p, by greedy descent in the Delaunay graph from v:
// on a Delaunay graph a vertex with no neighbour closer to p is the nearest
// vertex. Ties are broken by the smaller index, so the answer does not
// depend on the starting vertex.
uint32_t walk_to_nearest(const VertexGraph& g, const double* points, const double* p, uint32_t v,
                         double* second2 = nullptr) {
  double dv = distance2(points + 3 * size_t(v), p);
  for (;;) {
    uint32_t best = v;
    double db = dv, other = INFINITY;  // other: the nearest of v's neighbours
    for (uint32_t i = g.start[v]; i < g.start[v + 1]; ++i) {
      const uint32_t u = g.adj[i];
      const double du = distance2(points + 3 * size_t(u), p);
      other = std::min(other, du);
      if (du < db || (du == db && u < best)) {
        best = u;
        db = du;
      }
    }
    if (best == v) {
      // The second nearest vertex is a Delaunay neighbour of the nearest.
      if (second2) *second2 = other;
      return v;
    }
    v = best;
    dv = db;
  }
}

// The point nearest to q on the (up to 3) crease edges listed in e.
void project_on_segments(const double* q, const uint32_t* e, const std::vector<double>& segments,
                         double* out) {
  double best = INFINITY;
  for (int k = 0; k < 3 && e[k] != vtm_delaunay::kNone; ++k) {
    const double* a = &segments[6 * size_t(e[k])];
    const double* b = a + 3;
    double ab[3], aq[3], l2 = 0, t = 0;
    for (int i = 0; i < 3; ++i) {
      ab[i] = b[i] - a[i];
      aq[i] = q[i] - a[i];
      l2 += ab[i] * ab[i];
      t += ab[i] * aq[i];
    }
    t = l2 > 0 ? std::min(1.0, std::max(0.0, t / l2)) : 0.0;
    double c[3];
    for (int i = 0; i < 3; ++i) c[i] = a[i] + t * ab[i];
    const double d = distance2(c, q);
    if (d < best) {
      best = d;
      std::copy(c, c + 3, out);
    }
  }
}

// The samples of a vertex face one way when their mean normal is at least
// this long (1 for a flat patch; 0.7 allows 45 degrees of curvature).
constexpr double kOneSided = 0.7;

// A tet with an edge longer than this many target edge lengths is not a tet
// of a good interior: whether it is inside is tested (see the per-tet pass).
constexpr double kLongTetEdges = 2.5;

// Boundary balancing (see OdtOptions): which boundary vertices to move and
// where. Returns pairs (vertex, destination tet), the vertices with the
// smallest restricted Voronoi areas first, each sent to the centroid of a
// distinct interior tet, the largest (volume / mu^3) first, whose centroid
// lies at least half an edge inside the domain.
std::vector<uint32_t> plan_balance(const vtm_delaunay::Delaunay& dt,
                                   const std::vector<double>& points,
                                   const std::vector<double>& area,
                                   const std::vector<double>& crease,
                                   const std::vector<int32_t>& pin, const SizingFunction& mu,
                                   const AabbTree& tree, const OdtOptions& options) {
  const size_t n = points.size() / 3;
  // The area of the hexagonal Voronoi cell of a triangular lattice of edge
  // edge_scale (in units of mu^2).
  const double cell = kHexCell * options.edge_scale * options.edge_scale;
  double total = 0;
  std::vector<uint32_t> candidates;
  size_t boundary = 0;
  for (size_t v = 0; v < n; ++v) {
    if (area[v] <= 0) continue;
    total += area[v];
    ++boundary;
    if (pin[v] < 0 && crease[4 * v + 3] == 0) candidates.push_back(uint32_t(v));
  }
  const double want = options.balance_factor * total / cell;
  if (!(double(boundary) > want * 1.01)) return {};
  size_t excess = std::min(candidates.size(), size_t(double(boundary) - want));
  // Not more than a tenth at once: the boundary re-spreads between rounds.
  excess = std::min(excess, boundary / 10 + 1);
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](uint32_t a, uint32_t b) { return area[a] < area[b]; });

  // Destination tets: the largest relative volumes, deep enough inside.
  std::vector<std::pair<double, uint32_t>> tets;
  const uint32_t slots = uint32_t(dt.num_tet_slots());
  for (uint32_t t = 0; t < slots; ++t) {
    if (!dt.is_finite(t)) continue;
    const auto q = dt.tet_vertices(t);
    bool touches_moved = false;
    for (uint32_t v : q) touches_moved |= area[v] > 0;
    if (touches_moved) continue;  // only tets of interior vertices
    double g[3];
    tet_centroid(points.data(), q, g);
    double c[3], longest2;
    const double volume =
        std::abs(tet_geometry(&points[3 * size_t(q[0])], &points[3 * size_t(q[1])],
                              &points[3 * size_t(q[2])], &points[3 * size_t(q[3])], c, &longest2));
    const double m = mu(g);
    tets.emplace_back(volume / (m * m * m), t);
  }
  std::stable_sort(tets.begin(), tets.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<uint32_t> plan;
  size_t next_tet = 0;
  for (size_t i = 0; i < excess && next_tet < tets.size(); ++i) {
    while (next_tet < tets.size()) {
      const uint32_t t = tets[next_tet++].second;
      const auto q = dt.tet_vertices(t);
      double g[3];
      tet_centroid(points.data(), q, g);
      const double half_edge = 0.5 * options.edge_scale * mu(g);
      if (!inside(tree, g) || tree.distance(g) < half_edge) continue;
      plan.push_back(candidates[i]);
      plan.push_back(t);
      break;
    }
  }
  return plan;
}

// Teleportation (see OdtOptions): pairs (vertex, destination tet). The
// interior vertices with the smallest cells relative to mu (cell[v], the sum
// of the weights |T| / mu^3 of its tets), smallest first, go to the interior
// tets of worst radius ratio below options.teleport_ratio, worst first; no
// vertex of a destination moves, and each destination gets one vertex.
std::vector<uint32_t> plan_teleport(const vtm_delaunay::Delaunay& dt,
                                    const std::vector<double>& cell,
                                    const std::vector<uint8_t>& is_boundary,
                                    const std::vector<double>& tet_rr,
                                    const std::vector<uint8_t>& tet_class,
                                    const OdtOptions& options) {
  const size_t n = cell.size();
  std::vector<std::pair<double, uint32_t>> bad;
  const uint32_t slots = uint32_t(dt.num_tet_slots());
  for (uint32_t t = 0; t < slots; ++t)
    if (dt.is_finite(t) && tet_class[t] == kInteriorTet && tet_rr[t] < options.teleport_ratio)
      bad.emplace_back(tet_rr[t], t);
  if (bad.empty()) return {};
  std::sort(bad.begin(), bad.end());  // by ratio, then slot
  std::vector<uint32_t> sources;
  for (size_t v = 0; v < n; ++v)
    if (!is_boundary[v] && cell[v] > 0) sources.push_back(uint32_t(v));
  std::stable_sort(sources.begin(), sources.end(),
                   [&](uint32_t a, uint32_t b) { return cell[a] < cell[b]; });
  const size_t most = std::max<size_t>(1, n / 1000);
  std::vector<uint8_t> blocked(n, 0);  // 1: vertex of a destination, 2: moving
  std::vector<uint32_t> plan;
  size_t next = 0;
  for (const auto& [ratio, t] : bad) {
    if (plan.size() / 2 >= most) break;
    const auto q = dt.tet_vertices(t);
    bool usable = true;
    for (uint32_t v : q) usable &= blocked[v] != 2;
    if (!usable) continue;
    for (uint32_t v : q) blocked[v] = 1;
    while (next < sources.size() && blocked[sources[next]]) ++next;
    if (next == sources.size()) break;
    blocked[sources[next]] = 2;
    plan.push_back(sources[next]);
    plan.push_back(t);
  }
  return plan;
}

// ---------------------------------------------------------------------------
// The state of a run (vtm/optimise/odt_state.h) and the phases of an iteration, in
// their order. An iteration of §3.5 alternates the two halves of the
// minimisation: for fixed vertices the Delaunay triangulation minimises the
// ODT energy (§2.2), and for a fixed triangulation each vertex moves to its
// optimal position: an interior vertex by Eq. 8, a boundary vertex to the
// centroid of its part of the boundary (the CCVT). Every parallel pass lets
// each index write its own slots and sums in index order afterwards, so the
// result does not depend on the thread count (see parallel.h).

OdtState::OdtState(std::vector<double>& points, const OdtBoundary& boundary,
                   const SizingFunction& mu, const OdtOptions& options, vtm_delaunay::Delaunay& dt,
                   std::vector<uint8_t>* kinds, const std::vector<uint32_t>* given_owners)
    : points(points),
      boundary(boundary),
      mu(mu),
      options(options),
      dt(dt),
      kinds(kinds),
      n(points.size() / 3),
      blend(options.boundary_odt > 0),
      balance_last(int(options.balance_until * options.max_iterations)),
      teleport_last(int(options.teleport_until * options.max_iterations)),
      edge_unit(options.edge_scale > 0 ? options.edge_scale : 1.0),
      threads(threads_or_all(options.threads)),
      // A user's sizing function need not be thread-safe: it is called from
      // one thread (see OdtOptions::mu_thread_safe).
      mu_threads(options.mu_thread_safe ? threads : 1),
      start_owners(given_owners && given_owners->size() == boundary.surface_weights.size() +
                                                               boundary.crease_weights.size()),
      owner(boundary.surface_weights.size() + boundary.crease_weights.size(), 0),
      slack(owner.size(), -1.0f),
      corner_owner(boundary.corners.size() / 3, 0),
      surface(4 * n),
      crease(4 * n),
      interior(4 * n),
      inner(4 * n),
      area(n),
      normal_sum(boundary.surface_normals.empty() ? 0 : 3 * n),
      crease_edge(3 * n),
      pin(n, -1),
      is_boundary(n, 0),
      seed(n),
      active(n),
      next(3 * n),
      move(n),
      step(n),
      near_step(n),
      safe2(n) {
  if (start_owners)
    for (size_t i = 0; i < owner.size(); ++i)
      owner[i] = std::min<uint32_t>((*given_owners)[i], uint32_t(n - 1));
}

// A vertex whose samples face opposite ways (both sides of a part thinner
// than an edge) is left at its CCVT centroid: projecting it onto the
// surface would flip it from side to side.
bool OdtState::one_sided(size_t v) const {
  if (normal_sum.empty()) return true;
  const double* m = &normal_sum[3 * v];
  return std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]) >= kOneSided * area[v];
}

// Selective: a vertex away from every bad tet stays (a pinned one is always
// placed: its corner may have changed hands).
bool OdtState::updates(size_t v) const { return !selective || active[v] || pin[v] >= 0; }

bool OdtState::next_to_boundary(size_t v) const {
  for (uint32_t i = graph.start[v]; i < graph.start[v + 1]; ++i)
    if (is_boundary[graph.adj[i]]) return true;
  return false;
}

// An iteration's switches, all from its number: balancing every
// balance_every iterations up to balance_last, teleportation every
// teleport_every after it up to teleport_last, over-relaxation for the
// first over_relaxation_until.
OdtIteration begin_iteration(OdtState& s, int iteration) {
  const OdtOptions& o = s.options;
  s.iteration = iteration;
  s.balance_now = o.edge_scale > 0 && o.balance_every > 0 && iteration % o.balance_every == 0 &&
                  iteration <= s.balance_last;
  s.teleport_now = o.teleport_every > 0 && iteration > s.balance_last &&
                   iteration % o.teleport_every == 0 && iteration <= s.teleport_last;
  s.need_rr = s.selective || s.teleport_now;
  s.relax = o.over_relaxation != 1.0 && iteration <= o.over_relaxation_until * o.max_iterations;
  OdtIteration it;
  it.selective = s.selective;
  it.balancing_over = iteration > s.balance_last;
  return it;
}

// The connectivity half (§2.2): for fixed vertices the Delaunay
// triangulation has the least ODT energy. Built at the first iteration,
// rebuilt at the others, unless built during the last moves.
void triangulate(OdtState& s, OdtIteration& it) {
  const auto t0 = std::chrono::steady_clock::now();
  if (s.iteration == 1) {
    vtm_delaunay::Options o;
    o.threads = s.threads;  // the same tets on any count
    s.dt.build(s.points.data(), s.n, o);
    it.seconds_delaunay = seconds_since(t0);
  } else if (!s.rebuilt) {
    s.dt.rebuild(s.points.data());
    it.seconds_delaunay = seconds_since(t0);
  } else {
    it.seconds_delaunay = s.next_delaunay_seconds;
  }
}

// The largest move around each vertex at the last iteration (its own and
// its new Delaunay neighbours', relocations included): it bounds how fast
// the lead of a sample's owner over the second nearest vertex can shrink
// (see assign_sample_owners). Rounded up, as the slack is rounded down.
// Also each vertex's safe radius, squared: half the distance to its nearest
// neighbour (the nearest of all vertices is a Delaunay neighbour). A sample
// that near a vertex is nearer to it than to any other (triangle
// inequality): it is still the sample's owner, exactly, with no walk.
// Each vertex writes its own slots: on all threads.
void bound_nearby_moves(OdtState& s) {
  const double* x = s.points.data();
  parallel_for(s.n, s.threads, 8192, [&](size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v) {
      float m = float(s.step[v]);
      double nearest2 = INFINITY;
      for (uint32_t i = s.graph.start[v]; i < s.graph.start[v + 1]; ++i) {
        const uint32_t u = s.graph.adj[i];
        m = std::max(m, float(s.step[u]));
        nearest2 = std::min(nearest2, distance2(x + 3 * v, x + 3 * size_t(u)));
      }
      s.near_step[v] = m * (1 + 1e-6f);
      s.safe2[v] = 0.25 * nearest2 * (1 - 1e-9);  // below the rounding of the distances
    }
  });
}

// Quadrature sample i: the surface samples, then the crease samples.
const double* sample_point(const OdtBoundary& b, size_t i) {
  const size_t ns = b.surface_weights.size();
  return i < ns ? &b.surface_points[3 * i] : &b.crease_points[3 * (i - ns)];
}

// Walks sample i (at p) to its nearest vertex, unless its slack says its
// owner cannot have changed, or it lies within its owner's safe radius;
// the slack is then half the owner's lead over the second nearest vertex.
// Returns whether it walked.
bool update_owner(OdtState& s, size_t i, const double* p) {
  if (s.iteration > 1) {
    const uint32_t o = s.owner[i];
    if (s.slack[i] > 0) {
      s.slack[i] -= s.near_step[o];
      if (s.slack[i] > 0) return false;
    }
    // Kept without a walk, the slack is left as it is: a lower bound still.
    if (distance2(&s.points[3 * size_t(o)], p) < s.safe2[o]) return false;
  }
  double second2 = INFINITY;
  s.owner[i] = walk_to_nearest(s.graph, s.points.data(), p, s.owner[i], &second2);
  const double first = std::sqrt(distance2(&s.points[3 * size_t(s.owner[i])], p));
  // Rounded down, so float storage never overstates the slack.
  s.slack[i] =
      std::isfinite(second2) ? float(0.5 * (std::sqrt(second2) - first) * (1 - 1e-6)) : -1.0f;
  return true;
}

// The CCVT's cells (§3.5): the Voronoi cell of a vertex restricted to the
// boundary is, by quadrature, the samples whose nearest vertex it is. The
// first iteration finds them with a kd-tree (or walks from the owners
// given, e.g. those of the last refinement stage: its vertices are still
// there, same numbers); later ones walk from the last owner in the Delaunay
// graph, as vertices move little between iterations. A sample whose owner
// led the second nearest vertex by more than twice the moves made since is
// still its owner: no walk (slack = half that lead, less at each iteration
// the largest move near the owner); so is one within its owner's safe
// radius (see bound_nearby_moves), the more so as the vertices settle
// (bunny00 at 49K: 0.5M walks per iteration instead of 1.2M of its 1.34M
// samples, and 0.23M instead of 0.52M at the last). A vertex that jumps (between boundary
// and interior, or relocated) thus makes the samples of its new neighbours
// and its own walk. (A sample that a vertex farther away takes keeps its
// old owner until its slack runs out: a rare, bounded error of the
// quadrature, not of the mesh.)
void assign_sample_owners(OdtState& s, OdtIteration& it) {
  const bool use_tree = s.iteration == 1 && !s.start_owners;
  PointTree tree(s.points.data(), use_tree ? s.n : 0);
  const size_t samples = s.owner.size();
  std::atomic<size_t> walks{0};
  parallel_for(samples, s.threads, 32768, [&](size_t begin, size_t end) {
    // One atomic add per chunk: a counter shared by the threads and bumped
    // at every walk cost as much as the walks themselves.
    size_t chunk_walks = 0;
    for (size_t i = begin; i < end; ++i) {
      if ((i & 16383) == 0) poll(s.options.cancel);
      const double* p = sample_point(s.boundary, i);
      if (use_tree) {
        s.owner[i] = tree.nearest(p);
        s.slack[i] = -1;
      } else {
        chunk_walks += update_owner(s, i, p);
      }
    }
    walks.fetch_add(chunk_walks, std::memory_order_relaxed);
  });
  it.walks = use_tree ? samples : walks.load();
}

// The surface samples of the vertices in [lo, hi), added to their sums:
// the position with its weight (ds / mu^4), the area (ds / mu^2) and the
// area times the triangle's normal.
void add_surface_samples(OdtState& s, size_t lo, size_t hi) {
  const OdtBoundary& b = s.boundary;
  for (size_t i = 0; i < b.surface_weights.size(); ++i) {
    const size_t v = s.owner[i];
    if (v < lo || v >= hi) continue;
    accumulate(&s.surface[4 * v], &b.surface_points[3 * i], b.surface_weights[i]);
    s.area[v] += b.surface_areas[i];
    if (!b.surface_normals.empty())
      for (int k = 0; k < 3; ++k)
        s.normal_sum[3 * v + size_t(k)] +=
            b.surface_areas[i] * b.surface_normals[3 * i + size_t(k)];
  }
}

// The crease samples likewise (weight dl / mu^3), and up to 3 distinct
// crease edges per vertex, to project it on.
void add_crease_samples(OdtState& s, size_t lo, size_t hi) {
  const OdtBoundary& b = s.boundary;
  const size_t ns = b.surface_weights.size();
  for (size_t i = 0; i < b.crease_weights.size(); ++i) {
    const size_t v = s.owner[ns + i];
    if (v < lo || v >= hi) continue;
    accumulate(&s.crease[4 * v], &b.crease_points[3 * i], b.crease_weights[i]);
    if (b.crease_elements.empty()) continue;
    uint32_t* e = &s.crease_edge[3 * v];
    const uint32_t x = b.crease_elements[i];
    for (int k = 0; k < 3; ++k) {
      if (e[k] == x) break;
      if (e[k] == vtm_delaunay::kNone) {
        e[k] = x;
        break;
      }
    }
  }
}

// The CCVT sums (§3.5): each vertex accumulates its samples' weights times
// their positions; sum / weight is the centroid of its restricted Voronoi
// cell, where the paper moves a boundary vertex. Each part of the vertices
// on its own thread, each vertex adding its samples in sample order.
void sum_boundary_samples(OdtState& s) {
  std::fill(s.surface.begin(), s.surface.end(), 0.0);
  std::fill(s.crease.begin(), s.crease.end(), 0.0);
  std::fill(s.area.begin(), s.area.end(), 0.0);
  std::fill(s.normal_sum.begin(), s.normal_sum.end(), 0.0);
  std::fill(s.crease_edge.begin(), s.crease_edge.end(), vtm_delaunay::kNone);
  parallel_ranges(s.n, s.threads, 4096, [&](size_t, size_t lo, size_t hi) {
    add_surface_samples(s, lo, hi);
    add_crease_samples(s, lo, hi);
  });
}

// The capture threshold (see OdtOptions::capture_area): from the second
// iteration on, an interior vertex whose surface samples cover less than
// capture_area hexagonal cells of the lattice of edge edge_scale (areas in
// units of mu^2) stays interior: its samples are left out of this
// iteration's CCVT. Crease samples always capture.
void refuse_small_captures(OdtState& s, OdtIteration& it) {
  const OdtOptions& o = s.options;
  if (!(o.capture_area > 0 && o.edge_scale > 0 && s.iteration > 1)) return;
  const double least = o.capture_area * kHexCell * o.edge_scale * o.edge_scale;
  for (size_t v = 0; v < s.n; ++v) {
    if (s.is_boundary[v] || s.surface[4 * v + 3] == 0 || s.crease[4 * v + 3] > 0 ||
        s.area[v] >= least)
      continue;
    std::fill(&s.surface[4 * v], &s.surface[4 * v] + 4, 0.0);
    s.area[v] = 0;
    if (!s.normal_sum.empty()) std::fill(&s.normal_sum[3 * v], &s.normal_sum[3 * v] + 3, 0.0);
    ++it.refused;
  }
}

// The Delaunay neighbour of v nearest to p that no corner holds (kNone if
// all are held).
uint32_t nearest_free_neighbour(const OdtState& s, uint32_t v, const double* p) {
  uint32_t chosen = vtm_delaunay::kNone;
  double best = INFINITY;
  for (uint32_t i = s.graph.start[v]; i < s.graph.start[v + 1]; ++i) {
    const uint32_t u = s.graph.adj[i];
    const double d = distance2(&s.points[3 * size_t(u)], p);
    if (s.pin[u] < 0 && d < best) {
      best = d;
      chosen = u;
    }
  }
  return chosen;
}

// Corners: a corner sample has infinite weight in the CCVT, so it pins its
// nearest vertex onto itself. Two corners never share a vertex: the second
// takes the nearest free neighbour of the first's vertex.
void pin_corners(OdtState& s, OdtIteration& it) {
  std::fill(s.pin.begin(), s.pin.end(), -1);
  for (size_t c = 0; c < s.corner_owner.size(); ++c) {
    const double* p = &s.boundary.corners[3 * c];
    uint32_t& v = s.corner_owner[c];
    v = walk_to_nearest(s.graph, s.points.data(), p, v);
    const uint32_t chosen = s.pin[v] < 0 ? v : nearest_free_neighbour(s, v, p);
    if (chosen == vtm_delaunay::kNone) continue;
    s.pin[chosen] = int32_t(c);
    ++it.pinned;
  }
}

// The boundary vertices of this iteration: those with samples left or a
// corner (§3.5: "the vertices with a non-zero quadrature sum").
void mark_boundary_vertices(OdtState& s, OdtIteration& it) {
  for (size_t v = 0; v < s.n; ++v) {
    const bool b = s.surface[4 * v + 3] > 0 || s.crease[4 * v + 3] > 0 || s.pin[v] >= 0;
    it.captured += s.iteration > 1 && b && !s.is_boundary[v];
    it.boundary += b;
    s.is_boundary[v] = b;
  }
}

// The boundary half of §3.5: which vertices are boundary vertices this
// iteration (those whose restricted Voronoi cells hold samples, and the
// corners' vertices), and their CCVT sums.
void boundary_quadrature(OdtState& s, OdtIteration& it) {
  s.graph.build(s.dt, s.threads);
  bound_nearby_moves(s);
  assign_sample_owners(s, it);
  sum_boundary_samples(s);
  refuse_small_captures(s, it);
  pin_corners(s, it);
  mark_boundary_vertices(s, it);
}

void clamp_circumcenter(const double g[3], double longest2, double center[3]) {
  double off2 = 0;
  for (int k = 0; k < 3; ++k) off2 += (center[k] - g[k]) * (center[k] - g[k]);
  if (off2 <= longest2) return;  // not taken by a NaN from a flat tet either
  const double f = std::isfinite(off2) && off2 > 0 ? std::sqrt(longest2 / off2) : 0.0;
  for (int k = 0; k < 3; ++k) center[k] = g[k] + f * (center[k] - g[k]);
}

// Whether tet t (vertices v, centroid g, longest squared edge longest2,
// m = mu(g)) is inside, for the blend and the tricks. Inside tets are those
// whose centroid is inside the domain. A tet with an interior vertex is
// taken to be inside without the test, unless it is long (an edge over
// kLongTetEdges target edges): at a concavity the star of an interior
// vertex of the first layer can reach across the outside, and one such tet,
// with its large volume, pulled boundary vertices tens of edges away
// (bunny00 at 2e5 vertices and more).
void classify_tet(OdtState& s, size_t t, const std::array<uint32_t, 4>& v, const double* g,
                  double longest2, double m) {
  int on_boundary = 0;
  for (int k = 0; k < 4; ++k) on_boundary += s.is_boundary[v[k]];
  const double long_edge = kLongTetEdges * s.edge_unit * m;
  const bool in =
      (on_boundary < 4 && longest2 <= long_edge * long_edge) || inside(*s.boundary.tree, g);
  s.tet_inside[t] = s.blend && on_boundary > 0 && in;
  if (!s.need_rr) return;
  s.tet_class[t] = on_boundary == 0  ? kInteriorTet
                   : on_boundary < 4 ? kMixedTet
                   : in              ? kCapTet
                                     : kOutsideTet;
  const double* p = s.points.data();
  s.tet_rr[t] = tet_radius_ratio(p + 3 * size_t(v[0]), p + 3 * size_t(v[1]), p + 3 * size_t(v[2]),
                                 p + 3 * size_t(v[3]));
}

// The terms of Eq. 8 for tet slot t: its circumcenter c (clamped) and its
// weight |T| / mu^3(g), mu taken once at the centroid g (0 for a slot that
// is no finite tet).
void tet_terms(OdtState& s, size_t t) {
  s.tet_weight[t] = 0;
  if (!s.dt.is_finite(uint32_t(t))) return;
  const auto v = s.dt.tet_vertices(uint32_t(t));
  const double* p = s.points.data();
  double* center = &s.tet_center[3 * t];
  double longest2;
  const double volume = tet_geometry(p + 3 * size_t(v[0]), p + 3 * size_t(v[1]),
                                     p + 3 * size_t(v[2]), p + 3 * size_t(v[3]), center, &longest2);
  double g[3];
  tet_centroid(p, v, g);
  clamp_circumcenter(g, longest2, center);
  const double m = s.mu(g);
  s.tet_weight[t] = volume / (m * m * m);
  s.tet_inside[t] = 0;
  if (s.blend || s.need_rr) classify_tet(s, t, v, g, longest2, m);
}

// Per tet, in parallel: the terms of Eq. 8, and whether it counts as inside.
void compute_tet_terms(OdtState& s) {
  const uint32_t slots = uint32_t(s.dt.num_tet_slots());
  s.tet_center.resize(3 * size_t(slots));
  s.tet_weight.resize(slots);
  s.tet_inside.resize(slots);
  if (s.need_rr) {
    s.tet_rr.resize(slots);
    s.tet_class.resize(slots);
  }
  parallel_for(slots, s.mu_threads, 16384, [&](size_t begin, size_t end) {
    for (size_t t = begin; t < end; ++t) {
      if ((t & 16383) == 0) poll(s.options.cancel);
      tet_terms(s, t);
    }
  });
}

// Eq. 8: for a fixed connectivity, the optimal position of vertex x_i is
// the average of the circumcenters c_j of the tets T_j of its star, each
// weighted by its mass |T_j| / mu^3(g_j):
//   x_i* = sum_j (|T_j| / mu^3(g_j)) c_j / sum_k |T_k| / mu^3(g_k)
// (Eq. 6 for a uniform mu). interior receives these sums over the whole
// star, inner over its inside tets (for the boundary vertices' blend). By
// parts of the vertices, each adding its tets in slot order.
void sum_odt_terms(OdtState& s) {
  std::fill(s.interior.begin(), s.interior.end(), 0.0);
  std::fill(s.inner.begin(), s.inner.end(), 0.0);
  const uint32_t slots = uint32_t(s.dt.num_tet_slots());
  parallel_ranges(s.n, s.threads, 4096, [&](size_t, size_t lo, size_t hi) {
    for (uint32_t t = 0; t < slots; ++t) {
      if (s.tet_weight[t] == 0) continue;
      const auto v = s.dt.tet_vertices(t);
      const double* center = &s.tet_center[3 * size_t(t)];
      for (int k = 0; k < 4; ++k) {
        if (v[k] < lo || v[k] >= hi) continue;
        accumulate(&s.interior[4 * size_t(v[k])], center, s.tet_weight[t]);
        if (s.tet_inside[t]) accumulate(&s.inner[4 * size_t(v[k])], center, s.tet_weight[t]);
      }
    }
  });
}

// Boundary balancing and teleportation (§3.6): pairs (vertex, destination
// tet), the balanced vertices first.
std::vector<uint32_t> plan_relocations(OdtState& s, OdtIteration& it) {
  std::vector<uint32_t> plan;
  if (s.balance_now)
    plan = plan_balance(s.dt, s.points, s.area, s.crease, s.pin, s.mu, *s.boundary.tree, s.options);
  it.balanced = plan.size() / 2;
  if (s.teleport_now) {
    // A vertex's Voronoi cell relative to mu: the mass of its star.
    std::vector<double> cell(s.n);
    for (size_t v = 0; v < s.n; ++v) cell[v] = s.interior[4 * v + 3];
    const std::vector<uint32_t> extra =
        plan_teleport(s.dt, cell, s.is_boundary, s.tet_rr, s.tet_class, s.options);
    it.teleported = extra.size() / 2;
    plan.insert(plan.end(), extra.begin(), extra.end());
  }
  return plan;
}

// Selective optimisation (§3.6): only the vertices of the bad tets (an
// interior vertex, radius ratio below selective_ratio) and their Delaunay
// neighbours are active.
void select_active_vertices(OdtState& s) {
  if (!s.selective) return;
  std::fill(s.seed.begin(), s.seed.end(), 0);
  const uint32_t slots = uint32_t(s.dt.num_tet_slots());
  for (uint32_t t = 0; t < slots; ++t)
    if (s.tet_weight[t] != 0 && s.tet_class[t] <= kMixedTet &&
        s.tet_rr[t] < s.options.selective_ratio)
      for (uint32_t v : s.dt.tet_vertices(t)) s.seed[v] = 1;
  for (size_t v = 0; v < s.n; ++v) {
    uint8_t a = s.seed[v];
    for (uint32_t i = s.graph.start[v]; i < s.graph.start[v + 1] && !a; ++i)
      a = s.seed[s.graph.adj[i]];
    s.active[v] = a;
  }
}

// Where the relocated vertices go: the centroids of their destination tets.
// Computed before the moves, as dt may be rebuilt while they are made.
void set_destinations(OdtState& s, const std::vector<uint32_t>& plan) {
  s.destination.clear();
  s.centroids.clear();
  if (plan.empty()) return;
  s.destination.assign(s.n, vtm_delaunay::kNone);
  for (size_t i = 0; i < plan.size(); i += 2) {
    s.destination[plan[i]] = uint32_t(i / 2);
    double g[3];
    tet_centroid(s.points.data(), s.dt.tet_vertices(plan[i + 1]), g);
    s.centroids.insert(s.centroids.end(), g, g + 3);
  }
}

// p = sum / weight, a vertex's target from its sums.
void centroid_of(const double* acc, double* p) {
  for (int k = 0; k < 3; ++k) p[k] = acc[k] / acc[3];
}

// A boundary vertex's blend (see OdtOptions::boundary_odt): weight
// boundary_odt on its Eq. 8 position over its inside tets, the rest on its
// CCVT centroid (sums acc).
void blend_targets(const OdtState& s, size_t v, const double* acc, double q[3]) {
  const double a = s.options.boundary_odt;
  const double* in = &s.inner[4 * v];
  for (int k = 0; k < 3; ++k) q[k] = a * in[k] / in[3] + (1 - a) * acc[k] / acc[3];
}

// A crease vertex: the centroid of its crease samples, or the blend
// projected back onto its crease edges.
void crease_target(const OdtState& s, size_t v, double* p) {
  const double* acc = &s.crease[4 * v];
  if (s.blend && s.inner[4 * v + 3] > 0 && s.crease_edge[3 * v] != vtm_delaunay::kNone) {
    double q[3];
    blend_targets(s, v, acc, q);
    project_on_segments(q, &s.crease_edge[3 * v], s.boundary.crease_segments, p);
  } else {
    centroid_of(acc, p);
  }
}

// A surface vertex: the centroid of its surface samples, or the blend
// projected back onto the surface.
void surface_target(const OdtState& s, size_t v, double* p) {
  const double* acc = &s.surface[4 * v];
  if (s.blend && s.inner[4 * v + 3] > 0 && s.one_sided(v)) {
    double q[3];
    blend_targets(s, v, acc, q);
    const auto c = s.boundary.tree->closest(q);
    std::copy(c.point, c.point + 3, p);
  } else {
    centroid_of(acc, p);
  }
}

// An interior vertex: Eq. 8, over-relaxed early on, x + w (x* - x). It must
// stay inside the domain; one with no boundary neighbour has two layers of
// Voronoi cells between it and the surface, more than Eq. 8 moves it
// (over-relaxed too): no test needed.
void interior_target(const OdtState& s, size_t v, double* p) {
  const double* old = &s.points[3 * v];
  centroid_of(&s.interior[4 * v], p);
  if (s.relax)
    for (int k = 0; k < 3; ++k) p[k] = old[k] + s.options.over_relaxation * (p[k] - old[k]);
  if (s.next_to_boundary(v) && !inside(*s.boundary.tree, p)) std::copy(old, old + 3, p);
}

void vertex_target(const OdtState& s, size_t v, double* p) {
  const double* old = &s.points[3 * v];
  if (!s.updates(v)) {
    std::copy(old, old + 3, p);
  } else if (s.pin[v] >= 0) {
    const double* corner = &s.boundary.corners[3 * size_t(s.pin[v])];
    std::copy(corner, corner + 3, p);
  } else if (s.crease[4 * v + 3] > 0) {
    crease_target(s, v, p);
  } else if (s.surface[4 * v + 3] > 0) {
    surface_target(s, v, p);
  } else if (s.interior[4 * v + 3] > 0) {
    interior_target(s, v, p);
  } else {
    std::copy(old, old + 3, p);
  }
}

// Moves vertex v: next = its target, or its destination if relocated (its
// target's move still counts for the stopping test); move in target edge
// lengths, step for the quadrature's slack.
void update_vertex(OdtState& s, size_t v) {
  const double* old = &s.points[3 * v];
  double* p = &s.next[3 * v];
  vertex_target(s, v, p);
  if (s.kinds) {
    (*s.kinds)[v] = s.pin[v] >= 0              ? kCornerVertex
                    : s.crease[4 * v + 3] > 0  ? kCreaseVertex
                    : s.surface[4 * v + 3] > 0 ? kSurfaceVertex
                                               : kInteriorVertex;
  }
  const double d = std::sqrt((p[0] - old[0]) * (p[0] - old[0]) + (p[1] - old[1]) * (p[1] - old[1]) +
                             (p[2] - old[2]) * (p[2] - old[2]));
  s.move[v] = d / (s.edge_unit * s.mu(p));
  s.step[v] = d;
  if (!s.destination.empty() && s.destination[v] != vtm_delaunay::kNone) {
    const double* c = &s.centroids[3 * size_t(s.destination[v])];
    std::copy(c, c + 3, p);
    s.step[v] = std::sqrt(distance2(p, old));
  }
}

// A stale insertion order (walks grown longer, or vertices about to jump
// to far tets) would make the next rebuild sort again, which needs every
// point first, or walk far: sort it before the moves by where the vertices
// will be, the relocated ones at their destinations and the others where
// they are (they move a fraction of an edge). A streamed rebuild then
// starts at once; with one thread or several, the same order.
void sort_for_next_rebuild(OdtState& s) {
  if (s.centroids.empty() && s.dt.rebuild_keeps_order()) return;
  std::vector<double> expected(s.points);
  for (size_t v = 0; v < s.destination.size(); ++v)
    if (s.destination[v] != vtm_delaunay::kNone)
      std::copy_n(&s.centroids[3 * size_t(s.destination[v])], 3, &expected[3 * v]);
  s.dt.sort_for_rebuild(expected.data());
}

// The moves with the next Delaunay built on its own thread, in the
// kernel's insertion order, the moves handed over as they come (the kernel
// is sequential and the moves cost about half of it: both fit in the time
// of the Delaunay).
void move_while_rebuilding(OdtState& s, OdtIteration& it,
                           std::chrono::steady_clock::time_point t0) {
  const std::vector<uint32_t> order = s.dt.insertion_order();  // the kernel reorders its copy
  std::atomic<size_t> ready{0};
  std::atomic<bool> built{false};
  std::exception_ptr failed;
  std::thread builder([&] {
    const auto start = std::chrono::steady_clock::now();
    try {
      s.dt.rebuild(s.next.data(), [&](size_t k) {
        while (ready.load(std::memory_order_acquire) < k) std::this_thread::yield();
      });
    } catch (...) {
      failed = std::current_exception();
    }
    s.next_delaunay_seconds = seconds_since(start);
    built.store(true, std::memory_order_release);
  });
  size_t published = 0;
  try {
    for (size_t i = 0; i < s.n; ++i) {
      if ((i & 4095) == 0) poll(s.options.cancel);
      update_vertex(s, order[i]);
      if ((i & 127) == 127) ready.store(published = i + 1, std::memory_order_release);
    }
  } catch (...) {
    // Let the builder finish on the old positions, then report.
    for (size_t i = published; i < s.n; ++i) {
      const double* old = &s.points[3 * size_t(order[i])];
      std::copy(old, old + 3, &s.next[3 * size_t(order[i])]);
    }
    ready.store(s.n, std::memory_order_release);
    builder.join();
    throw;
  }
  ready.store(s.n, std::memory_order_release);
  it.seconds_update = seconds_since(t0);
  // The builder may lag behind: wait polling (a cancel stops it too).
  try {
    while (s.options.cancel && !built.load(std::memory_order_acquire)) {
      s.options.cancel->poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  } catch (...) {
    builder.join();
    throw;
  }
  builder.join();
  if (failed) std::rethrow_exception(failed);
  s.rebuilt = true;
}

// The positions half: every vertex to its target, each writing its own
// slots. With two threads or more, the next Delaunay is built meanwhile;
// with one, the moves run alone and the next iteration triangulates.
void move_vertices(OdtState& s, OdtIteration& it, std::chrono::steady_clock::time_point t0) {
  if (s.kinds) s.kinds->resize(s.n);
  sort_for_next_rebuild(s);
  if (s.threads >= 2) {
    move_while_rebuilding(s, it, t0);
    return;
  }
  parallel_for(s.n, s.mu_threads, 8192, [&](size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v) {
      if ((v & 4095) == 0) poll(s.options.cancel);
      update_vertex(s, v);
    }
  });
  it.seconds_update = seconds_since(t0);
  s.rebuilt = false;
}

// The new positions become the current ones. Selective from the next
// iteration on, once balancing is over and 90% of the moves are small.
void finish_iteration(OdtState& s, OdtIteration& it) {
  double max_move = 0;
  for (size_t v = 0; v < s.n; ++v) {
    it.updated += s.updates(v);
    max_move = std::max(max_move, s.move[v]);
  }
  s.points.swap(s.next);
  if (!s.selective && s.options.selective_move > 0 && s.iteration > s.balance_last) {
    std::vector<double> sorted(s.move);
    const size_t ninety = 9 * s.n / 10;
    std::nth_element(sorted.begin(), sorted.begin() + ptrdiff_t(ninety), sorted.end());
    s.selective = sorted[ninety] < s.options.selective_move;
  }
  it.max_move = max_move;
}

}  // namespace odt_detail

OdtBoundary make_odt_boundary(Quadrature q, const SizingFunction& mu, const AabbTree& tree,
                              std::vector<double> crease_segments,
                              const std::vector<float>& triangle_normals, const Canceller* cancel,
                              unsigned threads) {
  OdtBoundary b;
  b.crease_segments = std::move(crease_segments);
  if (!b.crease_segments.empty()) b.crease_elements = std::move(q.crease.elements);
  b.tree = &tree;
  b.surface_weights.resize(q.surface.size());
  b.surface_areas.resize(q.surface.size());
  if (!triangle_normals.empty()) b.surface_normals.resize(3 * q.surface.size());
  parallel_for(q.surface.size(), threads, 65536, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      if ((i & 16383) == 0) poll(cancel);
      const double m = mu(&q.surface.points[3 * i]);
      b.surface_weights[i] = q.surface.weights[i] / (m * m * m * m);
      b.surface_areas[i] = q.surface.weights[i] / (m * m);
      if (!triangle_normals.empty()) {
        const float* t = &triangle_normals[3 * size_t(q.surface.elements[i])];
        std::copy(t, t + 3, &b.surface_normals[3 * i]);
      }
    }
  });
  b.surface_points = std::move(q.surface.points);
  b.crease_points = std::move(q.crease.points);
  b.crease_weights.resize(q.crease.size());
  for (size_t i = 0; i < q.crease.size(); ++i) {
    const double m = mu(&b.crease_points[3 * i]);
    b.crease_weights[i] = q.crease.weights[i] / (m * m * m);
  }
  b.corners = std::move(q.corners.points);
  return b;
}

std::vector<OdtIteration> optimize(std::vector<double>& points, const OdtBoundary& boundary,
                                   const SizingFunction& mu, const OdtOptions& options,
                                   vtm_delaunay::Delaunay& dt, std::vector<uint8_t>* kinds,
                                   std::vector<uint32_t>* sample_owners) {
  using namespace odt_detail;
  OdtState s(points, boundary, mu, options, dt, kinds, sample_owners);
  std::vector<OdtIteration> record;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    OdtIteration it = begin_iteration(s, iteration);
    // The connectivity: the Delaunay triangulation of the points.
    triangulate(s, it);
    poll(options.cancel);
    // The boundary vertices: their CCVT cells by quadrature, and the corners.
    auto t0 = std::chrono::steady_clock::now();
    boundary_quadrature(s, it);
    it.seconds_quadrature = seconds_since(t0);
    poll(options.cancel);
    // The interior vertices: Eq. 8 over their stars.
    t0 = std::chrono::steady_clock::now();
    compute_tet_terms(s);
    poll(options.cancel);
    sum_odt_terms(s);
    poll(options.cancel);
    // The tricks of §3.6: relocations and selective optimisation.
    set_destinations(s, plan_relocations(s, it));
    select_active_vertices(s);
    // The positions: every vertex to its target.
    move_vertices(s, it, t0);
    finish_iteration(s, it);
    record.push_back(it);
    const bool go_on = !options.on_iteration || options.on_iteration(iteration, it.max_move);
    if (!go_on || it.max_move < options.tolerance) break;
  }
  // The connectivity of the final positions (unless built with the moves).
  poll(options.cancel);
  if (!record.empty() && !s.rebuilt) dt.rebuild(points.data());
  if (sample_owners) *sample_owners = s.owner;
  return record;
}

std::vector<double> refinement_sites(const vtm_delaunay::Delaunay& dt,
                                     const std::vector<double>& points, const SizingFunction& mu,
                                     const AabbTree& tree, size_t count) {
  using namespace odt_detail;
  std::vector<std::pair<double, uint32_t>> ranked;
  std::vector<double> centers(3 * size_t(dt.num_tet_slots()));
  const uint32_t slots = uint32_t(dt.num_tet_slots());
  for (uint32_t t = 0; t < slots; ++t) {
    if (!dt.is_finite(t)) continue;
    const auto v = dt.tet_vertices(t);
    double* c = &centers[3 * size_t(t)];
    double longest2;
    const double* a = &points[3 * size_t(v[0])];
    const double volume = tet_geometry(a, &points[3 * size_t(v[1])], &points[3 * size_t(v[2])],
                                       &points[3 * size_t(v[3])], c, &longest2);
    if (!(std::abs(volume) > 0) || !std::isfinite(c[0] + c[1] + c[2])) continue;
    const double r = std::sqrt(distance2(c, a));
    ranked.emplace_back(r / mu(c), t);
  }
  // Largest first; inside tests only for the candidates actually taken.
  std::sort(ranked.begin(), ranked.end(), [](const auto& x, const auto& y) {
    return x.first > y.first || (x.first == y.first && x.second < y.second);
  });
  std::vector<double> sites;
  for (size_t i = 0; i < ranked.size() && sites.size() < 3 * count; ++i) {
    const double* c = &centers[3 * size_t(ranked[i].second)];
    if (inside(tree, c)) sites.insert(sites.end(), c, c + 3);
  }
  return sites;
}

}  // namespace vtm
