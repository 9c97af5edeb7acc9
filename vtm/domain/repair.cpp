// Compiled as part of vtm.cpp. See repair.h.
#include "repair.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "../util/parallel.h"
#include "surface_check.h"

namespace vtm {

namespace repair_detail {

// A piece of the solid on the volume grid has at least this many cells.
constexpr size_t kPieceCells = 27;
// A loop is a hole to cap where |w - 1/2| is below this at its centroid.
constexpr double kCapLevel = 0.25;
// The rings of a cap, and its vertices, at most.
constexpr int kCapRings = 32;
constexpr size_t kCapVertices = 4096;

inline void sub3(const double* a, const double* b, double* out) {
  for (int k = 0; k < 3; ++k) out[k] = a[k] - b[k];
}
inline void cross3(const double* u, const double* v, double* out) {
  out[0] = u[1] * v[2] - u[2] * v[1];
  out[1] = u[2] * v[0] - u[0] * v[2];
  out[2] = u[0] * v[1] - u[1] * v[0];
}
inline double norm3(const double* u) { return std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]); }

// Twice the area vector of triangle t of s.
void area_vector(const Surface& s, size_t t, double* n) {
  const double* a = &s.points[3 * size_t(s.triangles[3 * t])];
  const double* b = &s.points[3 * size_t(s.triangles[3 * t + 1])];
  const double* c = &s.points[3 * size_t(s.triangles[3 * t + 2])];
  double u[3], v[3];
  sub3(b, a, u);
  sub3(c, a, v);
  cross3(u, v, n);
}

// Step 1: the input welded (vertices kept in place, indices to first
// copies), without triangles that have two equal corners, each triangle
// once.
Surface welded_triangles(const Surface& input, RepairReport& r) {
  for (size_t i = 0; i < input.points.size(); ++i)
    if (!std::isfinite(input.points[i]))
      throw Error(Error::Code::BadInput, "vertex " + std::to_string(i / 3) +
                                             " has a coordinate that is not a finite number");
  for (size_t i = 0; i < input.triangles.size(); ++i)
    if (input.triangles[i] >= input.num_vertices())
      throw Error(Error::Code::BadInput, "triangle " + std::to_string(i / 3) + ": vertex index " +
                                             std::to_string(input.triangles[i]) +
                                             " out of range (" +
                                             std::to_string(input.num_vertices()) + " vertices)");
  const std::vector<uint32_t> first = first_copies(input, &r.welded_vertices);
  // A triangle repeated on the same three vertices (in either orientation)
  // is one: copies facing each other would cancel in w and open a hole.
  std::vector<std::pair<std::array<uint32_t, 3>, uint32_t>> corners;
  for (size_t t = 0; t < input.num_triangles(); ++t) {
    std::array<uint32_t, 3> v = {first[input.triangles[3 * t]], first[input.triangles[3 * t + 1]],
                                 first[input.triangles[3 * t + 2]]};
    if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) {
      ++r.degenerate_triangles;
      continue;
    }
    std::sort(v.begin(), v.end());
    corners.push_back({v, uint32_t(t)});
  }
  std::sort(corners.begin(), corners.end());
  std::vector<uint8_t> keep(input.num_triangles(), 0);
  for (size_t i = 0; i < corners.size(); ++i) {
    if (i > 0 && corners[i].first == corners[i - 1].first) {
      ++r.duplicate_triangles;
      continue;
    }
    keep[corners[i].second] = 1;
  }
  Surface s;
  s.points = input.points;
  for (size_t t = 0; t < input.num_triangles(); ++t)
    if (keep[t])
      for (int k = 0; k < 3; ++k) s.triangles.push_back(first[input.triangles[3 * t + k]]);
  return s;
}

// The triangles around every undirected edge: (edge key, triangle << 2 |
// corner), sorted by key, so that those of one edge are adjacent.
struct EdgeUse {
  uint64_t key;
  uint32_t triangle;
  uint8_t corner;  // the edge runs from corner to corner + 1
  bool operator<(const EdgeUse& o) const {
    return key < o.key || (key == o.key && triangle < o.triangle);
  }
};

std::vector<EdgeUse> edge_uses(const Surface& s) {
  std::vector<EdgeUse> uses;
  uses.reserve(s.triangles.size());
  for (uint32_t t = 0; t < s.num_triangles(); ++t)
    for (uint8_t k = 0; k < 3; ++k) {
      const uint64_t a = s.triangles[3 * t + k], b = s.triangles[3 * t + (k + 1) % 3];
      uses.push_back({std::min(a, b) << 32 | std::max(a, b), t, k});
    }
  std::sort(uses.begin(), uses.end());
  return uses;
}

void flip(Surface& s, size_t t) { std::swap(s.triangles[3 * t + 1], s.triangles[3 * t + 2]); }

// The sign each piece's volume should have: + (a solid) or - (a void).
// Pieces are placed by decreasing size; one lying (by 95% of its area)
// where the pieces placed before it give w >= 1/2 is a void inside them,
// as nested shells are for the validated surfaces; others are solids (an
// overlapping shell adds to the union). With many pieces (a soup of loose
// triangles), all are solids.
std::vector<int8_t> piece_signs(const Surface& s, const std::vector<uint32_t>& piece,
                                const std::vector<double>& volume) {
  constexpr size_t kMostPieces = 64;
  constexpr double kNestedShare = 0.95;
  std::vector<int8_t> sign(volume.size(), 1);
  if (volume.size() < 2 || volume.size() > kMostPieces) return sign;
  std::vector<uint32_t> by_size(volume.size());
  for (uint32_t p = 0; p < by_size.size(); ++p) by_size[p] = p;
  std::stable_sort(by_size.begin(), by_size.end(), [&](uint32_t a, uint32_t b) {
    return std::abs(volume[a]) > std::abs(volume[b]);
  });
  Surface placed;
  placed.points = s.points;
  for (size_t i = 0; i < by_size.size(); ++i) {
    const uint32_t p = by_size[i];
    if (i > 0) {
      const WindingNumber w(placed);
      double nested = 0, all = 0;
      for (size_t t = 0; t < s.num_triangles(); ++t) {
        if (piece[t] != p) continue;
        double n[3], c[3] = {0, 0, 0};
        area_vector(s, t, n);
        for (int v = 0; v < 3; ++v)
          for (int k = 0; k < 3; ++k) c[k] += s.points[3 * size_t(s.triangles[3 * t + v]) + k] / 3;
        all += norm3(n);
        if (w.inside(c)) nested += norm3(n);
      }
      if (nested > kNestedShare * all) sign[p] = -1;
    }
    for (size_t t = 0; t < s.num_triangles(); ++t) {
      if (piece[t] != p) continue;
      const uint32_t* v = &s.triangles[3 * t];
      // As it will be oriented: its volume's sign made sign[p].
      if ((volume[p] < 0) == (sign[p] < 0))
        placed.triangles.insert(placed.triangles.end(), {v[0], v[1], v[2]});
      else
        placed.triangles.insert(placed.triangles.end(), {v[0], v[2], v[1]});
    }
  }
  return sign;
}

// Step 2: consistent orientation across the edges of exactly two
// triangles, then each piece outward, or inward when it is a void (see
// piece_signs).
void orient(Surface& s, RepairReport& r) {
  const size_t nt = s.num_triangles();
  const std::vector<EdgeUse> uses = edge_uses(s);
  // The neighbour across each manifold edge: (triangle, other, same
  // direction?) both ways.
  std::vector<std::vector<std::pair<uint32_t, bool>>> next(nt);
  for (size_t i = 0; i < uses.size();) {
    size_t j = i;
    while (j < uses.size() && uses[j].key == uses[i].key) ++j;
    if (j - i == 2) {
      const EdgeUse &x = uses[i], &y = uses[i + 1];
      const bool same =
          s.triangles[3 * x.triangle + x.corner] == s.triangles[3 * y.triangle + y.corner];
      next[x.triangle].push_back({y.triangle, same});
      next[y.triangle].push_back({x.triangle, same});
    }
    i = j;
  }
  std::vector<uint32_t> piece(nt, UINT32_MAX);
  std::vector<uint8_t> flipped(nt, 0);
  std::vector<uint32_t> queue;
  std::vector<double> volume;
  for (uint32_t seed = 0; seed < nt; ++seed) {
    if (piece[seed] != UINT32_MAX) continue;
    const uint32_t id = uint32_t(volume.size());
    piece[seed] = id;
    queue.assign(1, seed);
    for (size_t q = 0; q < queue.size(); ++q) {
      const uint32_t t = queue[q];
      for (const auto& [u, same] : next[t]) {
        if (piece[u] != UINT32_MAX) continue;  // conflicts (non-orientable) are left
        piece[u] = id;
        // Consistent when the shared edge runs in opposite directions.
        flipped[u] = uint8_t(flipped[t] ^ uint8_t(same));
        queue.push_back(u);
      }
    }
    volume.push_back(0);
  }
  for (uint32_t t = 0; t < nt; ++t)
    if (flipped[t]) flip(s, t);
  // Volumes relative to each piece's first vertex (a translation does not
  // change a closed piece's volume, and keeps the open ones' sign stable).
  std::vector<uint32_t> origin(volume.size(), UINT32_MAX);
  for (uint32_t t = 0; t < nt; ++t) {
    if (origin[piece[t]] == UINT32_MAX) origin[piece[t]] = s.triangles[3 * t];
    const double* o = &s.points[3 * size_t(origin[piece[t]])];
    double a[3], b[3], c[3], bc[3];
    sub3(&s.points[3 * size_t(s.triangles[3 * t])], o, a);
    sub3(&s.points[3 * size_t(s.triangles[3 * t + 1])], o, b);
    sub3(&s.points[3 * size_t(s.triangles[3 * t + 2])], o, c);
    cross3(b, c, bc);
    volume[piece[t]] += (a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2]) / 6;
  }
  const std::vector<int8_t> sign = piece_signs(s, piece, volume);
  for (uint32_t t = 0; t < nt; ++t)
    if ((volume[piece[t]] < 0) != (sign[piece[t]] < 0)) {
      flip(s, t);
      flipped[t] ^= 1;
    }
  r.pieces = volume.size();
  for (uint32_t t = 0; t < nt; ++t) r.flipped_triangles += flipped[t];
  for (double v : volume) r.oriented_volume += std::abs(v);
}

// The sides of triangle (a, b, c) a tiny offset along its normal away from
// its centroid: bit 0 set when behind it is inside, bit 1 in front; 0 for
// a triangle of zero area (it bounds nothing).
uint8_t triangle_sides(const double* a, const double* b, const double* c, const WindingNumber& w) {
  double u[3], v[3], n[3];
  sub3(b, a, u);
  sub3(c, a, v);
  cross3(u, v, n);
  const double len = norm3(n);
  if (!(len > 0)) return 0;
  double e[3], longest = std::max(norm3(u), norm3(v));
  sub3(c, b, e);
  longest = std::max(longest, norm3(e));
  // An offset far below the triangle's size, far above rounding.
  const double h = 1e-4 * longest / len;
  double behind[3], front[3];
  for (int k = 0; k < 3; ++k) {
    const double centre = (a[k] + b[k] + c[k]) / 3;
    behind[k] = centre - h * n[k];
    front[k] = centre + h * n[k];
  }
  return uint8_t(w.inside(behind) | (w.inside(front) << 1));
}

// Step 3: which side of every triangle is inside; the kept ones, facing out.
Surface kept_triangles(const Surface& s, const WindingNumber& w, unsigned threads,
                       RepairReport& r) {
  const size_t nt = s.num_triangles();
  std::vector<uint8_t> sides(nt);  // bit 0: behind inside, bit 1: in front inside
  parallel_for(nt, threads, 256, [&](size_t lo, size_t hi) {
    for (size_t t = lo; t < hi; ++t) {
      const uint32_t* v = &s.triangles[3 * t];
      sides[t] = triangle_sides(&s.points[3 * size_t(v[0])], &s.points[3 * size_t(v[1])],
                                &s.points[3 * size_t(v[2])], w);
    }
  });
  Surface kept;
  kept.points = s.points;
  for (size_t t = 0; t < nt; ++t) {
    double n[3];
    area_vector(s, t, n);
    const double area = norm3(n) / 2;
    r.input_area += area;
    if (sides[t] == 3) {
      ++r.buried;
      continue;
    }
    if (sides[t] == 0) {
      ++r.outside;
      continue;
    }
    r.kept_area += area;
    const uint32_t* v = &s.triangles[3 * t];
    if (sides[t] == 1) {
      ++r.kept;
      kept.triangles.insert(kept.triangles.end(), {v[0], v[1], v[2]});
    } else {
      ++r.kept_reversed;
      kept.triangles.insert(kept.triangles.end(), {v[0], v[2], v[1]});
    }
  }
  return kept;
}

// Step 4: the kept triangles' boundary edges (of one triangle) in loops,
// each a list of vertices (the loop closes from the last to the first).
std::vector<std::vector<uint32_t>> hole_loops(const Surface& kept, RepairReport& r) {
  const std::vector<EdgeUse> uses = edge_uses(kept);
  std::vector<std::pair<uint32_t, uint32_t>> open;  // directed: from, to
  for (size_t i = 0; i < uses.size();) {
    size_t j = i;
    while (j < uses.size() && uses[j].key == uses[i].key) ++j;
    if (j - i == 1) {
      const EdgeUse& e = uses[i];
      const uint32_t a = kept.triangles[3 * e.triangle + e.corner];
      const uint32_t b = kept.triangles[3 * e.triangle + (e.corner + 1) % 3];
      open.push_back({a, b});
      double d[3];
      sub3(&kept.points[3 * size_t(a)], &kept.points[3 * size_t(b)], d);
      r.hole_length += norm3(d);
    } else if (j - i > 2) {
      ++r.nonmanifold_edges;
    }
    i = j;
  }
  r.hole_edges = open.size();
  // Loops: follow from -> to; a vertex with several open edges out is
  // walked through each in turn, so every edge is in exactly one loop.
  std::sort(open.begin(), open.end());
  std::vector<uint8_t> walked(open.size(), 0);
  std::vector<std::vector<uint32_t>> loops;
  for (size_t start = 0; start < open.size(); ++start) {
    if (walked[start]) continue;
    ++r.holes;
    loops.emplace_back();
    size_t e = start;
    while (!walked[e]) {
      walked[e] = 1;
      loops.back().push_back(open[e].first);
      const uint32_t to = open[e].second;
      auto it = std::lower_bound(open.begin(), open.end(), std::make_pair(to, uint32_t(0)));
      while (it != open.end() && it->first == to && walked[size_t(it - open.begin())]) ++it;
      if (it == open.end() || it->first != to) break;
      e = size_t(it - open.begin());
    }
  }
  return loops;
}

// The point where w = 1/2 on the segment x + s d, |s| <= reach, nearest
// x, by bisection between the samples that bracket it; x itself when none
// do.
void onto_level_set(const WindingNumber& w, const double* d, double reach, double* x) {
  auto w_at = [&](double s) {
    const double q[3] = {x[0] + s * d[0], x[1] + s * d[1], x[2] + s * d[2]};
    return w.at(q, WindingNumber::kFineAccuracy) - 0.5;
  };
  // All at the fine accuracy: near the level set the fast one's error
  // (up to 0.04) would pick the wrong sign. Brackets from reach / 64 out,
  // doubling, both ways (the level set is usually near x).
  const bool positive = w_at(0) > 0;
  double lo = 0, hi = 0, tested = 0;  // +-tested: on x's side
  bool found = false;
  for (double step = reach / 64; step <= reach && !found; tested = step, step *= 2)
    for (double s : {step, -step})
      if ((w_at(s) > 0) != positive) {
        lo = s > 0 ? tested : -tested, hi = s, found = true;
        break;
      }
  if (!found) return;
  for (int it = 0; it < 16; ++it) {  // to reach / 2^22
    const double mid = 0.5 * (lo + hi);
    ((w_at(mid) > 0) == positive ? lo : hi) = mid;
  }
  const double s = 0.5 * (lo + hi);
  for (int k = 0; k < 3; ++k) x[k] += s * d[k];
}

// A cap over one hole loop: rings of vertices shrinking from the loop to
// its centroid, each moved along the loop's mean normal onto w = 1/2 (the
// surface the winding number spans there), joined ring to ring by strips
// and to the centre by a fan. The loop's own edges stay; the cap continues
// the kept triangles' orientation. Empty when w at the centroid is far
// from 1/2: the loop is a cut along a self-intersection, its cap inside the
// solid (or outside it). New vertices are numbered from `first`.
struct Cap {
  std::vector<double> points;
  std::vector<uint32_t> triangles;
};
Cap hole_cap(const Surface& kept, const std::vector<uint32_t>& loop, uint32_t first,
             const WindingNumber& w) {
  Cap cap;
  const size_t m = loop.size();
  if (m < 3) return cap;
  auto P = [&](uint32_t v) { return &kept.points[3 * size_t(v)]; };
  double c[3] = {0, 0, 0}, normal[3] = {0, 0, 0}, length = 0;
  for (uint32_t v : loop)
    for (int k = 0; k < 3; ++k) c[k] += P(v)[k] / double(m);
  for (size_t i = 0; i < m; ++i) {
    // (b, a, c) continues the kept triangles across the loop edge (a, b).
    const double *a = P(loop[i]), *b = P(loop[(i + 1) % m]);
    double u[3], v[3], n[3];
    sub3(a, b, u);
    sub3(c, b, v);
    cross3(u, v, n);
    for (int k = 0; k < 3; ++k) normal[k] += n[k];
    length += norm3(u);
  }
  const double nn = norm3(normal);
  if (!(nn > 0) || !(length > 0)) return cap;
  for (double& x : normal) x /= nn;
  if (std::abs(w.at(c, WindingNumber::kFineAccuracy) - 0.5) > kCapLevel) return cap;
  double radius = 0;
  for (uint32_t v : loop) {
    double d[3];
    sub3(P(v), c, d);
    radius = std::max(radius, norm3(d));
  }
  // Rings about one loop edge apart, at most kCapRings, and at most
  // kCapVertices vertices in all (each costs a few dozen fine evaluations
  // of w; a long loop gets wider rings).
  const double most = std::max(1.0, std::min(double(kCapRings), double(kCapVertices) / double(m)));
  const int rings = int(std::clamp(std::round(radius / (length / double(m))), 1.0, most));
  auto id = [&](int ring, size_t i) -> uint32_t {  // ring 0 is the loop
    return ring == 0 ? loop[i % m] : first + uint32_t(size_t(ring - 1) * m + i % m);
  };
  for (int ring = 1; ring < rings; ++ring) {
    const double t = double(ring) / rings;
    for (size_t i = 0; i < m; ++i) {
      double x[3];
      for (int k = 0; k < 3; ++k) x[k] = (1 - t) * P(loop[i])[k] + t * c[k];
      onto_level_set(w, normal, radius, x);
      cap.points.insert(cap.points.end(), x, x + 3);
    }
  }
  double centre[3] = {c[0], c[1], c[2]};
  onto_level_set(w, normal, radius, centre);
  cap.points.insert(cap.points.end(), centre, centre + 3);
  const uint32_t centre_id = first + uint32_t(size_t(rings - 1) * m);
  for (int ring = 0; ring + 1 < rings; ++ring)
    for (size_t i = 0; i < m; ++i) {
      const uint32_t a = id(ring, i), b = id(ring, i + 1), a2 = id(ring + 1, i),
                     b2 = id(ring + 1, i + 1);
      cap.triangles.insert(cap.triangles.end(), {b, a, a2, b, a2, b2});
    }
  for (size_t i = 0; i < m; ++i)
    cap.triangles.insert(cap.triangles.end(), {id(rings - 1, i + 1), id(rings - 1, i), centre_id});
  return cap;
}

// Step 5: every hole loop capped (hole_cap); the cuts along
// self-intersections are not.
void fill_holes(Surface& kept, const std::vector<std::vector<uint32_t>>& loops,
                const WindingNumber& w, unsigned threads, RepairReport& r) {
  std::vector<Cap> caps(loops.size());
  // New vertices numbered from kNewVertex in parallel, then shifted into
  // place in loop order.
  constexpr uint32_t kNewVertex = 0x80000000u;
  parallel_for(loops.size(), threads, 1, [&](size_t lo, size_t hi) {
    for (size_t l = lo; l < hi; ++l) caps[l] = hole_cap(kept, loops[l], kNewVertex, w);
  });
  for (size_t l = 0; l < loops.size(); ++l) {
    if (caps[l].triangles.empty()) continue;
    const uint32_t shift = uint32_t(kept.num_vertices());
    for (uint32_t v : caps[l].triangles)
      kept.triangles.push_back(v & kNewVertex ? (v & ~kNewVertex) + shift : v);
    kept.points.insert(kept.points.end(), caps[l].points.begin(), caps[l].points.end());
    ++r.filled_holes;
    r.fill_triangles += caps[l].triangles.size() / 3;
  }
}

// The vertices no triangle uses dropped, the others kept in order.
void drop_unused_vertices(Surface& s) {
  std::vector<uint32_t> index(s.num_vertices(), UINT32_MAX);
  for (uint32_t v : s.triangles) index[v] = 0;
  uint32_t next = 0;
  for (size_t v = 0; v < index.size(); ++v)
    if (index[v] == 0) {
      index[v] = next;
      for (int k = 0; k < 3; ++k) s.points[3 * size_t(next) + k] = s.points[3 * v + k];
      ++next;
    }
  s.points.resize(3 * size_t(next));
  for (uint32_t& v : s.triangles) v = index[v];
}

// The volume of {w >= 1/2}: the cell centres of a grid over the bounding
// box counted, cells cubes of side (longest side) / cells; and its pieces,
// the inside cells joined across faces.
void winding_volume(const Surface& s, const WindingNumber& w, int cells, unsigned threads,
                    RepairReport& r) {
  if (s.triangles.empty()) return;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (uint32_t v : s.triangles)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], s.points[3 * size_t(v) + k]);
      hi[k] = std::max(hi[k], s.points[3 * size_t(v) + k]);
    }
  const double side = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]}) / cells;
  if (!(side > 0)) return;
  int n[3];
  for (int k = 0; k < 3; ++k) n[k] = std::max(1, int(std::ceil((hi[k] - lo[k]) / side)));
  const size_t columns = size_t(n[1]) * size_t(n[2]);
  std::vector<uint8_t> in(columns * size_t(n[0]), 0);  // x fastest
  parallel_for(columns, threads, 8, [&](size_t a, size_t b) {
    for (size_t c = a; c < b; ++c) {
      const int j = int(c % size_t(n[1])), k = int(c / size_t(n[1]));
      for (int i = 0; i < n[0]; ++i) {
        const double p[3] = {lo[0] + (i + 0.5) * side, lo[1] + (j + 0.5) * side,
                             lo[2] + (k + 0.5) * side};
        in[c * size_t(n[0]) + size_t(i)] = uint8_t(w.inside(p));
      }
    }
  });
  size_t total = 0;
  for (uint8_t c : in) total += c;
  r.volume = double(total) * side * side * side;
  // Pieces: a flood fill over the inside cells (marked 2 once reached);
  // those of fewer than kPieceCells cells are bits of thin parts the grid
  // cut off, not pieces.
  const size_t sx = 1, sy = size_t(n[0]), sz = size_t(n[0]) * size_t(n[1]);
  std::vector<size_t> stack;
  for (size_t start = 0; start < in.size(); ++start) {
    if (in[start] != 1) continue;
    size_t cells = 0;
    in[start] = 2;
    stack.assign(1, start);
    while (!stack.empty()) {
      ++cells;
      const size_t c = stack.back();
      stack.pop_back();
      const size_t i = c % sy, j = (c / sy) % size_t(n[1]), k = c / sz;
      const size_t next[6] = {i > 0 ? c - sx : c, i + 1 < size_t(n[0]) ? c + sx : c,
                              j > 0 ? c - sy : c, j + 1 < size_t(n[1]) ? c + sy : c,
                              k > 0 ? c - sz : c, k + 1 < size_t(n[2]) ? c + sz : c};
      for (size_t m : next)
        if (in[m] == 1) {
          in[m] = 2;
          stack.push_back(m);
        }
    }
    r.components += cells >= kPieceCells;
  }
}

}  // namespace repair_detail

RepairedBoundary repair_boundary(const Surface& input, const RepairOptions& options) {
  using namespace repair_detail;
  RepairedBoundary out;
  RepairReport& r = out.report;
  r.input_triangles = input.num_triangles();
  const unsigned threads = threads_or_all(options.threads);
  Surface s = welded_triangles(input, r);
  orient(s, r);
  out.winding = WindingNumber(s);
  out.boundary = kept_triangles(s, out.winding, threads, r);
  fill_holes(out.boundary, hole_loops(out.boundary, r), out.winding, threads, r);
  drop_unused_vertices(out.boundary);
  r.grid_cells = options.volume_grid;
  winding_volume(s, out.winding, options.volume_grid, threads, r);
  return out;
}

}  // namespace vtm
