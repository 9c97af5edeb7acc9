// Compiled as part of vtm.cpp. Exact inside/outside by ray parity with a
// symbolic perturbation of the query point (inside.h explains it).
#include "inside.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "../../delaunay/predicates.h"
#include "winding.h"

namespace vtm {

namespace inside_detail {

// Powers of eps in delta = (eps^3, eps, eps^2), per coordinate.
constexpr int kPower[3] = {3, 1, 2};

inline int sign_of(double v) { return (v > 0) - (v < 0); }

// orient2d(A, B, Q + delta) on coordinates (u, w) of the 3D points a, b, q.
inline int orient2d_perturbed(const double* a, const double* b, const double* q, int u, int w) {
  const double A[2] = {a[u], a[w]}, B[2] = {b[u], b[w]}, Q[2] = {q[u], q[w]};
  const int s = vtm_delaunay::orient2d(A, B, Q);
  if (s != 0) return s;
  // d/dQ_u = A_w - B_w, d/dQ_w = B_u - A_u: exact signs by comparison.
  const int su = sign_of(a[w] - b[w]), sw = sign_of(b[u] - a[u]);
  if (kPower[u] < kPower[w]) return su != 0 ? su : sw;
  return sw != 0 ? sw : su;
}

// Sign of the k-th component of (b - a) x (c - a): orient2d of the triangle
// projected on ((k+1)%3, (k+2)%3).
inline int normal_sign(const double* tri, int k) {
  const int u = (k + 1) % 3, w = (k + 2) % 3;
  const double A[2] = {tri[u], tri[w]}, B[2] = {tri[3 + u], tri[3 + w]},
               C[2] = {tri[6 + u], tri[6 + w]};
  return vtm_delaunay::orient2d(A, B, C);
}

int line_crossing(const double* tri, const double* q, int axis) {
  const int u = (axis + 1) % 3, w = (axis + 2) % 3;
  const double *a = tri, *b = tri + 3, *c = tri + 6;
  const int s1 = orient2d_perturbed(a, b, q, u, w);
  if (s1 == 0) return 0;
  const int s2 = orient2d_perturbed(b, c, q, u, w);
  if (s2 != s1) return 0;
  const int s3 = orient2d_perturbed(c, a, q, u, w);
  // Strictly inside the projected triangle: all three on the same side, and
  // that side is the sign of the projected area, i.e. of n_axis.
  return s3 == s1 ? s1 : 0;
}

int side_perturbed(const double* tri, const double* q) {
  const int s = vtm_delaunay::orient3d(tri, tri + 3, tri + 6, q);
  if (s != 0) return s;
  // delta . n, by increasing power of eps: y, z, x.
  for (int k : {1, 2, 0}) {
    const int nk = normal_sign(tri, k);
    if (nk != 0) return nk;
  }
  return 0;  // degenerate triangle
}

}  // namespace inside_detail

bool inside(const AabbTree& tree, const double p[3]) {
  if (tree.winding()) return tree.winding()->inside(p);
  if (tree.inside_tree()) return inside(*tree.inside_tree(), p);
  if (tree.empty()) return false;
  const double* lo = tree.lo();
  const double* hi = tree.hi();
  for (int k = 0; k < 3; ++k)
    if (p[k] < lo[k] || p[k] > hi[k]) return false;  // then p + delta is outside too
  // Any ray gives the same parity on a closed surface: take the shortest of
  // the six axis rays to the box of the surface, which meets fewest boxes.
  int axis = 0, dir = 1;
  double best = hi[0] - p[0];
  for (int k = 0; k < 3; ++k) {
    if (hi[k] - p[k] < best) best = hi[k] - p[k], axis = k, dir = 1;
    if (p[k] - lo[k] < best) best = p[k] - lo[k], axis = k, dir = -1;
  }
  bool odd = false;
  for_each_ray_crossing(tree, p, axis, dir, [&](uint32_t, const double*) { odd = !odd; });
  return odd;
}

void inside_line(const AabbTree& tree, int axis, const double p[3], const double* t, size_t n,
                 uint8_t* out) {
  if (n == 0) return;
  if (tree.inside_tree()) return inside_line(*tree.inside_tree(), axis, p, t, n, out);
  if (tree.winding()) {  // no parity: each point on its own
    double q[3] = {p[0], p[1], p[2]};
    for (size_t i = 0; i < n; ++i) {
      q[axis] = t[i];
      out[i] = uint8_t(tree.winding()->inside(q));
    }
    return;
  }
  std::fill(out, out + n, uint8_t(0));
  if (tree.empty()) return;
  const int u = (axis + 1) % 3, w = (axis + 2) % 3;
  // flip[k] toggles the parity of nodes 0..k-1: a crossing lying ahead of
  // exactly the first k nodes.
  std::vector<uint8_t> flip(n + 1, 0);
  double node[3] = {p[0], p[1], p[2]};
  const double inf = std::numeric_limits<double>::infinity();
  tree.for_each_on_line(axis, p, t[0], inf, [&](uint32_t, const double* tri) {
    const int s = inside_detail::line_crossing(tri, p, axis);
    if (s == 0) return;
    // Is the crossing ahead of node i? Monotone in i: the perturbed
    // orient3d along the line is affine in t with slope n_axis != 0.
    auto ahead = [&](size_t i) {
      node[axis] = t[i];
      return inside_detail::side_perturbed(tri, node) == -s;
    };
    // Estimate the crossing in floating point, then settle it exactly.
    const double *a = tri, *b = tri + 3, *c = tri + 6;
    double e1[3], e2[3], nv[3];
    for (int k = 0; k < 3; ++k) e1[k] = b[k] - a[k], e2[k] = c[k] - a[k];
    nv[0] = e1[1] * e2[2] - e1[2] * e2[1];
    nv[1] = e1[2] * e2[0] - e1[0] * e2[2];
    nv[2] = e1[0] * e2[1] - e1[1] * e2[0];
    const double tc = a[axis] - (nv[u] * (p[u] - a[u]) + nv[w] * (p[w] - a[w])) / nv[axis];
    size_t k;
    if (std::isfinite(tc)) {
      k = size_t(std::lower_bound(t, t + n, tc) - t);
      while (k > 0 && !ahead(k - 1)) --k;
      while (k < n && ahead(k)) ++k;
    } else {  // rounding lost the crossing: binary search, exactly
      size_t lo = 0, hi = n;
      while (lo < hi) {
        const size_t mid = lo + (hi - lo) / 2;
        if (ahead(mid))
          lo = mid + 1;
        else
          hi = mid;
      }
      k = lo;
    }
    flip[k] ^= 1;
  });
  // out[i] = parity of the crossings ahead of node i = xor of flip[i+1..n].
  uint8_t parity = 0;
  for (size_t i = n; i-- > 0;) {
    parity ^= flip[i + 1];
    out[i] = parity;
  }
}

double signed_distance(const AabbTree& tree, const double p[3]) {
  const double d = tree.closest(p).distance;
  return inside(tree, p) ? -d : d;
}

}  // namespace vtm
