// Compiled as part of vtm.cpp. The bounding-box tree over surface triangles
// (aabb_tree.h).
#include "aabb_tree.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace vtm {

namespace aabb_detail {

// Squared distance from p to the closed box [lo, hi] (0 inside), without
// branches: at most one of lo - p and p - hi is positive.
template <class T>
inline double box_sq_distance(const double* p, const T* lo, const T* hi) {
  double d2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double d = std::max(double(lo[k]) - p[k], 0.0) + std::max(p[k] - double(hi[k]), 0.0);
    d2 += d * d;
  }
  return d2;
}

// Float bounds that contain [lo, hi]: rounded down and up.
inline float float_below(double x) {
  float f = float(x);
  if (double(f) > x) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
inline float float_above(double x) {
  float f = float(x);
  if (double(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

// Closest point q to p on the triangle (a, b, c), by the Voronoi region of p
// with respect to the triangle's vertices, edges and face, decided from the
// dot products of p - a, p - b, p - c with the two edge vectors at a (so a
// degenerate triangle still gets a point of its hull). Returns |p - q|^2.
inline double closest_on_triangle(const double* p, const double* a, const double* b,
                                  const double* c, double* q) {
  double ab[3], ac[3], ap[3], bp[3], cp[3];
  for (int k = 0; k < 3; ++k) {
    ab[k] = b[k] - a[k];
    ac[k] = c[k] - a[k];
    ap[k] = p[k] - a[k];
    bp[k] = p[k] - b[k];
    cp[k] = p[k] - c[k];
  }
  auto dot = [](const double* u, const double* v) {
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
  };
  auto sq = [&](const double* x) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
      q[k] = x[k];
      d2 += (p[k] - x[k]) * (p[k] - x[k]);
    }
    return d2;
  };
  auto at = [&](double v, double w) {  // a + v ab + w ac
    double x[3];
    for (int k = 0; k < 3; ++k) x[k] = a[k] + v * ab[k] + w * ac[k];
    return sq(x);
  };
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return sq(a);  // behind both edges at a
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return sq(b);  // beyond b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return at(d1 / (d1 - d3), 0);  // over edge ab
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return sq(c);  // beyond c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return at(0, d2 / (d2 - d6));  // over edge ac
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {  // over edge bc
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    double x[3];
    for (int k = 0; k < 3; ++k) x[k] = b[k] + w * (c[k] - b[k]);
    return sq(x);
  }
  const double sum = va + vb + vc;  // over the face: barycentric (va, vb, vc) / sum
  if (!(sum > 0)) return sq(a);     // only for a degenerate triangle
  return at(vb / sum, vc / sum);
}

}  // namespace aabb_detail

void AabbTree::build(const Surface& s) {
  build(s.points.data(), s.num_vertices(), s.triangles.data(), s.num_triangles());
}

void AabbTree::build(const double* points, size_t num_points, const uint32_t* triangles,
                     size_t num_triangles) {
  (void)num_points;
  nodes_.clear();
  pts_.clear();
  tri_id_.clear();
  slot_of_.clear();
  cells_ = InsideCells();
  root_ = 0;
  if (num_triangles == 0) return;
  if (num_triangles >= (size_t(1) << 28))
    throw Error(Error::Code::Usage, "AabbTree: too many triangles (at most 2^28)");
  const uint32_t n = uint32_t(num_triangles);
  std::vector<double> centroid(3 * size_t(n)), box(6 * size_t(n));
  for (uint32_t t = 0; t < n; ++t) {
    const double* a = points + 3 * size_t(triangles[3 * size_t(t)]);
    const double* b = points + 3 * size_t(triangles[3 * size_t(t) + 1]);
    const double* c = points + 3 * size_t(triangles[3 * size_t(t) + 2]);
    for (int k = 0; k < 3; ++k) {
      box[6 * size_t(t) + k] = aabb_detail::min3(a[k], b[k], c[k]);
      box[6 * size_t(t) + 3 + k] = aabb_detail::max3(a[k], b[k], c[k]);
      centroid[3 * size_t(t) + k] = 0.5 * (box[6 * size_t(t) + k] + box[6 * size_t(t) + 3 + k]);
    }
  }
  std::vector<uint32_t> idx(n);
  std::iota(idx.begin(), idx.end(), 0u);
  nodes_.reserve(n / 2 + 1);
  root_ = build_range(idx, centroid, box, 0, n, root_lo_, root_hi_);
  // Triangle data in slot order: leaves are contiguous slot ranges.
  pts_.resize(9 * size_t(n));
  tri_id_ = idx;
  slot_of_.resize(n);
  for (uint32_t s = 0; s < n; ++s) {
    const uint32_t t = idx[s];
    slot_of_[t] = s;
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        pts_[9 * size_t(s) + 3 * j + k] = points[3 * size_t(triangles[3 * size_t(t) + j]) + k];
  }
}

// Builds the subtree over idx[b, e); returns its reference and its box.
int32_t AabbTree::build_range(std::vector<uint32_t>& idx, const std::vector<double>& centroid,
                              const std::vector<double>& box, uint32_t b, uint32_t e, double lo[3],
                              double hi[3]) {
  const double inf = std::numeric_limits<double>::infinity();
  if (e - b <= uint32_t(kLeafSize)) {
    for (int k = 0; k < 3; ++k) lo[k] = inf, hi[k] = -inf;
    for (uint32_t i = b; i < e; ++i)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], box[6 * size_t(idx[i]) + k]);
        hi[k] = std::max(hi[k], box[6 * size_t(idx[i]) + 3 + k]);
      }
    return ~int32_t((b << 3) | (e - b - 1));
  }
  // Split the centroids at their median along the axis of widest spread.
  double clo[3] = {inf, inf, inf}, chi[3] = {-inf, -inf, -inf};
  for (uint32_t i = b; i < e; ++i)
    for (int k = 0; k < 3; ++k) {
      clo[k] = std::min(clo[k], centroid[3 * size_t(idx[i]) + k]);
      chi[k] = std::max(chi[k], centroid[3 * size_t(idx[i]) + k]);
    }
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (chi[k] - clo[k] > chi[axis] - clo[axis]) axis = k;
  const uint32_t m = b + (e - b) / 2;
  std::nth_element(idx.begin() + b, idx.begin() + m, idx.begin() + e, [&](uint32_t x, uint32_t y) {
    return centroid[3 * size_t(x) + axis] < centroid[3 * size_t(y) + axis];
  });
  const int32_t self = int32_t(nodes_.size());
  nodes_.emplace_back();
  double l0[3], h0[3], l1[3], h1[3];
  const int32_t c0 = build_range(idx, centroid, box, b, m, l0, h0);
  const int32_t c1 = build_range(idx, centroid, box, m, e, l1, h1);
  Node& node = nodes_[self];  // after the recursion: nodes_ may have grown
  node.child[0] = c0;
  node.child[1] = c1;
  for (int k = 0; k < 3; ++k) {
    node.lo[0][k] = aabb_detail::float_below(l0[k]),
    node.hi[0][k] = aabb_detail::float_above(h0[k]);
    node.lo[1][k] = aabb_detail::float_below(l1[k]),
    node.hi[1][k] = aabb_detail::float_above(h1[k]);
    lo[k] = std::min(l0[k], l1[k]);
    hi[k] = std::max(h0[k], h1[k]);
  }
  return self;
}

AabbTree::Closest AabbTree::closest(const double p[3], double max_sq_distance,
                                    uint32_t hint) const {
  Closest best;
  best.sq_distance = max_sq_distance;
  if (empty()) {
    best.sq_distance = std::numeric_limits<double>::infinity();
    return best;
  }
  double q[3];
  auto try_slot = [&](uint32_t s) {
    const double* t = &pts_[9 * size_t(s)];
    const double d2 = aabb_detail::closest_on_triangle(p, t, t + 3, t + 6, q);
    if (d2 < best.sq_distance) {
      best.sq_distance = d2;
      best.triangle = tri_id_[s];
      best.point[0] = q[0], best.point[1] = q[1], best.point[2] = q[2];
    }
  };
  if (hint < slot_of_.size()) try_slot(slot_of_[hint]);
  // Depth first, nearer child first; a popped entry whose box is no nearer
  // than the best so far is dropped.
  struct Entry {
    int32_t ref;
    double d2;
  };
  Entry stack[128];
  int top = 0;
  stack[top++] = {root_, aabb_detail::box_sq_distance(p, root_lo_, root_hi_)};
  while (top > 0) {
    const Entry en = stack[--top];
    if (!(en.d2 < best.sq_distance)) continue;
    if (is_leaf(en.ref)) {
      const uint32_t first = leaf_first(en.ref), count = leaf_count(en.ref);
      for (uint32_t s = first; s < first + count; ++s) try_slot(s);
      continue;
    }
    const Node& n = nodes_[en.ref];
    const double d0 = aabb_detail::box_sq_distance(p, n.lo[0], n.hi[0]);
    const double d1 = aabb_detail::box_sq_distance(p, n.lo[1], n.hi[1]);
    if (d0 <= d1) {
      if (d1 < best.sq_distance) stack[top++] = {n.child[1], d1};
      if (d0 < best.sq_distance) stack[top++] = {n.child[0], d0};
    } else {
      if (d0 < best.sq_distance) stack[top++] = {n.child[0], d0};
      if (d1 < best.sq_distance) stack[top++] = {n.child[1], d1};
    }
  }
  if (best.triangle == kNone) best.sq_distance = std::numeric_limits<double>::infinity();
  best.distance = std::sqrt(best.sq_distance);
  return best;
}

std::vector<uint32_t> AabbTree::triangles_in_box(const double lo[3], const double hi[3]) const {
  std::vector<uint32_t> out;
  for_each_in_box(lo, hi, [&](uint32_t t, const double*) { out.push_back(t); });
  return out;
}

std::vector<uint32_t> AabbTree::triangles_on_line(int axis, const double p[3], double tmin,
                                                  double tmax) const {
  std::vector<uint32_t> out;
  for_each_on_line(axis, p, tmin, tmax, [&](uint32_t t, const double*) { out.push_back(t); });
  return out;
}

}  // namespace vtm
