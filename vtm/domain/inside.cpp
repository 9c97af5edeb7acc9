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
  const InsideCells& cells = tree.inside_cells();
  int ijk[3];
  const size_t cell = cells.cell_of(p, ijk);
  if (cell == InsideCells::kNoCell) return inside_detail::inside_by_ray(tree, p);
  if (cells.side[cell] != InsideCells::kMixed) return cells.side[cell] == InsideCells::kInside;
  const int exit = cells.exit[cell];
  if (exit == 0) return inside_detail::inside_by_ray(tree, p);
  // The ray from p stopped at the face of the whole cell `steps` cells
  // away: the parity of its crossings up to there, from the whole cell's
  // side. No triangle box meets that cell (nor a margin around it), so the
  // crossings of the ray that the segment's triangle boxes give all lie on
  // the segment, and the rest of the ray crosses as it would from the cell.
  const int direction = (exit - 1) % 6, steps = (exit - 1) / 6 + 1;
  const int axis = direction / 2, dir = direction % 2 ? 1 : -1;
  size_t stride = 1;
  for (int k = 0; k < axis; ++k) stride *= size_t(cells.n[k]);
  const size_t whole_cell = dir > 0 ? cell + size_t(steps) * stride : cell - size_t(steps) * stride;
  // The whole cell's face toward p.
  const int whole = ijk[axis] + dir * steps;
  const double face = cells.origin[axis] + double(dir > 0 ? whole : whole + 1) * cells.h;
  bool odd = cells.side[whole_cell] == InsideCells::kInside;
  tree.for_each_on_line(axis, p, dir > 0 ? p[axis] : face, dir > 0 ? face : p[axis],
                        [&](uint32_t, const double* pts) {
                          const int s = inside_detail::line_crossing(pts, p, axis);
                          if (s == 0) return;
                          const int side = inside_detail::side_perturbed(pts, p);
                          if ((dir > 0) == (side == -s)) odd = !odd;
                        });
  return odd;
}

namespace inside_detail {

bool inside_by_ray(const AabbTree& tree, const double p[3]) {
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

}  // namespace inside_detail

void build_inside_cells(AabbTree& tree, double cells_per_triangle) {
  tree.set_inside_cells(InsideCells());
  if (tree.empty() || tree.winding() || tree.inside_tree()) return;
  const double* lo = tree.lo();
  const double* hi = tree.hi();
  // Cubic cells over the box grown by one cell, about the wanted count.
  double extent[3], volume = 1, largest = 0;
  for (int k = 0; k < 3; ++k) {
    extent[k] = hi[k] - lo[k];
    largest = std::max({largest, std::abs(lo[k]), std::abs(hi[k])});
  }
  const double diag =
      std::sqrt(extent[0] * extent[0] + extent[1] * extent[1] + extent[2] * extent[2]);
  if (!(diag > 0) || !std::isfinite(diag)) return;
  for (int k = 0; k < 3; ++k) volume *= std::max(extent[k], 1e-3 * diag);
  const double wanted = std::min(
      std::max(cells_per_triangle * double(tree.num_triangles()), 4096.0), double(size_t(1) << 25));
  const double h = std::cbrt(volume / wanted);
  InsideCells c;
  c.h = h;
  c.inv_h = 1 / h;
  size_t total = 1;
  for (int k = 0; k < 3; ++k) {
    c.origin[k] = lo[k] - h;
    c.n[k] = int(std::ceil(extent[k] / h)) + 2;
    total *= size_t(c.n[k]);
  }
  if (total > (size_t(1) << 26)) return;  // a needle: a few cells along its thin axes
  c.side.assign(total, 0xff);             // 0xff: whole, not yet decided
  const auto index = [&c](int i, int j, int k) {
    return (size_t(k) * size_t(c.n[1]) + size_t(j)) * size_t(c.n[0]) + size_t(i);
  };
  // Mixed: every cell a triangle's box meets, the box grown by a margin
  // over the rounding of the cell index of a point (side_of), so that a
  // point is never read from a whole cell it is not in up to that rounding.
  const double margin = 1e-3 * h + 1e-12 * largest;
  for (uint32_t t = 0; t < tree.num_triangles(); ++t) {
    const double* x = tree.triangle_points(t);
    int a[3], b[3];
    for (int k = 0; k < 3; ++k) {
      const double tlo = std::min({x[k], x[3 + k], x[6 + k]}) - margin;
      const double thi = std::max({x[k], x[3 + k], x[6 + k]}) + margin;
      a[k] = std::max(0, int(std::floor((tlo - c.origin[k]) * c.inv_h)));
      b[k] = std::min(c.n[k] - 1, int(std::floor((thi - c.origin[k]) * c.inv_h)));
    }
    for (int k = a[2]; k <= b[2]; ++k)
      for (int j = a[1]; j <= b[1]; ++j)
        for (int i = a[0]; i <= b[0]; ++i) c.side[index(i, j, k)] = InsideCells::kMixed;
  }
  // The whole cells by regions joined through faces, each decided by one
  // exact query at the centre of its first cell.
  std::vector<size_t> queue;
  for (size_t start = 0; start < total; ++start) {
    if (c.side[start] != 0xff) continue;
    const int si = int(start % size_t(c.n[0])), sj = int(start / size_t(c.n[0]) % size_t(c.n[1])),
              sk = int(start / (size_t(c.n[0]) * size_t(c.n[1])));
    const double centre[3] = {c.origin[0] + (si + 0.5) * h, c.origin[1] + (sj + 0.5) * h,
                              c.origin[2] + (sk + 0.5) * h};
    const uint8_t value = inside_detail::inside_by_ray(tree, centre) ? 1 : 0;
    c.side[start] = value;
    queue.assign(1, start);
    while (!queue.empty()) {
      const size_t at = queue.back();
      queue.pop_back();
      const int i = int(at % size_t(c.n[0])), j = int(at / size_t(c.n[0]) % size_t(c.n[1])),
                k = int(at / (size_t(c.n[0]) * size_t(c.n[1])));
      const int step[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
      for (const auto& d : step) {
        const int ii = i + d[0], jj = j + d[1], kk = k + d[2];
        if (ii < 0 || jj < 0 || kk < 0 || ii >= c.n[0] || jj >= c.n[1] || kk >= c.n[2]) continue;
        const size_t next = index(ii, jj, kk);
        if (c.side[next] != 0xff) continue;
        c.side[next] = value;
        queue.push_back(next);
      }
    }
  }
  // Each mixed cell's exit: the nearest whole cell along an axis, within
  // kMaxExitSteps cells (the first direction in the order -x, +x, -y, ...
  // on a tie).
  c.exit.assign(total, 0);
  for (int k = 0; k < c.n[2]; ++k)
    for (int j = 0; j < c.n[1]; ++j)
      for (int i = 0; i < c.n[0]; ++i) {
        const size_t at = index(i, j, k);
        if (c.side[at] != InsideCells::kMixed) continue;
        const int here[3] = {i, j, k};
        int best = 0;
        for (int steps = 1; steps <= InsideCells::kMaxExitSteps && best == 0; ++steps)
          for (int direction = 0; direction < 6 && best == 0; ++direction) {
            int there[3] = {i, j, k};
            const int axis = direction / 2;
            there[axis] = here[axis] + (direction % 2 ? steps : -steps);
            if (there[axis] < 0 || there[axis] >= c.n[axis]) continue;
            if (c.side[index(there[0], there[1], there[2])] != InsideCells::kMixed)
              best = 1 + direction + 6 * (steps - 1);
          }
        c.exit[at] = uint8_t(best);
      }
  tree.set_inside_cells(std::move(c));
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
