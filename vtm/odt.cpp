// Compiled as part of vtm.cpp. The ODT / CCVT minimisation loop (§3.5).
#include "odt.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <thread>

#include "inside.h"
#include "kdtree.h"
#include "parallel.h"
#include "quality.h"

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
  const double cell = 0.8660254037844386 * options.edge_scale * options.edge_scale;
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
    for (int k = 0; k < 3; ++k)
      g[k] = 0.25 * (points[3 * size_t(q[0]) + k] + points[3 * size_t(q[1]) + k] +
                     points[3 * size_t(q[2]) + k] + points[3 * size_t(q[3]) + k]);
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
      for (int k = 0; k < 3; ++k)
        g[k] = 0.25 * (points[3 * size_t(q[0]) + k] + points[3 * size_t(q[1]) + k] +
                       points[3 * size_t(q[2]) + k] + points[3 * size_t(q[3]) + k]);
      const double half_edge = 0.5 * options.edge_scale * mu(g);
      if (!inside(tree, g) || tree.distance(g) < half_edge) continue;
      plan.push_back(candidates[i]);
      plan.push_back(t);
      break;
    }
  }
  return plan;
}

// Where a tet stands, for the quality-driven tricks.
// A cap has four boundary vertices and its centroid inside: on a curved
// boundary such tets are flat by nature, and the extraction peels most.
enum TetClass : uint8_t { kInteriorTet = 0, kMixedTet = 1, kCapTet = 2, kOutsideTet = 3 };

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

}  // namespace odt_detail

OdtBoundary make_odt_boundary(const Quadrature& q, const SizingFunction& mu, const AabbTree& tree,
                              std::vector<double> crease_segments,
                              const std::vector<float>& triangle_normals) {
  OdtBoundary b;
  b.crease_segments = std::move(crease_segments);
  if (!b.crease_segments.empty()) b.crease_elements = q.crease.elements;
  b.tree = &tree;
  b.surface_points = q.surface.points;
  b.surface_weights.resize(q.surface.size());
  b.surface_areas.resize(q.surface.size());
  for (size_t i = 0; i < q.surface.size(); ++i) {
    const double m = mu(&q.surface.points[3 * i]);
    b.surface_weights[i] = q.surface.weights[i] / (m * m * m * m);
    b.surface_areas[i] = q.surface.weights[i] / (m * m);
    if (!triangle_normals.empty()) {
      const float* t = &triangle_normals[3 * size_t(q.surface.elements[i])];
      b.surface_normals.insert(b.surface_normals.end(), t, t + 3);
    }
  }
  b.crease_points = q.crease.points;
  b.crease_weights.resize(q.crease.size());
  for (size_t i = 0; i < q.crease.size(); ++i) {
    const double m = mu(&q.crease.points[3 * i]);
    b.crease_weights[i] = q.crease.weights[i] / (m * m * m);
  }
  b.corners = q.corners.points;
  return b;
}

std::vector<OdtIteration> optimize(std::vector<double>& points, const OdtBoundary& boundary,
                                   const SizingFunction& mu, const OdtOptions& options,
                                   vtm_delaunay::Delaunay& dt, std::vector<uint8_t>* kinds,
                                   std::vector<uint32_t>* sample_owners) {
  using namespace odt_detail;
  using clock = std::chrono::steady_clock;
  const size_t n = points.size() / 3;
  std::vector<OdtIteration> record;
  std::vector<double> interior(4 * n), surface(4 * n), crease(4 * n);
  std::vector<int32_t> pin(n);
  std::vector<double> area(n);  // restricted Voronoi area / mu^2 per vertex
  // Sum of area * normal of each vertex's samples: a vertex whose samples
  // face opposite ways (both sides of a part thinner than an edge) is left
  // at its CCVT centroid; projecting it would flip it from side to side.
  std::vector<double> normal_sum(boundary.surface_normals.empty() ? 0 : 3 * n);
  auto one_sided = [&](size_t v) {
    if (normal_sum.empty()) return true;
    const double* m = &normal_sum[3 * v];
    return std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]) >= kOneSided * area[v];
  };
  // Eq. 8 over the inside tets only, for the boundary vertices.
  std::vector<double> inner(4 * n);
  std::vector<uint32_t> crease_edge(3 * n);  // crease edges of each vertex's samples
  const bool bmode = options.boundary_odt > 0;
  const int balance_last = int(options.balance_until * options.max_iterations);
  std::vector<double> next(3 * n);
  // Per quadrature sample (surface, then crease): its nearest vertex.
  std::vector<uint32_t> owner(boundary.surface_weights.size() + boundary.crease_weights.size(), 0);
  const bool start_owners = sample_owners && sample_owners->size() == owner.size();
  if (start_owners)
    for (size_t s = 0; s < owner.size(); ++s)
      owner[s] = std::min<uint32_t>((*sample_owners)[s], uint32_t(n - 1));
  std::vector<uint32_t> corner_owner(boundary.corners.size() / 3, 0);
  std::vector<float> slack(owner.size(), -1.0f);  // see the owner pass
  VertexGraph graph;
  // Moves are measured in target edge lengths (edge_scale * mu).
  const double edge_unit = options.edge_scale > 0 ? options.edge_scale : 1.0;
  const unsigned threads = options.threads > 0 ? unsigned(options.threads) : engine_threads();
  // A user's sizing function need not be thread-safe: it is called from one
  // thread (see OdtOptions::mu_thread_safe).
  const unsigned mu_threads = options.mu_thread_safe ? threads : 1;
  std::vector<double> tet_center, tet_weight;
  std::vector<uint8_t> tet_inside;
  // Selective optimisation and teleportation: per tet its radius ratio and
  // class; per vertex whether it moved at the last iteration.
  bool selective = false;
  std::vector<double> tet_rr, move(n), step(n);
  std::vector<float> near_step(n);
  std::vector<uint8_t> tet_class, seed(n), active(n);
  const int teleport_last = int(options.teleport_until * options.max_iterations);
  // Per vertex: is it a boundary vertex (surface, crease or corner)? Set
  // once the quadrature has decided, so until then it is the last
  // iteration's answer.
  std::vector<uint8_t> is_boundary(n, 0);
  // Whether dt already holds the Delaunay of the current points (built while
  // the last moves were computed), and how long that took.
  bool rebuilt = false;
  double next_delaunay_seconds = 0;

  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    OdtIteration it;
    it.selective = selective;
    it.balancing_over = iteration > balance_last;
    auto t0 = clock::now();
    if (iteration == 1) {
      dt.build(points.data(), n);
      it.seconds_delaunay = seconds_since(t0);
    } else if (!rebuilt) {
      dt.rebuild(points.data());
      it.seconds_delaunay = seconds_since(t0);
    } else {
      it.seconds_delaunay = next_delaunay_seconds;  // built during the last moves
    }

    // Boundary quadrature: each sample goes to its nearest vertex (§3.5).
    t0 = clock::now();
    std::fill(surface.begin(), surface.end(), 0.0);
    std::fill(crease.begin(), crease.end(), 0.0);
    std::fill(pin.begin(), pin.end(), -1);
    {
      // The first iteration finds each sample's nearest vertex with a
      // kd-tree (or walks from the owners given, e.g. those of the last
      // refinement stage: its vertices are still there, same numbers);
      // later ones walk from the last answer in the Delaunay graph, which
      // moves little between iterations.
      const bool use_tree = iteration == 1 && !start_owners;
      PointTree tree(points.data(), use_tree ? n : 0);
      graph.build(dt, threads);
      // The largest move around each vertex (its own and its new Delaunay
      // neighbours', teleports included) bounds how fast the leads of its
      // samples can shrink.
      for (size_t v = 0; v < n; ++v) {
        float m = float(step[v]);
        for (uint32_t i = graph.start[v]; i < graph.start[v + 1]; ++i)
          m = std::max(m, float(step[graph.adj[i]]));
        near_step[v] = m * (1 + 1e-6f);  // rounded up, as the slack is down
      }
      std::atomic<size_t> walks{0};
      const size_t ns = boundary.surface_weights.size(), nc = boundary.crease_weights.size();
      // Owners in parallel (each sample its own slot), sums in order. A
      // sample whose nearest vertex led the second nearest by more than
      // twice the moves made since is still its owner: no walk needed
      // (slack = half that lead, less at each iteration the largest move
      // among its owner and the owner's neighbours, which are the vertices
      // that can come near first). A vertex that jumps (a flip between
      // boundary and interior, balancing, a teleport) thus makes the
      // samples of its new neighbours and its own walk. (A sample that a
      // vertex farther away takes keeps its old owner until its slack runs
      // out: a rare, bounded error of the quadrature, not of the mesh.)
      parallel_for(ns + nc, threads, 32768, [&](size_t begin, size_t end) {
        // One atomic add per chunk: a counter shared by the threads and
        // bumped at every walk cost as much as the walks themselves.
        size_t chunk_walks = 0;
        for (size_t s = begin; s < end; ++s) {
          const double* p =
              s < ns ? &boundary.surface_points[3 * s] : &boundary.crease_points[3 * (s - ns)];
          if (use_tree) {
            owner[s] = tree.nearest(p);
            slack[s] = -1;
            continue;
          }
          if (iteration > 1 && slack[s] > 0) {
            slack[s] -= near_step[owner[s]];
            if (slack[s] > 0) continue;
          }
          ++chunk_walks;
          double second2 = INFINITY;
          owner[s] = walk_to_nearest(graph, points.data(), p, owner[s], &second2);
          const double first = std::sqrt(distance2(&points[3 * size_t(owner[s])], p));
          // Rounded down, so float storage never overstates the slack.
          slack[s] = std::isfinite(second2) ? float(0.5 * (std::sqrt(second2) - first) * (1 - 1e-6))
                                            : -1.0f;
        }
        walks.fetch_add(chunk_walks, std::memory_order_relaxed);
      });
      it.walks = use_tree ? ns + nc : walks.load();
      std::fill(area.begin(), area.end(), 0.0);
      std::fill(normal_sum.begin(), normal_sum.end(), 0.0);
      std::fill(crease_edge.begin(), crease_edge.end(), vtm_delaunay::kNone);
      // The sums per vertex, each part of the vertices on its own thread
      // (each vertex adds its samples in sample order, as on one thread).
      parallel_ranges(n, threads, 4096, [&](size_t, size_t lo, size_t hi) {
        for (size_t s = 0; s < ns; ++s) {
          const size_t v = owner[s];
          if (v < lo || v >= hi) continue;
          accumulate(&surface[4 * v], &boundary.surface_points[3 * s], boundary.surface_weights[s]);
          area[v] += boundary.surface_areas[s];
          if (!boundary.surface_normals.empty())
            for (int k = 0; k < 3; ++k)
              normal_sum[3 * v + size_t(k)] +=
                  boundary.surface_areas[s] * boundary.surface_normals[3 * s + size_t(k)];
        }
        for (size_t s = 0; s < nc; ++s) {
          const size_t v = owner[ns + s];
          if (v < lo || v >= hi) continue;
          accumulate(&crease[4 * v], &boundary.crease_points[3 * s], boundary.crease_weights[s]);
          if (!boundary.crease_elements.empty()) {
            // Remember up to 3 distinct crease edges per vertex.
            uint32_t* e = &crease_edge[3 * v];
            const uint32_t x = boundary.crease_elements[s];
            for (int k = 0; k < 3; ++k) {
              if (e[k] == x) break;
              if (e[k] == vtm_delaunay::kNone) {
                e[k] = x;
                break;
              }
            }
          }
        }
      });

      // The capture threshold (see OdtOptions::capture_area): an interior
      // vertex that takes only a sliver of the surface stays interior.
      if (options.capture_area > 0 && options.edge_scale > 0 && iteration > 1) {
        const double least =
            options.capture_area * 0.8660254037844386 * options.edge_scale * options.edge_scale;
        for (size_t v = 0; v < n; ++v) {
          if (is_boundary[v] || surface[4 * v + 3] == 0 || crease[4 * v + 3] > 0 ||
              area[v] >= least)
            continue;
          std::fill(&surface[4 * v], &surface[4 * v] + 4, 0.0);
          area[v] = 0;
          if (!normal_sum.empty()) std::fill(&normal_sum[3 * v], &normal_sum[3 * v] + 3, 0.0);
          ++it.refused;
        }
      }
      // Corners pin their nearest vertex (infinite weight); two corners never
      // share one vertex: the second takes the nearest free neighbour.
      const size_t ncorner = boundary.corners.size() / 3;
      for (size_t c = 0; c < ncorner; ++c) {
        const double* p = &boundary.corners[3 * c];
        uint32_t& v = corner_owner[c];
        v = walk_to_nearest(graph, points.data(), p, v);
        uint32_t chosen = v;
        if (pin[v] >= 0) {
          chosen = vtm_delaunay::kNone;
          double best = INFINITY;
          for (uint32_t i = graph.start[v]; i < graph.start[v + 1]; ++i) {
            const uint32_t u = graph.adj[i];
            const double d = distance2(&points[3 * size_t(u)], p);
            if (pin[u] < 0 && d < best) {
              best = d;
              chosen = u;
            }
          }
        }
        if (chosen != vtm_delaunay::kNone) {
          pin[chosen] = int32_t(c);
          ++it.pinned;
        }
      }
    }
    for (size_t v = 0; v < n; ++v) {
      const bool b = surface[4 * v + 3] > 0 || crease[4 * v + 3] > 0 || pin[v] >= 0;
      it.captured += iteration > 1 && b && !is_boundary[v];
      it.boundary += b;
      is_boundary[v] = b;
    }
    it.seconds_quadrature = seconds_since(t0);

    // Interior: Eq. 8 over the finite tets.
    t0 = clock::now();
    std::fill(interior.begin(), interior.end(), 0.0);
    std::fill(inner.begin(), inner.end(), 0.0);
    // Per tet, in parallel: its (clamped) circumcenter, its weight
    // |T| / mu^3(g), and whether it counts as inside for the boundary
    // blend (0 = no, 1 = yes); the sums follow in tet order.
    const uint32_t slots = uint32_t(dt.num_tet_slots());
    tet_center.resize(3 * size_t(slots));
    tet_weight.resize(slots);
    tet_inside.resize(slots);
    const bool teleport_now = options.teleport_every > 0 && iteration > balance_last &&
                              iteration % options.teleport_every == 0 && iteration <= teleport_last;
    const bool need_rr = selective || teleport_now;
    if (need_rr) {
      tet_rr.resize(slots);
      tet_class.resize(slots);
    }
    parallel_for(slots, mu_threads, 16384, [&](size_t begin, size_t end) {
      for (size_t t = begin; t < end; ++t) {
        tet_weight[t] = 0;
        if (!dt.is_finite(uint32_t(t))) continue;
        const auto v = dt.tet_vertices(uint32_t(t));
        const double *a = &points[3 * size_t(v[0])], *b = &points[3 * size_t(v[1])],
                     *c = &points[3 * size_t(v[2])], *d = &points[3 * size_t(v[3])];
        double* center = &tet_center[3 * t];
        double longest2;
        const double volume = tet_geometry(a, b, c, d, center, &longest2);
        double g[3];
        for (int k = 0; k < 3; ++k) g[k] = 0.25 * (a[k] + b[k] + c[k] + d[k]);
        // The guard: pull a runaway circumcenter back to the ball of radius
        // "longest edge" around the centroid.
        double off2 = 0;
        for (int k = 0; k < 3; ++k) off2 += (center[k] - g[k]) * (center[k] - g[k]);
        if (!(off2 <= longest2)) {  // also catches NaN from a flat tet
          const double f = std::isfinite(off2) && off2 > 0 ? std::sqrt(longest2 / off2) : 0.0;
          for (int k = 0; k < 3; ++k) center[k] = g[k] + f * (center[k] - g[k]);
        }
        const double m = mu(g);
        tet_weight[t] = volume / (m * m * m);
        tet_inside[t] = 0;
        if (bmode || need_rr) {
          // Inside tets: those whose centroid is inside the domain. A tet
          // with an interior vertex is taken to be inside without the test,
          // unless it is long (an edge over kLongTetEdges target edges): at
          // a concavity the star of an interior vertex of the first layer
          // can reach across the outside, and one such tet, with its large
          // volume, pulled boundary vertices tens of edges away (bunny00 at
          // 2e5 vertices and more).
          int on_boundary = 0;
          for (int k = 0; k < 4; ++k) on_boundary += is_boundary[v[k]];
          const double long_edge = kLongTetEdges * edge_unit * m;
          const bool in =
              (on_boundary < 4 && longest2 <= long_edge * long_edge) || inside(*boundary.tree, g);
          tet_inside[t] = bmode && on_boundary > 0 && in;
          if (need_rr) {
            tet_class[t] = on_boundary == 0  ? kInteriorTet
                           : on_boundary < 4 ? kMixedTet
                           : in              ? kCapTet
                                             : kOutsideTet;
            tet_rr[t] = tet_radius_ratio(a, b, c, d);
          }
        }
      }
    });
    // The sums per vertex, by parts of the vertices as for the samples.
    parallel_ranges(n, threads, 4096, [&](size_t, size_t lo, size_t hi) {
      for (uint32_t t = 0; t < slots; ++t) {
        if (tet_weight[t] == 0) continue;
        const auto v = dt.tet_vertices(t);
        const double* center = &tet_center[3 * size_t(t)];
        for (int k = 0; k < 4; ++k) {
          if (v[k] < lo || v[k] >= hi) continue;
          accumulate(&interior[4 * size_t(v[k])], center, tet_weight[t]);
          if (tet_inside[t]) accumulate(&inner[4 * size_t(v[k])], center, tet_weight[t]);
        }
      }
    });

    const bool balance = options.edge_scale > 0 && options.balance_every > 0 &&
                         iteration % options.balance_every == 0 && iteration <= balance_last;
    std::vector<uint32_t> teleport;  // vertex, then its destination tet
    if (balance)
      teleport = plan_balance(dt, points, area, crease, pin, mu, *boundary.tree, options);
    it.balanced = teleport.size() / 2;
    if (teleport_now) {
      std::vector<double> cell(n);
      for (size_t v = 0; v < n; ++v) cell[v] = interior[4 * v + 3];
      const std::vector<uint32_t> extra =
          plan_teleport(dt, cell, is_boundary, tet_rr, tet_class, options);
      it.teleported = extra.size() / 2;
      teleport.insert(teleport.end(), extra.begin(), extra.end());
    }
    // Selective: the vertices of the bad inside tets and their neighbours.
    if (selective) {
      std::fill(seed.begin(), seed.end(), 0);
      for (uint32_t t = 0; t < slots; ++t)
        if (tet_weight[t] != 0 && tet_class[t] <= kMixedTet && tet_rr[t] < options.selective_ratio)
          for (uint32_t v : dt.tet_vertices(t)) seed[v] = 1;
      for (size_t v = 0; v < n; ++v) {
        uint8_t a = seed[v];
        for (uint32_t i = graph.start[v]; i < graph.start[v + 1] && !a; ++i) a = seed[graph.adj[i]];
        active[v] = a;
      }
    }

    // Selective: a vertex away from every bad tet stays (a pinned one is
    // always placed: its corner may have changed hands).
    auto updates = [&](size_t v) { return !selective || active[v] || pin[v] >= 0; };
    auto next_to_boundary = [&](size_t v) {
      for (uint32_t i = graph.start[v]; i < graph.start[v + 1]; ++i) {
        const uint32_t u = graph.adj[i];
        if (is_boundary[u]) return true;
      }
      return false;
    };
    // Moves: corners, then creases, then the surface, then the interior.
    // Each vertex writes its own slots; the counts follow in order.
    double max_move = 0;
    if (kinds) kinds->resize(n);
    // Where the teleported and balanced vertices go: the centroid of their
    // destination tet (their Eq. 8 move still counts in max_move). Computed
    // now: dt may be rebuilt while the moves are made.
    std::vector<uint32_t> destination;
    std::vector<double> centroids;
    if (!teleport.empty()) {
      destination.assign(n, vtm_delaunay::kNone);
      for (size_t i = 0; i < teleport.size(); i += 2) {
        destination[teleport[i]] = uint32_t(i / 2);
        const auto q = dt.tet_vertices(teleport[i + 1]);
        for (int k = 0; k < 3; ++k)
          centroids.push_back(0.25 * (points[3 * size_t(q[0]) + k] + points[3 * size_t(q[1]) + k] +
                                      points[3 * size_t(q[2]) + k] + points[3 * size_t(q[3]) + k]));
      }
    }
    const bool relax = options.over_relaxation != 1.0 &&
                       iteration <= options.over_relaxation_until * options.max_iterations;
    auto update_vertex = [&](size_t v) {
      const double* old = &points[3 * v];
      double* p = &next[3 * v];
      const double* acc = nullptr;
      const bool update = updates(v);
      if (!update) {
        std::copy(old, old + 3, p);
      } else if (pin[v] >= 0) {
        std::copy(&boundary.corners[3 * size_t(pin[v])], &boundary.corners[3 * size_t(pin[v])] + 3,
                  p);
      } else if (crease[4 * v + 3] > 0) {
        acc = &crease[4 * v];
      } else if (surface[4 * v + 3] > 0) {
        acc = &surface[4 * v];
      } else if (interior[4 * v + 3] > 0) {
        acc = &interior[4 * v];
      }
      if (update && pin[v] < 0) {
        if (bmode && acc == &crease[4 * v] && inner[4 * v + 3] > 0 &&
            crease_edge[3 * v] != vtm_delaunay::kNone) {
          double q[3];
          const double a = options.boundary_odt;
          for (int k = 0; k < 3; ++k)
            q[k] = a * inner[4 * v + k] / inner[4 * v + 3] + (1 - a) * acc[k] / acc[3];
          project_on_segments(q, &crease_edge[3 * v], boundary.crease_segments, p);
        } else if (bmode && acc == &surface[4 * v] && inner[4 * v + 3] > 0 && one_sided(v)) {
          double q[3];
          const double a = options.boundary_odt;
          for (int k = 0; k < 3; ++k)
            q[k] = a * inner[4 * v + k] / inner[4 * v + 3] + (1 - a) * acc[k] / acc[3];
          const auto c = boundary.tree->closest(q);
          std::copy(c.point, c.point + 3, p);
        } else if (acc) {
          for (int k = 0; k < 3; ++k) p[k] = acc[k] / acc[3];
          if (acc == &interior[4 * v] && relax)
            for (int k = 0; k < 3; ++k) p[k] = old[k] + options.over_relaxation * (p[k] - old[k]);
          // An interior vertex must stay inside the domain. One with no
          // boundary neighbour has two layers of Voronoi cells between it
          // and the surface, more than Eq. 8 moves it (over-relaxed too): no
          // test needed.
          if (acc == &interior[4 * v] && next_to_boundary(v) && !inside(*boundary.tree, p))
            std::copy(old, old + 3, p);
        } else {
          std::copy(old, old + 3, p);
        }
      }
      if (kinds) {
        (*kinds)[v] = pin[v] >= 0              ? kCornerVertex
                      : crease[4 * v + 3] > 0  ? kCreaseVertex
                      : surface[4 * v + 3] > 0 ? kSurfaceVertex
                                               : kInteriorVertex;
      }
      const double d =
          std::sqrt((p[0] - old[0]) * (p[0] - old[0]) + (p[1] - old[1]) * (p[1] - old[1]) +
                    (p[2] - old[2]) * (p[2] - old[2]));
      move[v] = d / (edge_unit * mu(p));
      step[v] = d;
      if (!destination.empty() && destination[v] != vtm_delaunay::kNone) {
        std::copy(&centroids[3 * size_t(destination[v])],
                  &centroids[3 * size_t(destination[v])] + 3, p);
        step[v] = std::sqrt(distance2(p, &points[3 * v]));  // for the quadrature's skip rule
      }
    };
    // With two threads or more, the next Delaunay is built on its own thread
    // while this one computes the moves, in the kernel's insertion order,
    // handing them over as they come (the kernel is sequential, the moves
    // cost about half of it: both fit in the time of the Delaunay). One
    // thread: the moves in parallel, then the Delaunay, as before.
    if (threads >= 2) {
      const std::vector<uint32_t> order =
          dt.insertion_order();  // the kernel reorders its copy as it goes
      std::atomic<size_t> ready{0};
      std::exception_ptr failed;
      std::thread builder([&] {
        const auto start = clock::now();
        try {
          dt.rebuild(next.data(), [&](size_t k) {
            while (ready.load(std::memory_order_acquire) < k) std::this_thread::yield();
          });
        } catch (...) {
          failed = std::current_exception();
        }
        next_delaunay_seconds = seconds_since(start);
      });
      size_t published = 0;
      try {
        for (size_t i = 0; i < n; ++i) {
          update_vertex(order[i]);
          if ((i & 127) == 127) ready.store(published = i + 1, std::memory_order_release);
        }
      } catch (...) {
        // Let the builder finish on the old positions, then report.
        for (size_t i = published; i < n; ++i)
          std::copy(&points[3 * size_t(order[i])], &points[3 * size_t(order[i])] + 3,
                    &next[3 * size_t(order[i])]);
        ready.store(n, std::memory_order_release);
        builder.join();
        throw;
      }
      ready.store(n, std::memory_order_release);
      it.seconds_update = seconds_since(t0);
      builder.join();
      if (failed) std::rethrow_exception(failed);
      rebuilt = true;
    } else {
      parallel_for(n, mu_threads, 8192, [&](size_t begin, size_t end) {
        for (size_t v = begin; v < end; ++v) update_vertex(v);
      });
      it.seconds_update = seconds_since(t0);
      rebuilt = false;
    }
    for (size_t v = 0; v < n; ++v) {
      it.updated += updates(v);
      max_move = std::max(max_move, move[v]);
    }
    points.swap(next);
    // Selective from the next iteration on, once 90% of the moves are small.
    if (!selective && options.selective_move > 0 && iteration > balance_last) {
      std::vector<double> sorted(move);
      std::nth_element(sorted.begin(), sorted.begin() + ptrdiff_t(9 * n / 10), sorted.end());
      selective = sorted[9 * n / 10] < options.selective_move;
    }
    it.max_move = max_move;
    record.push_back(it);
    const bool go_on = !options.on_iteration || options.on_iteration(iteration, max_move);
    if (!go_on || max_move < options.tolerance) break;
  }
  // The connectivity of the final positions (unless built with the moves).
  if (!record.empty() && !rebuilt) dt.rebuild(points.data());
  if (sample_owners) *sample_owners = owner;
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
