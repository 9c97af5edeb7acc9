// inside() against analytic shapes (nested shells, several components), the
// batch grid-line query against the single-point query on every node of
// 64^3 grids whose lines pass exactly through mesh vertices and edges, and
// the AabbTree's closest-point, box and line queries against brute force.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <vector>

#include "delaunay/predicates.h"
#include "vtm.h"
#include "vtm/domain/aabb_tree.h"
#include "vtm/domain/inside.h"
#include "vtm/domain/surface_check.h"

namespace {

double max_edge(const vtm::Surface& s) {
  double e = 0;
  for (size_t t = 0; t < s.num_triangles(); ++t)
    for (int k = 0; k < 3; ++k) {
      const double* a = &s.points[3 * s.triangles[3 * t + k]];
      const double* b = &s.points[3 * s.triangles[3 * t + (k + 1) % 3]];
      e = std::max(e, std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                                (a[2] - b[2]) * (a[2] - b[2])));
    }
  return e;
}

vtm::Surface transformed(vtm::Surface s, int perm_y_z, double dx, double dy, double dz) {
  for (size_t i = 0; i < s.num_vertices(); ++i) {
    double* p = &s.points[3 * i];
    if (perm_y_z) std::swap(p[1], p[2]);
    p[0] += dx, p[1] += dy, p[2] += dz;
  }
  return s;
}

// Midpoint subdivision, flat (new vertices stay on the faces).
vtm::Surface subdivided(const vtm::Surface& s) {
  vtm::Surface out;
  out.points = s.points;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
  auto m = [&](uint32_t a, uint32_t b) {
    auto key = std::make_pair(std::min(a, b), std::max(a, b));
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    const uint32_t v = uint32_t(out.num_vertices());
    for (int k = 0; k < 3; ++k)
      out.points.push_back(0.5 * (out.points[3 * a + k] + out.points[3 * b + k]));
    mid.emplace(key, v);
    return v;
  };
  for (size_t t = 0; t < s.num_triangles(); ++t) {
    const uint32_t a = s.triangles[3 * t], b = s.triangles[3 * t + 1], c = s.triangles[3 * t + 2];
    const uint32_t ab = m(a, b), bc = m(b, c), ca = m(c, a);
    out.triangles.insert(out.triangles.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
  }
  return out;
}

vtm::Surface box(double x0, double y0, double z0, double x1, double y1, double z1, int n) {
  const double lo[3] = {x0, y0, z0}, hi[3] = {x1, y1, z1};
  return vtm::make_box(lo, hi, n);
}

// Independent point-triangle distance: the plane when the projection falls
// inside, else the nearest of the three edges.
double brute_distance(const double* p, const double* a, const double* b, const double* c) {
  auto sub = [](const double* x, const double* y, double* r) {
    for (int k = 0; k < 3; ++k) r[k] = x[k] - y[k];
  };
  auto dot = [](const double* x, const double* y) {
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
  };
  auto cross = [](const double* x, const double* y, double* r) {
    r[0] = x[1] * y[2] - x[2] * y[1];
    r[1] = x[2] * y[0] - x[0] * y[2];
    r[2] = x[0] * y[1] - x[1] * y[0];
  };
  double ab[3], ac[3], n[3], ap[3];
  sub(b, a, ab);
  sub(c, a, ac);
  cross(ab, ac, n);
  sub(p, a, ap);
  const double nn = dot(n, n);
  const double h = dot(ap, n) / nn;
  double q[3];
  for (int k = 0; k < 3; ++k) q[k] = p[k] - h * n[k];
  const double* v[3] = {a, b, c};
  bool in = true;
  for (int k = 0; k < 3; ++k) {
    double e[3], w[3], x[3];
    sub(v[(k + 1) % 3], v[k], e);
    sub(q, v[k], w);
    cross(e, w, x);
    if (dot(x, n) < 0) in = false;
  }
  if (in) return std::fabs(h) * std::sqrt(nn);
  double best = INFINITY;
  for (int k = 0; k < 3; ++k) {
    double e[3], w[3];
    sub(v[(k + 1) % 3], v[k], e);
    sub(p, v[k], w);
    const double t = std::clamp(dot(w, e) / dot(e, e), 0.0, 1.0);
    double d2 = 0;
    for (int j = 0; j < 3; ++j) d2 += (w[j] - t * e[j]) * (w[j] - t * e[j]);
    best = std::min(best, std::sqrt(d2));
  }
  return best;
}

// Checks inside() and inside_line() along all three axes on every node of
// the integer grid 0..63, against each other and, off the surface, against
// `expect` (returns 1 inside, 0 outside, -1 on the surface).
template <class Expect>
void check_grid(const vtm::Surface& s, Expect expect) {
  const int n = 64;
  vtm::AabbTree tree(s);
  std::vector<uint8_t> single(size_t(n) * n * n);
  auto at = [&](int i, int j, int k) -> uint8_t& { return single[(size_t(k) * n + j) * n + i]; };
  size_t wrong = 0, on_surface = 0, inside_count = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double p[3] = {double(i), double(j), double(k)};
        const uint8_t in = vtm::inside(tree, p);
        at(i, j, k) = in;
        inside_count += in;
        const int e = expect(i, j, k);
        if (e < 0)
          ++on_surface;
        else if (e != in)
          ++wrong;
      }
  CHECK(wrong == 0);
  CHECK(on_surface > 0);  // the test must exercise the degenerate cases
  CHECK(inside_count > 0);
  std::vector<double> t(n);
  for (int i = 0; i < n; ++i) t[i] = i;
  std::vector<uint8_t> line(n);
  size_t mismatch[3] = {0, 0, 0};
  for (int axis = 0; axis < 3; ++axis)
    for (int b = 0; b < n; ++b)
      for (int a = 0; a < n; ++a) {
        double p[3];
        p[(axis + 1) % 3] = a;
        p[(axis + 2) % 3] = b;
        p[axis] = 0;
        vtm::inside_line(tree, axis, p, t.data(), n, line.data());
        for (int i = 0; i < n; ++i) {
          int c[3];
          c[axis] = i, c[(axis + 1) % 3] = a, c[(axis + 2) % 3] = b;
          mismatch[axis] += line[i] != at(c[0], c[1], c[2]);
        }
      }
  CHECK(mismatch[0] == 0);
  CHECK(mismatch[1] == 0);
  CHECK(mismatch[2] == 0);
}

}  // namespace

TEST_CASE("inside: sphere with a void, against the analytic sphere") {
  const vtm::Surface outer = vtm::make_sphere(1.0, 4), inner = vtm::make_sphere(0.5, 4);
  vtm::Surface s = vtm::merge_surfaces({outer, vtm::flipped(inner)});
  vtm::check_surface(s);
  vtm::AabbTree tree(s);
  // Skip points closer to the analytic spheres than the chord error bound.
  const double tol_outer = max_edge(outer) * max_edge(outer) / 1.0;
  const double tol_inner = max_edge(inner) * max_edge(inner) / 0.5;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int wrong = 0, tested = 0, in_count = 0;
  for (int i = 0; i < 100000; ++i) {
    const double p[3] = {u(rng), u(rng), u(rng)};
    const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    if (std::fabs(r - 1.0) < tol_outer || std::fabs(r - 0.5) < tol_inner) continue;
    ++tested;
    const bool expect = r < 1.0 && r > 0.5;
    const bool got = vtm::inside(tree, p);
    in_count += got;
    wrong += got != expect;
    if (i % 997 == 0) CHECK((vtm::signed_distance(tree, p) < 0) == got);
  }
  CHECK(wrong == 0);
  CHECK(tested > 90000);
  CHECK(in_count > 20000);
}

TEST_CASE("inside: two disjoint tori, against the analytic tori") {
  const double R = 1.0, r = 0.4;
  const vtm::Surface a = vtm::make_torus(R, r, 192, 64);
  const vtm::Surface b = transformed(a, 1, 3.2, 0, 0);  // around the y axis, mirrored
  vtm::Surface s = vtm::merge_surfaces({a, b});
  vtm::SurfaceReport rep = vtm::check_surface(s);
  CHECK(rep.components == 2);
  vtm::AabbTree tree(s);
  const double tol = max_edge(a) * max_edge(a) / r;
  auto torus_dist = [&](double x, double y, double z) {  // signed, around z at the origin
    const double rho = std::sqrt(x * x + y * y) - R;
    return std::sqrt(rho * rho + z * z) - r;
  };
  std::mt19937_64 rng(777);
  std::uniform_real_distribution<double> ux(-1.4, 4.6), uy(-1.4, 1.4), uz(-1.4, 1.4);
  int wrong = 0, tested = 0, in_count = 0;
  for (int i = 0; i < 100000; ++i) {
    const double p[3] = {ux(rng), uy(rng), uz(rng)};
    const double da = torus_dist(p[0], p[1], p[2]), db = torus_dist(p[0] - 3.2, p[2], p[1]);
    if (std::fabs(da) < tol || std::fabs(db) < tol) continue;
    ++tested;
    const bool expect = da < 0 || db < 0;
    const bool got = vtm::inside(tree, p);
    in_count += got;
    wrong += got != expect;
  }
  CHECK(wrong == 0);
  CHECK(tested > 90000);
  CHECK(in_count > 3000);
}

TEST_CASE("inside_line agrees with inside on 64^3 grids through vertices and edges") {
  SUBCASE("boxes: a void, a second component") {
    vtm::Surface s = vtm::merge_surfaces({box(4, 4, 4, 40, 40, 40, 9),
                                          vtm::flipped(box(12, 12, 12, 28, 28, 28, 4)),
                                          box(44, 8, 20, 60, 56, 36, 4)});
    vtm::check_surface(s);
    auto in_box = [](int i, int j, int k, int x0, int y0, int z0, int x1, int y1, int z1) {
      if (i < x0 || i > x1 || j < y0 || j > y1 || k < z0 || k > z1) return 0;         // outside
      if (i == x0 || i == x1 || j == y0 || j == y1 || k == z0 || k == z1) return -1;  // on it
      return 1;
    };
    check_grid(s, [&](int i, int j, int k) {
      const int a = in_box(i, j, k, 4, 4, 4, 40, 40, 40),
                v = in_box(i, j, k, 12, 12, 12, 28, 28, 28),
                c = in_box(i, j, k, 44, 8, 20, 60, 56, 36);
      if (a < 0 || v < 0 || c < 0) return -1;
      return int((a == 1 && v == 0) || c == 1);
    });
  }
  SUBCASE("subdivided octahedron: slanted faces, coplanar neighbours") {
    vtm::Surface s;
    s.points = {8, 32, 32, 56, 32, 32, 32, 8, 32, 32, 56, 32, 32, 32, 8, 32, 32, 56};
    // Faces (+-x, +-y, +-z) counterclockwise from outside.
    s.triangles = {1, 3, 5, 3, 0, 5, 0, 2, 5, 2, 1, 5, 3, 1, 4, 0, 3, 4, 2, 0, 4, 1, 2, 4};
    s = subdivided(subdivided(s));  // vertices 6 apart, all integers
    vtm::SurfaceReport rep = vtm::check_surface(s);
    CHECK(rep.repairs.empty());
    check_grid(s, [](int i, int j, int k) {
      const int d = std::abs(i - 32) + std::abs(j - 32) + std::abs(k - 32);
      return d < 24 ? 1 : d == 24 ? -1 : 0;
    });
  }
  SUBCASE("a general tetrahedron with integer corners, and a cube inside it") {
    const double P[4][3] = {{2, 3, 5}, {62, 7, 11}, {13, 60, 17}, {19, 23, 63}};
    vtm::Surface s;
    for (const auto& q : P) s.points.insert(s.points.end(), {q[0], q[1], q[2]});
    s.triangles = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    s = vtm::merge_surfaces({s, vtm::flipped(box(18, 18, 18, 24, 24, 24, 3))});
    vtm::check_surface(s);
    check_grid(s, [&](int i, int j, int k) {
      const double q[3] = {double(i), double(j), double(k)};
      const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
      int neg = 0, zero = 0;  // orient3d(face, q) < 0 means inside (outward faces)
      for (const auto& f : faces) {
        const int o = vtm_delaunay::orient3d(P[f[0]], P[f[1]], P[f[2]], q);
        neg += o < 0, zero += o == 0;
      }
      const bool on_cube_or_in = i >= 18 && i <= 24 && j >= 18 && j <= 24 && k >= 18 && k <= 24;
      const bool in_cube = i > 18 && i < 24 && j > 18 && j < 24 && k > 18 && k < 24;
      if (on_cube_or_in && !in_cube) return -1;
      if (neg + zero == 4 && zero > 0) return -1;
      return int(neg == 4 && !in_cube);
    });
  }
}

TEST_CASE("AabbTree: closest point, box and line queries against brute force") {
  std::mt19937_64 rng(4242);
  for (const vtm::Surface& s : {vtm::make_sphere(1.0, 3), vtm::make_torus(1.0, 0.3, 40, 16),
                                box(-1, -2, -0.5, 1, 2, 0.5, 3)}) {
    vtm::AabbTree tree(s);
    REQUIRE(tree.num_triangles() == s.num_triangles());
    std::uniform_real_distribution<double> u(-2.5, 2.5);
    int bad_dist = 0, bad_point = 0;
    for (int i = 0; i < 1000; ++i) {
      const double p[3] = {u(rng), u(rng), u(rng)};
      double best = INFINITY;
      for (size_t t = 0; t < s.num_triangles(); ++t)
        best = std::min(best, brute_distance(p, &s.points[3 * s.triangles[3 * t]],
                                             &s.points[3 * s.triangles[3 * t + 1]],
                                             &s.points[3 * s.triangles[3 * t + 2]]));
      const vtm::AabbTree::Closest c = tree.closest(p);
      bad_dist += std::fabs(c.distance - best) > 1e-12;
      const double dq = std::sqrt((p[0] - c.point[0]) * (p[0] - c.point[0]) +
                                  (p[1] - c.point[1]) * (p[1] - c.point[1]) +
                                  (p[2] - c.point[2]) * (p[2] - c.point[2]));
      const uint32_t* tv = &s.triangles[3 * size_t(c.triangle)];
      const double on =
          brute_distance(c.point, &s.points[3 * tv[0]], &s.points[3 * tv[1]], &s.points[3 * tv[2]]);
      bad_point += std::fabs(dq - c.distance) > 1e-12 || on > 1e-12;
      // A hint does not change the answer; a tight bound finds nothing.
      CHECK(tree.closest(p, INFINITY, uint32_t(i % s.num_triangles())).distance ==
            doctest::Approx(c.distance));
      CHECK(tree.closest(p, c.sq_distance * 0.999).triangle == vtm::AabbTree::kNone);
    }
    CHECK(bad_dist == 0);
    CHECK(bad_point == 0);

    auto tri_box = [&](size_t t, double* lo, double* hi) {
      for (int k = 0; k < 3; ++k) {
        lo[k] = INFINITY, hi[k] = -INFINITY;
        for (int j = 0; j < 3; ++j) {
          lo[k] = std::min(lo[k], s.points[3 * s.triangles[3 * t + j] + k]);
          hi[k] = std::max(hi[k], s.points[3 * s.triangles[3 * t + j] + k]);
        }
      }
    };
    std::uniform_real_distribution<double> w(0.0, 0.6);
    for (int i = 0; i < 200; ++i) {
      const double c[3] = {u(rng) * 0.6, u(rng) * 0.6, u(rng) * 0.6};
      double lo[3], hi[3];
      for (int k = 0; k < 3; ++k) lo[k] = c[k] - w(rng), hi[k] = c[k] + w(rng);
      std::vector<uint32_t> expect;
      for (size_t t = 0; t < s.num_triangles(); ++t) {
        double tl[3], th[3];
        tri_box(t, tl, th);
        if (tl[0] <= hi[0] && lo[0] <= th[0] && tl[1] <= hi[1] && lo[1] <= th[1] &&
            tl[2] <= hi[2] && lo[2] <= th[2])
          expect.push_back(uint32_t(t));
      }
      std::vector<uint32_t> got = tree.triangles_in_box(lo, hi);
      std::sort(got.begin(), got.end());
      CHECK(got == expect);
      // A line along a random axis, over a random range.
      const int axis = i % 3, v1 = (axis + 1) % 3, v2 = (axis + 2) % 3;
      expect.clear();
      for (size_t t = 0; t < s.num_triangles(); ++t) {
        double tl[3], th[3];
        tri_box(t, tl, th);
        if (tl[v1] <= c[v1] && c[v1] <= th[v1] && tl[v2] <= c[v2] && c[v2] <= th[v2] &&
            tl[axis] <= hi[axis] && lo[axis] <= th[axis])
          expect.push_back(uint32_t(t));
      }
      got = tree.triangles_on_line(axis, c, lo[axis], hi[axis]);
      std::sort(got.begin(), got.end());
      CHECK(got == expect);
    }
  }
  vtm::AabbTree empty;
  const double p[3] = {0, 0, 0};
  CHECK(empty.closest(p).triangle == vtm::AabbTree::kNone);
  CHECK(!vtm::inside(empty, p));
}

// The whole cells (build_inside_cells) must not change a single answer:
// against the plain ray on points everywhere, on the surface (vertices,
// edge midpoints, centroids), a hair off it, and on the cells' own corners
// and faces, at several cell densities.
TEST_CASE("inside with whole cells: the same answers as the ray alone") {
  vtm::Surface octahedron;
  octahedron.points = {8, 32, 32, 56, 32, 32, 32, 8, 32, 32, 56, 32, 32, 32, 8, 32, 32, 56};
  octahedron.triangles = {1, 3, 5, 3, 0, 5, 0, 2, 5, 2, 1, 5, 3, 1, 4, 0, 3, 4, 2, 0, 4, 1, 2, 4};
  const std::vector<vtm::Surface> shapes = {
      vtm::merge_surfaces({vtm::make_sphere(1.0, 3), vtm::flipped(vtm::make_sphere(0.5, 2))}),
      vtm::make_torus(1.0, 0.3, 48, 16),
      vtm::merge_surfaces({box(4, 4, 4, 40, 40, 40, 9),
                           vtm::flipped(box(12, 12, 12, 28, 28, 28, 4)),
                           box(44, 8, 20, 60, 56, 36, 4)}),
      subdivided(subdivided(octahedron))};
  std::mt19937_64 rng(7);
  for (size_t shape = 0; shape < shapes.size(); ++shape) {
    vtm::Surface s = shapes[shape];
    vtm::check_surface(s);
    const vtm::AabbTree plain(s);
    for (double density : {1.0, 8.0, 64.0}) {
      CAPTURE(shape);
      CAPTURE(density);
      vtm::AabbTree tree(s);
      vtm::build_inside_cells(tree, density);
      const vtm::InsideCells& c = tree.inside_cells();
      REQUIRE(!c.side.empty());
      size_t whole = 0, exits = 0, mixed = 0;
      for (size_t i = 0; i < c.side.size(); ++i) {
        whole += c.side[i] != vtm::InsideCells::kMixed;
        mixed += c.side[i] == vtm::InsideCells::kMixed;
        exits += c.side[i] == vtm::InsideCells::kMixed && c.exit[i] != 0;
      }
      CHECK(whole > 0);
      CHECK(exits > mixed / 2);  // most mixed cells reach a whole one
      std::vector<std::array<double, 3>> points;
      const double* lo = plain.lo();
      const double* hi = plain.hi();
      std::uniform_real_distribution<double> unit(-0.1, 1.1);
      for (int i = 0; i < 20000; ++i)
        points.push_back({lo[0] + unit(rng) * (hi[0] - lo[0]), lo[1] + unit(rng) * (hi[1] - lo[1]),
                          lo[2] + unit(rng) * (hi[2] - lo[2])});
      for (size_t t = 0; t < s.num_triangles(); ++t) {
        const double* a = &s.points[3 * s.triangles[3 * t]];
        const double* b = &s.points[3 * s.triangles[3 * t + 1]];
        const double* d = &s.points[3 * s.triangles[3 * t + 2]];
        points.push_back({a[0], a[1], a[2]});
        points.push_back({(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2});
        const std::array<double, 3> g = {(a[0] + b[0] + d[0]) / 3, (a[1] + b[1] + d[1]) / 3,
                                         (a[2] + b[2] + d[2]) / 3};
        points.push_back(g);
        for (double off : {1e-9, 0.3 * c.h, 1.5 * c.h})
          for (int k = 0; k < 3; ++k)
            for (double sign : {-1.0, 1.0}) {
              std::array<double, 3> q = g;
              q[size_t(k)] += sign * off;
              points.push_back(q);
            }
      }
      for (int k = 0; k < c.n[2]; k += 3)  // cell corners and face centres
        for (int j = 0; j < c.n[1]; j += 2)
          for (int i = 0; i < c.n[0]; ++i) {
            const double x = c.origin[0] + i * c.h, y = c.origin[1] + j * c.h,
                         z = c.origin[2] + k * c.h;
            points.push_back({x, y, z});
            points.push_back({x + 0.5 * c.h, y + 0.5 * c.h, z});
          }
      size_t differ = 0;
      for (const auto& p : points)
        differ += vtm::inside(tree, p.data()) != vtm::inside_detail::inside_by_ray(plain, p.data());
      CHECK(differ == 0);
    }
  }
}
