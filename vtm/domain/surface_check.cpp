// Compiled as part of vtm.cpp. Validation and repair of the input surface
// (surface_check.h).
#include "surface_check.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numeric>

#include "../../delaunay/predicates.h"
#include "aabb_tree.h"
#include "inside.h"
#include "../util/format.h"
#include "../util/parallel.h"

namespace vtm {

namespace surface_check_detail {

using vtm_delaunay::orient3d;

// orient2d of a, b, c projected on coordinates (u, w).
inline int o2(const double* a, const double* b, const double* c, int u, int w) {
  const double A[2] = {a[u], a[w]}, B[2] = {b[u], b[w]}, C[2] = {c[u], c[w]};
  return vtm_delaunay::orient2d(A, B, C);
}

// A coordinate plane (u, w) on which the (non-degenerate) triangle projects
// to a non-degenerate triangle: 2D tests there are 3D tests in its plane.
inline void plane_of(const double* a, const double* b, const double* c, int& u, int& w) {
  for (int k = 0; k < 3; ++k) {
    u = (k + 1) % 3, w = (k + 2) % 3;
    if (o2(a, b, c, u, w) != 0) return;
  }
}

bool collinear(const double* a, const double* b, const double* c) {
  for (int k = 0; k < 3; ++k)
    if (o2(a, b, c, (k + 1) % 3, (k + 2) % 3) != 0) return false;
  return true;
}

// r, known collinear with p and q, lies on the closed segment pq.
inline bool within(const double* p, const double* q, const double* r, int u, int w) {
  return std::min(p[u], q[u]) <= r[u] && r[u] <= std::max(p[u], q[u]) &&
         std::min(p[w], q[w]) <= r[w] && r[w] <= std::max(p[w], q[w]);
}

// Closed segments pq and rs meet (coplanar points, projected on (u, w)).
inline bool segments_meet_2d(const double* p, const double* q, const double* r, const double* s,
                             int u, int w) {
  const int d1 = o2(p, q, r, u, w), d2 = o2(p, q, s, u, w);
  if (d1 != 0 && d1 == d2) return false;
  const int d3 = o2(r, s, p, u, w), d4 = o2(r, s, q, u, w);
  if (d3 != 0 && d3 == d4) return false;
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;  // proper crossing
  // Otherwise they can only meet at an endpoint lying on the other segment.
  return (d1 == 0 && within(p, q, r, u, w)) || (d2 == 0 && within(p, q, s, u, w)) ||
         (d3 == 0 && within(r, s, p, u, w)) || (d4 == 0 && within(r, s, q, u, w));
}

// r in the closed (non-degenerate) triangle abc, all coplanar.
inline bool point_in_triangle_2d(const double* r, const double* a, const double* b, const double* c,
                                 int u, int w) {
  const int s = o2(a, b, c, u, w);
  const int s1 = o2(a, b, r, u, w);
  if (s1 == -s) return false;
  const int s2 = o2(b, c, r, u, w);
  if (s2 == -s) return false;
  const int s3 = o2(c, a, r, u, w);
  return s3 != -s;
}

inline bool segment_triangle_2d(const double* p, const double* q, const double* a, const double* b,
                                const double* c, int u, int w) {
  return point_in_triangle_2d(p, a, b, c, u, w) || point_in_triangle_2d(q, a, b, c, u, w) ||
         segments_meet_2d(p, q, a, b, u, w) || segments_meet_2d(p, q, b, c, u, w) ||
         segments_meet_2d(p, q, c, a, u, w);
}

// The closed segment pq meets the closed triangle abc.
inline bool segment_triangle(const double* p, const double* q, const double* a, const double* b,
                             const double* c) {
  const int op = orient3d(a, b, c, p), oq = orient3d(a, b, c, q);
  if (op != 0 && op == oq) return false;
  if (op == 0 && oq == 0) {
    int u, w;
    plane_of(a, b, c, u, w);
    return segment_triangle_2d(p, q, a, b, c, u, w);
  }
  // pq meets the plane in one point; the line pq goes through the triangle
  // iff it passes on no strictly opposite sides of two edges.
  const int s1 = orient3d(p, q, a, b), s2 = orient3d(p, q, b, c), s3 = orient3d(p, q, c, a);
  return !((s1 > 0 || s2 > 0 || s3 > 0) && (s1 < 0 || s2 < 0 || s3 < 0));
}

bool triangles_intersect(const double* a, const double* b, const double* c, const double* d,
                         const double* e, const double* f) {
  const int od = orient3d(a, b, c, d), oe = orient3d(a, b, c, e), of = orient3d(a, b, c, f);
  if (od != 0 && od == oe && od == of) return false;  // def strictly on one side
  if (od == 0 && oe == 0 && of == 0) {
    int u, w;
    plane_of(a, b, c, u, w);
    return segment_triangle_2d(a, b, d, e, f, u, w) || segment_triangle_2d(b, c, d, e, f, u, w) ||
           segment_triangle_2d(c, a, d, e, f, u, w) || point_in_triangle_2d(d, a, b, c, u, w);
  }
  const int oa = orient3d(d, e, f, a), ob = orient3d(d, e, f, b), oc = orient3d(d, e, f, c);
  if (oa != 0 && oa == ob && oa == oc) return false;
  // The intersection, a segment on the line of the two planes, has its ends
  // on edges: some edge of one triangle meets the other.
  return segment_triangle(a, b, d, e, f) || segment_triangle(b, c, d, e, f) ||
         segment_triangle(c, a, d, e, f) || segment_triangle(d, e, a, b, c) ||
         segment_triangle(e, f, a, b, c) || segment_triangle(f, d, a, b, c);
}

// x, coplanar with the triangle (v, e, f), is seen from v within the closed
// angle of the triangle at v: the edge vx enters the triangle.
inline bool in_angle(const double* v, const double* e, const double* f, const double* x) {
  int u, w;
  plane_of(v, e, f, u, w);
  const int s = o2(v, e, f, u, w);
  const int s1 = o2(v, e, x, u, w), s2 = o2(v, x, f, u, w);
  return s1 != -s && s2 != -s;
}

bool triangles_overlap_at_vertex(const double* v, const double* b, const double* c, const double* e,
                                 const double* f) {
  // Both triangles contain v and are convex, so if they share another point
  // they share a segment from v; its far end lies on an edge of one of
  // them: on the edge opposite v, or on an edge from v that then lies in
  // the other's plane and leaves v inside the other's angle.
  if (segment_triangle(b, c, v, e, f) || segment_triangle(e, f, v, b, c)) return true;
  for (const double* x : {b, c})
    if (orient3d(v, e, f, x) == 0 && in_angle(v, e, f, x)) return true;
  for (const double* x : {e, f})
    if (orient3d(v, b, c, x) == 0 && in_angle(v, b, c, x)) return true;
  return false;
}

bool triangles_overlap_at_edge(const double* u, const double* v, const double* c, const double* f) {
  // Different planes meet in the line uv only; in one plane the triangles
  // overlap iff c and f are on the same side of uv (a fold back).
  if (orient3d(u, v, c, f) != 0) return false;
  int i, k;
  plane_of(u, v, c, i, k);
  return o2(u, v, c, i, k) == o2(u, v, f, i, k);
}

}  // namespace surface_check_detail

std::string SurfaceReport::summary() const {
  std::string out = format(
      "%zu vertices, %zu edges, %zu triangles; %zu shell%s (%zu component%s, %zu void%s); "
      "Euler characteristic %lld\n",
      vertices, edges, triangles, shells, shells == 1 ? "" : "s", components,
      components == 1 ? "" : "s", voids, voids == 1 ? "" : "s", euler);
  out += format("box [%.9g, %.9g] x [%.9g, %.9g] x [%.9g, %.9g], volume %.9g\n", lo[0], hi[0],
                lo[1], hi[1], lo[2], hi[2], volume);
  for (const std::string& r : repairs) out += "repaired: " + r + "\n";
  return out;
}

namespace surface_check_detail {

Error bad_input(const std::string& what) { return Error(Error::Code::BadInput, what); }

// Refuses malformed arrays, vertex indices out of range and
// non-finite coordinates.
void refuse_malformed(const Surface& s) {
  if (s.points.size() % 3 != 0)
    throw bad_input(format("surface: %zu point coordinates, not a multiple of 3", s.points.size()));
  if (s.triangles.size() % 3 != 0)
    throw bad_input(
        format("surface: %zu triangle indices, not a multiple of 3", s.triangles.size()));
  const size_t nv_in = s.num_vertices(), nt = s.num_triangles();
  if (nt >= (size_t(1) << 28))
    throw bad_input(format("surface: %zu triangles, at most 2^28 supported", nt));
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k)
      if (s.triangles[3 * t + k] >= nv_in)
        throw bad_input(format("triangle %zu refers to vertex %u; the surface has %zu vertices", t,
                               s.triangles[3 * t + k], nv_in));
  for (size_t v = 0; v < nv_in; ++v)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(s.points[3 * v + k]))
        throw bad_input(format("vertex %zu has a non-finite coordinate (%g, %g, %g)", v,
                               s.points[3 * v], s.points[3 * v + 1], s.points[3 * v + 2]));
}

// The surface as the steps after the weld see it, and what they find.
struct CheckState {
  explicit CheckState(const Surface& s) : input(s) {}
  const Surface& input;        // the caller's, for the messages
  std::vector<double> pts;     // the welded, used vertices
  std::vector<uint32_t> tri;   // the triangles on them
  std::vector<uint32_t> orig;  // vertex of pts -> input vertex
  // Half-edge h = 3t + k runs from tri[h] to tri[3t + (k+1)%3]; opp[h] is
  // the other half-edge on its edge.
  std::vector<uint32_t> opp;
  size_t num_edges = 0;
  // Per triangle: its shell, and whether it must flip to agree with the
  // shell's first triangle (shell_first, per shell).
  std::vector<uint8_t> flip;
  std::vector<uint32_t> shell, shell_first;
  std::vector<int> depth;  // per shell: how many shells contain it
  AabbTree tree;

  size_t num_vertices() const { return orig.size(); }
  size_t num_triangles() const { return tri.size() / 3; }
  size_t num_shells() const { return shell_first.size(); }
  const double* point(uint32_t v) const { return &pts[3 * size_t(v)]; }
  uint32_t head(size_t h) const { return tri[h - h % 3 + (h % 3 + 1) % 3]; }
  std::string tri_name(size_t t) const {  // in the caller's numbering
    return format("triangle %zu (vertices %u, %u, %u)", t, input.triangles[3 * t],
                  input.triangles[3 * t + 1], input.triangles[3 * t + 2]);
  }
};

// Welds exact duplicates (each to its first copy) and drops unused
// vertices, from s into st; says so in repairs.
void weld(const Surface& s, CheckState& st, std::vector<std::string>& repairs) {
  const size_t nv_in = s.num_vertices(), nt = s.num_triangles();
  const double* P = s.points.data();
  size_t welded = 0;
  const std::vector<uint32_t> first = first_copies(s, &welded);
  std::vector<uint32_t> new_id(nv_in, AabbTree::kNone);
  std::vector<uint8_t> used(nv_in, 0);
  for (uint32_t v : s.triangles) used[first[v]] = 1;
  size_t dropped = 0;
  for (uint32_t v = 0; v < nv_in; ++v) {
    if (first[v] != v) continue;
    if (!used[v]) {
      ++dropped;
      continue;
    }
    new_id[v] = uint32_t(st.orig.size());
    st.orig.push_back(v);
  }
  const size_t nv = st.orig.size();
  st.pts.resize(3 * nv);
  for (size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) st.pts[3 * i + k] = P[3 * st.orig[i] + k];
  st.tri.resize(3 * nt);
  for (size_t i = 0; i < 3 * nt; ++i) st.tri[i] = new_id[first[s.triangles[i]]];
  if (welded > 0) repairs.push_back(format("welded %zu duplicate vertices", welded));
  if (dropped > 0) repairs.push_back(format("dropped %zu unreferenced vertices", dropped));
}

// Refuses, cheapest and most basic first: too few vertices, zero-area
// triangles, two triangles on the same three vertices.
void refuse_degenerate(const CheckState& st) {
  const size_t nv = st.num_vertices(), nt = st.num_triangles();
  const std::vector<uint32_t>& tri = st.tri;
  if (nv < 4)
    throw bad_input(format(
        "surface has %zu distinct vertices in its triangles; a closed surface needs at least 4",
        nv));
  for (size_t t = 0; t < nt; ++t) {
    const uint32_t a = tri[3 * t], b = tri[3 * t + 1], c = tri[3 * t + 2];
    if (a == b || b == c || c == a || collinear(st.point(a), st.point(b), st.point(c)))
      throw bad_input(st.tri_name(t) + " has zero area (collinear or repeated vertices)");
  }
  // The same three vertices twice.
  std::vector<uint64_t> key(nt);
  for (size_t t = 0; t < nt; ++t) {
    uint32_t v[3] = {tri[3 * t], tri[3 * t + 1], tri[3 * t + 2]};
    std::sort(v, v + 3);
    // 3 x 21 bits would not hold large meshes: sort by a pair, compare fully.
    key[t] = (uint64_t(v[0]) << 32) | v[1];
  }
  std::vector<uint32_t> by(nt);
  std::iota(by.begin(), by.end(), 0u);
  auto third = [&](uint32_t t) {
    return std::max({tri[3 * size_t(t)], tri[3 * size_t(t) + 1], tri[3 * size_t(t) + 2]});
  };
  std::sort(by.begin(), by.end(), [&](uint32_t x, uint32_t y) {
    if (key[x] != key[y]) return key[x] < key[y];
    if (third(x) != third(y)) return third(x) < third(y);
    return x < y;
  });
  size_t best_a = 0, best_b = nt;
  for (size_t i = 1; i < nt; ++i)
    if (key[by[i]] == key[by[i - 1]] && third(by[i]) == third(by[i - 1]) && by[i] < best_b)
      best_a = by[i - 1], best_b = by[i];
  const std::vector<uint32_t>& input = st.input.triangles;
  if (best_b < nt)
    throw bad_input(format("triangles %zu and %zu use the same three vertices (%u, %u, %u)", best_a,
                           best_b, input[3 * best_b], input[3 * best_b + 1],
                           input[3 * best_b + 2]));
}

// Pairs the half-edges (st.opp, st.num_edges); refuses open and
// non-manifold edges, naming the one seen first in triangle order.
void match_edges(CheckState& st) {
  const std::vector<uint32_t>& tri = st.tri;
  const size_t nh = tri.size();
  std::vector<uint64_t> ekey(nh);
  for (size_t h = 0; h < nh; ++h) {
    const uint32_t a = tri[h], b = st.head(h);
    ekey[h] = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
  }
  std::vector<uint32_t> hs(nh);
  std::iota(hs.begin(), hs.end(), 0u);
  std::sort(hs.begin(), hs.end(),
            [&](uint32_t x, uint32_t y) { return ekey[x] != ekey[y] ? ekey[x] < ekey[y] : x < y; });
  std::vector<uint32_t>& opp = st.opp;
  opp.assign(nh, AabbTree::kNone);
  size_t bad_begin = nh, bad_end = nh;  // the offending group seen first in triangle order
  for (size_t i = 0; i < nh;) {
    size_t j = i + 1;
    while (j < nh && ekey[hs[j]] == ekey[hs[i]]) ++j;
    ++st.num_edges;
    if (j - i == 2) {
      opp[hs[i]] = hs[i + 1];
      opp[hs[i + 1]] = hs[i];
    } else if (bad_begin == nh || hs[i] < hs[bad_begin]) {
      bad_begin = i, bad_end = j;
    }
    i = j;
  }
  if (bad_begin == nh) return;
  const uint32_t h = hs[bad_begin];
  const uint32_t a = st.orig[std::min(tri[h], st.head(h))],
                 b = st.orig[std::max(tri[h], st.head(h))];
  if (bad_end - bad_begin == 1)
    throw bad_input(format("open boundary: edge (%u, %u) belongs to one triangle only, ", a, b) +
                    st.tri_name(h / 3));
  std::string list;
  for (size_t i = bad_begin; i < bad_end && i < bad_begin + 8; ++i)
    list += (list.empty() ? "" : ", ") + std::to_string(hs[i] / 3);
  if (bad_end - bad_begin > 8) list += ", ...";
  throw bad_input(
      format("non-manifold edge (%u, %u): shared by %zu triangles (", a, b, bad_end - bad_begin) +
      list + ")");
}

// Refuses non-manifold vertices: walks around each vertex across its
// edges; a second walk starting at the same vertex means a second fan.
void refuse_nonmanifold_vertices(const CheckState& st) {
  const std::vector<uint32_t>& tri = st.tri;
  const size_t nh = tri.size();
  std::vector<uint8_t> seen(nh, 0);  // corners, indexed like half-edges
  // Per vertex: the first triangle of its first fan.
  std::vector<uint32_t> fan_of(st.num_vertices(), AabbTree::kNone);
  for (size_t c0 = 0; c0 < nh; ++c0) {
    if (seen[c0]) continue;
    const uint32_t v = tri[c0];
    if (fan_of[v] != AabbTree::kNone)
      throw bad_input(
          format("non-manifold vertex %u: its triangles form more than one fan (", st.orig[v]) +
          format("triangles %u and %zu are not connected around it)", fan_of[v], c0 / 3));
    fan_of[v] = uint32_t(c0 / 3);
    size_t c = c0, out = c0;  // corner, and the half-edge leaving it we cross
    do {
      seen[c] = 1;
      const size_t g = st.opp[out], t2 = g / 3;
      size_t j2 = 0;
      while (tri[3 * t2 + j2] != v) ++j2;
      c = 3 * t2 + j2;
      // The two half-edges of t2 at v: 3t2+j2 (leaving) and 3t2+(j2+2)%3 (arriving).
      const size_t leave = 3 * t2 + j2, arrive = 3 * t2 + (j2 + 2) % 3;
      out = (g == leave) ? arrive : leave;
    } while (c != c0);
  }
}

// Finds the shells and orients each consistently, breadth-first over
// edges (st.shell, st.shell_first, st.flip); refuses a shell that cannot
// be. Across an edge two triangles agree iff they run it in opposite
// directions.
void orient_consistently(CheckState& st) {
  const std::vector<uint32_t>& tri = st.tri;
  const size_t nt = st.num_triangles();
  std::vector<uint8_t>& flip = st.flip;
  std::vector<uint32_t>& shell = st.shell;
  flip.assign(nt, 0);
  shell.assign(nt, AabbTree::kNone);
  std::vector<uint32_t> queue;
  queue.reserve(nt);
  for (size_t t0 = 0; t0 < nt; ++t0) {
    if (shell[t0] != AabbTree::kNone) continue;
    const uint32_t id = uint32_t(st.shell_first.size());
    st.shell_first.push_back(uint32_t(t0));
    shell[t0] = id;
    queue.assign(1, uint32_t(t0));
    for (size_t qi = 0; qi < queue.size(); ++qi) {
      const uint32_t t = queue[qi];
      for (int k = 0; k < 3; ++k) {
        const size_t h = 3 * size_t(t) + k, g = st.opp[h], t2 = g / 3;
        const uint8_t want = flip[t] ^ uint8_t(tri[h] == tri[g]);  // same direction: differ
        if (shell[t2] == AabbTree::kNone) {
          shell[t2] = id;
          flip[t2] = want;
          queue.push_back(uint32_t(t2));
        } else if (flip[t2] != want) {
          throw bad_input(format("shell %u cannot be oriented consistently (Moebius-like): ", id) +
                          st.tri_name(t) + " and " + st.tri_name(t2) +
                          format(" disagree across edge (%u, %u)",
                                 st.orig[std::min(tri[h], st.head(h))],
                                 st.orig[std::max(tri[h], st.head(h))]));
        }
      }
    }
  }
}

// Do the distinct triangles i and j meet anywhere but at the vertices
// they share? Decided exactly.
bool triangles_meet(const CheckState& st, size_t i, size_t j) {
  const uint32_t* ti = &st.tri[3 * i];
  const uint32_t* tj = &st.tri[3 * j];
  auto V = [&](uint32_t v) { return st.point(v); };
  // Shared vertices: ti[a] == tj[b].
  int na = 0, sa[3], sb[3];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (ti[a] == tj[b]) sa[na] = a, sb[na] = b, ++na;
  if (na == 0)
    return triangles_intersect(V(ti[0]), V(ti[1]), V(ti[2]), V(tj[0]), V(tj[1]), V(tj[2]));
  if (na == 1)
    return triangles_overlap_at_vertex(V(ti[sa[0]]), V(ti[(sa[0] + 1) % 3]), V(ti[(sa[0] + 2) % 3]),
                                       V(tj[(sb[0] + 1) % 3]), V(tj[(sb[0] + 2) % 3]));
  // Two (three were refused by refuse_degenerate).
  return triangles_overlap_at_edge(V(ti[sa[0]]), V(ti[sa[1]]), V(ti[3 - sa[0] - sa[1]]),
                                   V(tj[3 - sb[0] - sb[1]]));
}

// Refuses self-intersections, exact, with candidates from the box
// tree; the first pair (i, j > i) in triangle order is named. On all
// threads, in runs of triangles: the earliest run with a pair has the
// first one, whatever the thread count, and a run stops once an earlier
// one has found a pair.
void refuse_self_intersections(const CheckState& st, unsigned threads) {
  const size_t nt = st.num_triangles();
  constexpr size_t kNoPair = ~size_t(0);
  std::atomic<size_t> first_i{kNoPair};
  std::vector<std::pair<size_t, uint32_t>> found;  // per run: its first pair
  const size_t runs = std::max<size_t>(1, std::min<size_t>(64, nt / 4096));
  found.assign(runs, {kNoPair, 0});
  parallel_for(runs, threads, 1, [&](size_t begin, size_t end) {
    std::vector<uint32_t> cand;
    for (size_t r = begin; r < end; ++r) {
      for (size_t i = nt * r / runs; i < nt * (r + 1) / runs; ++i) {
        if (i > first_i.load(std::memory_order_relaxed)) break;
        const uint32_t* ti = &st.tri[3 * i];
        double lo[3], hi[3];
        for (int k = 0; k < 3; ++k) {
          lo[k] = std::min({st.point(ti[0])[k], st.point(ti[1])[k], st.point(ti[2])[k]});
          hi[k] = std::max({st.point(ti[0])[k], st.point(ti[1])[k], st.point(ti[2])[k]});
        }
        cand.clear();
        st.tree.for_each_in_box(lo, hi, [&](uint32_t j, const double*) {
          if (j > i) cand.push_back(j);
        });
        std::sort(cand.begin(), cand.end());
        const auto hit = std::find_if(cand.begin(), cand.end(),
                                      [&](uint32_t j) { return triangles_meet(st, i, j); });
        if (hit == cand.end()) continue;
        found[r] = {i, *hit};
        size_t seen = first_i.load(std::memory_order_relaxed);
        while (i < seen && !first_i.compare_exchange_weak(seen, i, std::memory_order_relaxed)) {
        }
        break;
      }
    }
  });
  for (const auto& [i, j] : found)
    if (i != kNoPair)
      throw bad_input("self-intersection: " + st.tri_name(i) + " and " + st.tri_name(j) +
                      " intersect");
}

// The nesting depth of each shell (st.depth): exact ray parity from
// one of its vertices against the other shells (which do not pass through
// it).
void nest_shells(CheckState& st) {
  const size_t ns = st.num_shells();
  st.depth.assign(ns, 0);
  if (ns <= 1) return;
  std::vector<uint8_t> parity(ns, 0);
  std::vector<uint32_t> touched;
  for (size_t sh = 0; sh < ns; ++sh) {
    const double* p = st.point(st.tri[3 * size_t(st.shell_first[sh])]);
    touched.clear();
    for_each_ray_crossing(st.tree, p, 0, +1, [&](uint32_t t, const double*) {
      const uint32_t other = st.shell[t];
      if (other == sh) return;
      if (!parity[other]) touched.push_back(other);
      parity[other] ^= 1;
    });
    for (uint32_t o : touched) {
      st.depth[sh] += parity[o];
      parity[o] = 0;
    }
  }
}

// Per shell, as orient_consistently left it: six times its signed volume
// (about one of its vertices, to keep the terms small) with a bound on its
// rounding error, its largest triangle and its triangle count.
struct ShellSums {
  std::vector<double> vol, err;
  std::vector<double> best_area;  // (twice the area)^2 of big
  std::vector<uint32_t> big;
  std::vector<size_t> count;
};

ShellSums sum_shells(const CheckState& st) {
  const std::vector<uint32_t>& tri = st.tri;
  const std::vector<uint8_t>& flip = st.flip;
  const size_t ns = st.num_shells();
  ShellSums sums{std::vector<double>(ns, 0), std::vector<double>(ns, 0),
                 std::vector<double>(ns, -1), std::vector<uint32_t>(ns, 0),
                 std::vector<size_t>(ns, 0)};
  auto mag = [](const double* x) {
    return std::max({std::fabs(x[0]), std::fabs(x[1]), std::fabs(x[2])});
  };
  for (size_t t = 0; t < st.num_triangles(); ++t) {
    const uint32_t sh = st.shell[t];
    ++sums.count[sh];
    const double* o = st.point(tri[3 * size_t(st.shell_first[sh])]);
    const double* a = st.point(tri[3 * t]);
    const double* b = st.point(tri[3 * t + (flip[t] ? 2 : 1)]);
    const double* c = st.point(tri[3 * t + (flip[t] ? 1 : 2)]);
    double u[3], v[3], w[3], e1[3], e2[3];
    for (int k = 0; k < 3; ++k)
      u[k] = a[k] - o[k], v[k] = b[k] - o[k], w[k] = c[k] - o[k], e1[k] = b[k] - a[k],
      e2[k] = c[k] - a[k];
    sums.vol[sh] += u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
                    u[2] * (v[0] * w[1] - v[1] * w[0]);
    sums.err[sh] += 6 * mag(u) * mag(v) * mag(w);
    const double n0 = e1[1] * e2[2] - e1[2] * e2[1], n1 = e1[2] * e2[0] - e1[0] * e2[2],
                 n2 = e1[0] * e2[1] - e1[1] * e2[0];
    const double area2 = n0 * n0 + n1 * n1 + n2 * n2;
    if (area2 > sums.best_area[sh]) sums.best_area[sh] = area2, sums.big[sh] = uint32_t(t);
  }
  return sums;
}

// Does shell sh, as orient_consistently left it, face outward? Its signed
// volume says, unless rounding could have changed its sign; then the side
// of its largest triangle on which its centroid is inside, decided exactly.
bool faces_outward(const CheckState& st, const ShellSums& sums, size_t sh) {
  const double bound = (double(sums.count[sh]) + 16) * 2.3e-16 * sums.err[sh];
  if (std::fabs(sums.vol[sh]) > bound) return sums.vol[sh] > 0;
  const std::vector<uint32_t>& tri = st.tri;
  const size_t t = sums.big[sh];
  double tp[9], centroid[3];
  const uint32_t corner[3] = {tri[3 * t], tri[3 * t + (st.flip[t] ? 2 : 1)],
                              tri[3 * t + (st.flip[t] ? 1 : 2)]};
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k) tp[3 * j + k] = st.point(corner[j])[k];
  for (int k = 0; k < 3; ++k) centroid[k] = (tp[k] + tp[3 + k] + tp[6 + k]) / 3;
  bool odd = false;
  for_each_ray_crossing(st.tree, centroid, 0, +1, [&](uint32_t t2, const double*) {
    if (st.shell[t2] == sh) odd = !odd;
  });
  // Inside the shell just behind the triangle iff it faces outward.
  return odd == (inside_detail::side_perturbed(tp, centroid) < 0);
}

// Turns each shell to face away from the domain: outward at even depth,
// into the void at odd depth (st.flip, and the sign of sums.vol).
void orient_away_from_domain(CheckState& st, ShellSums& sums) {
  for (size_t sh = 0; sh < st.num_shells(); ++sh) {
    const bool want_outward = st.depth[sh] % 2 == 0;
    if (faces_outward(st, sums, sh) != want_outward) {
      sums.vol[sh] = -sums.vol[sh];
      for (size_t t = 0; t < st.num_triangles(); ++t)
        if (st.shell[t] == sh) st.flip[t] ^= 1;
    }
  }
}

// Applies the flips to st.tri and fills in the report (which already has
// the weld's repairs).
void write_report(CheckState& st, const ShellSums& sums, SurfaceReport& rep) {
  const size_t nv = st.num_vertices(), nt = st.num_triangles(), ns = st.num_shells();
  std::vector<size_t> flipped(ns, 0), shell_vertices(ns, 0);
  for (size_t t = 0; t < nt; ++t) {
    flipped[st.shell[t]] += st.flip[t];
    if (st.flip[t]) std::swap(st.tri[3 * t + 1], st.tri[3 * t + 2]);
  }
  std::vector<uint32_t> vshell(nv, AabbTree::kNone);
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) vshell[st.tri[3 * t + k]] = st.shell[t];
  for (size_t v = 0; v < nv; ++v) ++shell_vertices[vshell[v]];
  rep.vertices = nv;
  rep.edges = st.num_edges;
  rep.triangles = nt;
  rep.shells = ns;
  rep.euler = (long long)nv - (long long)st.num_edges + (long long)nt;
  for (int k = 0; k < 3; ++k) rep.lo[k] = st.tree.lo()[k], rep.hi[k] = st.tree.hi()[k];
  for (size_t sh = 0; sh < ns; ++sh) {
    const size_t count = sums.count[sh];
    SurfaceShell info;
    info.triangles = count;
    info.vertices = shell_vertices[sh];
    info.depth = st.depth[sh];
    info.euler = (long long)info.vertices - (long long)(3 * count / 2) + (long long)count;
    info.volume = sums.vol[sh] / 6;
    rep.volume += info.volume;
    if (st.depth[sh] % 2)
      ++rep.voids;
    else
      ++rep.components;
    rep.shell.push_back(info);
    if (flipped[sh] == count)
      rep.repairs.push_back(format("reoriented shell %zu (%zu triangles)", sh, count));
    else if (flipped[sh] > 0)
      rep.repairs.push_back(
          format("flipped %zu of the %zu triangles of shell %zu to orient it consistently",
                 flipped[sh], count, sh));
  }
}

}  // namespace surface_check_detail

// The steps, in the order of surface_check.h; each refusal throws.
SurfaceReport check_surface(Surface& s, const SurfaceCheckOptions& options) {
  using namespace surface_check_detail;
  refuse_malformed(s);
  SurfaceReport rep;
  CheckState st(s);
  weld(s, st, rep.repairs);
  try {  // what `--repair` can mesh: say so
    refuse_degenerate(st);
    match_edges(st);
    refuse_nonmanifold_vertices(st);
    orient_consistently(st);
    st.tree.build(st.pts.data(), st.num_vertices(), st.tri.data(), st.num_triangles());
    if (!options.allow_self_intersections)
      refuse_self_intersections(st, threads_or_all(options.threads));
  } catch (const Error& e) {
    throw Error(e.code(), e.what() + std::string(kRepairHint));
  }
  nest_shells(st);
  ShellSums sums = sum_shells(st);
  orient_away_from_domain(st, sums);
  write_report(st, sums, rep);
  // Written back only now: a refused surface is left as it was.
  s.points.swap(st.pts);
  s.triangles.swap(st.tri);
  return rep;
}

std::vector<uint32_t> first_copies(const Surface& s, size_t* welded) {
  const size_t n = s.num_vertices();
  std::vector<uint32_t> order(n), first(n);
  std::iota(order.begin(), order.end(), 0u);
  const double* P = s.points.data();
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    for (int k = 0; k < 3; ++k)
      if (P[3 * a + k] != P[3 * b + k]) return P[3 * a + k] < P[3 * b + k];
    return a < b;
  });
  size_t copies = 0;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t v = order[i];
    if (i > 0 && P[3 * v] == P[3 * order[i - 1]] && P[3 * v + 1] == P[3 * order[i - 1] + 1] &&
        P[3 * v + 2] == P[3 * order[i - 1] + 2]) {
      first[v] = first[order[i - 1]];
      ++copies;
    } else {
      first[v] = v;
    }
  }
  if (welded) *welded = copies;
  return first;
}

}  // namespace vtm
