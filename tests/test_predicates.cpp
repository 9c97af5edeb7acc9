// Tests of delaunay/predicates: every sign is checked against exact rational
// arithmetic (GMP mpq_class; every double converts to an mpq exactly) and
// against CGAL's filtered exact predicates (Epick) on the same inputs.
//
// Input families, for each predicate:
//  - random points, uniform in a cube (also far from the origin);
//  - nearly degenerate points: 3 collinear / 4 coplanar / 5 cospherical up to
//    the rounding of their construction, then one point moved by a few ulps;
//  - exactly degenerate points: small integer grids, points of integer
//    lattice spheres x^2+y^2+z^2 = R, shifted by binary fractions and scaled
//    by powers of two (many exact zeros);
//  - wide magnitudes: one power-of-two scale per case across the double
//    range, and mixed magnitudes (a random exponent per coordinate) within
//    the exact range documented in predicates.cpp.
#include <doctest/doctest.h>

#include <gmpxx.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "delaunay/predicates.h"

namespace {

using vtm_delaunay::insphere;
using vtm_delaunay::orient2d;
using vtm_delaunay::orient3d;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;

using P2 = std::array<double, 2>;
using P3 = std::array<double, 3>;

// ------------------------------------------------------------ references

int sign_of(const mpq_class& q) { return sgn(q) > 0 ? 1 : (sgn(q) < 0 ? -1 : 0); }

int ref_orient2d(const P2& a, const P2& b, const P2& c) {
  const mpq_class acx = mpq_class(a[0]) - c[0], acy = mpq_class(a[1]) - c[1];
  const mpq_class bcx = mpq_class(b[0]) - c[0], bcy = mpq_class(b[1]) - c[1];
  return sign_of(acx * bcy - acy * bcx);
}

// det[b-a; c-a; d-a]
int ref_orient3d(const P3& a, const P3& b, const P3& c, const P3& d) {
  mpq_class m[3][3];
  const P3* rows[3] = {&b, &c, &d};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) m[i][k] = mpq_class((*rows[i])[k]) - a[k];
  const mpq_class det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                        m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                        m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  return sign_of(det);
}

mpq_class det3(const mpq_class (&m)[4][4], int r0, int r1, int r2, int c0, int c1, int c2) {
  return m[r0][c0] * (m[r1][c1] * m[r2][c2] - m[r1][c2] * m[r2][c1]) -
         m[r0][c1] * (m[r1][c0] * m[r2][c2] - m[r1][c2] * m[r2][c0]) +
         m[r0][c2] * (m[r1][c0] * m[r2][c1] - m[r1][c1] * m[r2][c0]);
}

// minus det of the rows (p-e, |p-e|^2) for p = a, b, c, d
int ref_insphere(const P3& a, const P3& b, const P3& c, const P3& d, const P3& e) {
  mpq_class m[4][4];
  const P3* rows[4] = {&a, &b, &c, &d};
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 3; ++k) m[i][k] = mpq_class((*rows[i])[k]) - e[k];
    m[i][3] = m[i][0] * m[i][0] + m[i][1] * m[i][1] + m[i][2] * m[i][2];
  }
  // Laplace along the lift column (column 3).
  const mpq_class det = -m[0][3] * det3(m, 1, 2, 3, 0, 1, 2) + m[1][3] * det3(m, 0, 2, 3, 0, 1, 2) -
                        m[2][3] * det3(m, 0, 1, 3, 0, 1, 2) + m[3][3] * det3(m, 0, 1, 2, 0, 1, 2);
  return -sign_of(det);
}

int cgal_orient2d(const P2& a, const P2& b, const P2& c) {
  return static_cast<int>(
      CGAL::orientation(K::Point_2(a[0], a[1]), K::Point_2(b[0], b[1]), K::Point_2(c[0], c[1])));
}

K::Point_3 cp(const P3& p) { return K::Point_3(p[0], p[1], p[2]); }

int cgal_orient3d(const P3& a, const P3& b, const P3& c, const P3& d) {
  return static_cast<int>(CGAL::orientation(cp(a), cp(b), cp(c), cp(d)));
}

int cgal_insphere(const P3& a, const P3& b, const P3& c, const P3& d, const P3& e) {
  return static_cast<int>(CGAL::side_of_oriented_sphere(cp(a), cp(b), cp(c), cp(d), cp(e)));
}

// ------------------------------------------------------------ bookkeeping

struct Tally {
  long evals = 0, wrong_exact = 0, wrong_cgal = 0, zeros = 0;
  void add(int ours, int exact, int cgal) {
    ++evals;
    wrong_exact += ours != exact;
    wrong_cgal += ours != cgal;
    zeros += exact == 0;
  }
};

void report(const std::string& name, const Tally& t) {
  MESSAGE(name << ": " << t.evals << " evaluations (" << t.zeros
               << " exactly degenerate), mismatches vs mpq: " << t.wrong_exact
               << ", vs CGAL: " << t.wrong_cgal);
  CHECK(t.evals > 0);
  CHECK(t.wrong_exact == 0);
  CHECK(t.wrong_cgal == 0);
}

// Each check also permutes the points: an odd permutation must flip the sign.
void check2(Tally& t, const P2& a, const P2& b, const P2& c) {
  const int s = orient2d(a.data(), b.data(), c.data());
  t.add(s, ref_orient2d(a, b, c), cgal_orient2d(a, b, c));
  const int s2 = orient2d(b.data(), a.data(), c.data());
  t.add(-s2, -ref_orient2d(b, a, c), -cgal_orient2d(b, a, c));
}

void check3(Tally& t, const P3& a, const P3& b, const P3& c, const P3& d) {
  t.add(orient3d(a.data(), b.data(), c.data(), d.data()), ref_orient3d(a, b, c, d),
        cgal_orient3d(a, b, c, d));
}

void check_sphere(Tally& t, const P3& a, const P3& b, const P3& c, const P3& d, const P3& e) {
  t.add(insphere(a.data(), b.data(), c.data(), d.data(), e.data()), ref_insphere(a, b, c, d, e),
        cgal_insphere(a, b, c, d, e));
}

// ------------------------------------------------------------ generators

struct Rng {
  std::mt19937_64 g;
  explicit Rng(std::uint64_t seed) : g(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(g); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(g); }
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(g); }
  // A double with a full random 53-bit significand, random sign, and
  // exponent in [elo, ehi].
  double wide(int elo, int ehi) {
    const double m = 1.0 + uniform(0.0, 1.0);
    return std::ldexp(integer(0, 1) ? m : -m, integer(elo, ehi));
  }
};

// Moves x by k ulps.
double nudge(double x, int k) {
  for (; k > 0; --k) x = std::nextafter(x, HUGE_VAL);
  for (; k < 0; ++k) x = std::nextafter(x, -HUGE_VAL);
  return x;
}

template <std::size_t N>
std::array<double, N> scaled(std::array<double, N> p, int e) {
  for (double& v : p) v = std::ldexp(v, e);
  return p;
}

// Integer points on the sphere x^2 + y^2 + z^2 = r2.
std::vector<P3> lattice_sphere(int r2) {
  std::vector<P3> pts;
  const int r = static_cast<int>(std::sqrt(static_cast<double>(r2))) + 1;
  for (int x = -r; x <= r; ++x)
    for (int y = -r; y <= r; ++y)
      for (int z = -r; z <= r; ++z)
        if (x * x + y * y + z * z == r2) pts.push_back({double(x), double(y), double(z)});
  return pts;
}

}  // namespace

// =================================================================== orient2d

TEST_CASE("orient2d: random points in a square") {
  Rng rng(1);
  Tally t;
  for (int i = 0; i < 60000; ++i) {
    const double off = (i % 3 == 0) ? 0.0 : (i % 3 == 1 ? 1000.0 : -3.0e7);
    P2 p[3];
    for (auto& q : p) q = {off + rng.uniform(-1, 1), off + rng.uniform(-1, 1)};
    check2(t, p[0], p[1], p[2]);
  }
  report("orient2d random", t);
}

TEST_CASE("orient2d: nearly collinear points moved by a few ulps") {
  Rng rng(2);
  Tally t;
  for (int i = 0; i < 70000; ++i) {
    const double off = (i % 2) ? 0.0 : rng.uniform(-100, 100);
    P2 a = {off + rng.uniform(-1, 1), off + rng.uniform(-1, 1)};
    P2 b = {off + rng.uniform(-1, 1), off + rng.uniform(-1, 1)};
    const double s = rng.uniform(-2, 3);
    P2 c = {a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])};
    c[rng.integer(0, 1)] = nudge(c[rng.integer(0, 1)], rng.integer(-3, 3));
    const int e = (i % 5 == 0) ? rng.integer(-900, 900) : 0;
    check2(t, scaled(a, e), scaled(b, e), scaled(c, e));
  }
  report("orient2d nearly collinear", t);
}

TEST_CASE("orient2d: exactly collinear integer and binary-fraction points") {
  Rng rng(3);
  Tally t;
  for (int i = 0; i < 40000; ++i) {
    const P2 a = {double(rng.integer(-8, 8)), double(rng.integer(-8, 8))};
    const P2 b = {double(rng.integer(-8, 8)), double(rng.integer(-8, 8))};
    const int k = rng.integer(-3, 3);
    P2 c = {a[0] + k * (b[0] - a[0]), a[1] + k * (b[1] - a[1])};
    if (i % 4 == 0) c[rng.integer(0, 1)] += rng.integer(-1, 1);
    // shift by a binary fraction and scale by a power of two: still exact
    const double shift = std::ldexp(double(rng.integer(-1000, 1000)), rng.integer(-30, 30));
    const int e = rng.integer(-1000, 960);
    auto tr = [&](P2 p) { return scaled(P2{p[0] + shift, p[1] - shift}, e); };
    check2(t, tr(a), tr(b), tr(c));
  }
  report("orient2d exact degenerate", t);
}

TEST_CASE("orient2d: wide magnitudes") {
  Rng rng(4);
  Tally t;
  for (int i = 0; i < 40000; ++i) {
    P2 p[3];
    if (i % 2 == 0) {  // one scale per case, anywhere in the double range
      const int e = rng.integer(-1070, 1000);
      for (auto& q : p) q = {rng.wide(e - 10, e), rng.wide(e - 10, e)};
    } else {  // mixed magnitudes within M / w <= 2^1036
      for (auto& q : p) q = {rng.wide(-490, 490), rng.wide(-490, 490)};
      if (i % 4 == 1) {  // and nearly collinear
        const double s = std::ldexp(1.0 + rng.uniform(0, 1), rng.integer(-60, 0));
        p[2] = {p[0][0] + s * (p[1][0] - p[0][0]), p[0][1] + s * (p[1][1] - p[0][1])};
        p[2][1] = nudge(p[2][1], rng.integer(-2, 2));
      }
    }
    check2(t, p[0], p[1], p[2]);
  }
  report("orient2d wide magnitudes", t);
}

// =================================================================== orient3d

TEST_CASE("orient3d: random points in a cube") {
  Rng rng(11);
  Tally t;
  for (int i = 0; i < 120000; ++i) {
    const double off = (i % 3 == 0) ? 0.0 : (i % 3 == 1 ? 1000.0 : -3.0e7);
    P3 p[4];
    for (auto& q : p)
      q = {off + rng.uniform(-1, 1), off + rng.uniform(-1, 1), off + rng.uniform(-1, 1)};
    check3(t, p[0], p[1], p[2], p[3]);
  }
  report("orient3d random", t);
}

TEST_CASE("orient3d: nearly coplanar points moved by a few ulps") {
  Rng rng(12);
  Tally t;
  for (int i = 0; i < 100000; ++i) {
    const double off = (i % 2) ? 0.0 : rng.uniform(-100, 100);
    P3 p[4];
    for (int j = 0; j < 3; ++j)
      p[j] = {off + rng.uniform(-1, 1), off + rng.uniform(-1, 1), off + rng.uniform(-1, 1)};
    const double s = rng.uniform(-1, 2), r = rng.uniform(-1, 2);
    for (int k = 0; k < 3; ++k)
      p[3][k] = p[0][k] + s * (p[1][k] - p[0][k]) + r * (p[2][k] - p[0][k]);
    const int k = rng.integer(0, 2);
    p[3][k] = nudge(p[3][k], rng.integer(-3, 3));
    const int e = (i % 5 == 0) ? rng.integer(-700, 700) : 0;
    const int perm = rng.integer(0, 3);  // which slot the moved point takes
    std::swap(p[3], p[perm]);
    check3(t, scaled(p[0], e), scaled(p[1], e), scaled(p[2], e), scaled(p[3], e));
  }
  report("orient3d nearly coplanar", t);
}

TEST_CASE("orient3d: exactly coplanar integer grids and binary fractions") {
  Rng rng(13);
  Tally t;
  for (int i = 0; i < 80000; ++i) {
    P3 p[4];
    for (auto& q : p)
      q = {double(rng.integer(-3, 3)), double(rng.integer(-3, 3)), double(rng.integer(-3, 3))};
    if (i % 2 == 0) {  // force coplanarity: d = a + j (b - a) + k (c - a)
      const int j = rng.integer(-2, 2), k = rng.integer(-2, 2);
      for (int c = 0; c < 3; ++c)
        p[3][c] = p[0][c] + j * (p[1][c] - p[0][c]) + k * (p[2][c] - p[0][c]);
    }
    const double shift = std::ldexp(double(rng.integer(-1000, 1000)), rng.integer(-30, 30));
    const int e = rng.integer(-1000, 900);
    for (auto& q : p) q = scaled(P3{q[0] + shift, q[1] - shift, q[2] + 2 * shift}, e);
    check3(t, p[0], p[1], p[2], p[3]);
  }
  report("orient3d exact degenerate", t);
}

TEST_CASE("orient3d: wide magnitudes") {
  Rng rng(14);
  Tally t;
  for (int i = 0; i < 80000; ++i) {
    P3 p[4];
    if (i % 2 == 0) {  // one scale per case
      const int e = rng.integer(-1070, 1000);
      for (auto& q : p) q = {rng.wide(e - 10, e), rng.wide(e - 10, e), rng.wide(e - 10, e)};
    } else {  // mixed magnitudes within M / w <= 2^687
      for (auto& q : p) q = {rng.wide(-315, 315), rng.wide(-315, 315), rng.wide(-315, 315)};
      if (i % 4 == 1) {  // and nearly coplanar
        const double s = rng.uniform(-1, 1), r = rng.uniform(-1, 1);
        for (int k = 0; k < 3; ++k)
          p[3][k] = p[0][k] + s * (p[1][k] - p[0][k]) + r * (p[2][k] - p[0][k]);
        p[3][2] = nudge(p[3][2], rng.integer(-2, 2));
      }
    }
    check3(t, p[0], p[1], p[2], p[3]);
  }
  report("orient3d wide magnitudes", t);
}

// =================================================================== insphere

namespace {
P3 random_on_sphere(Rng& rng, const P3& o, double r) {
  double v[3] = {rng.normal(), rng.normal(), rng.normal()};
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return {o[0] + r * v[0] / n, o[1] + r * v[1] / n, o[2] + r * v[2] / n};
}
}  // namespace

TEST_CASE("insphere: random points in a cube") {
  Rng rng(21);
  Tally t;
  for (int i = 0; i < 60000; ++i) {
    const double off = (i % 3 == 0) ? 0.0 : (i % 3 == 1 ? 1000.0 : -3.0e7);
    P3 p[5];
    for (auto& q : p)
      q = {off + rng.uniform(-1, 1), off + rng.uniform(-1, 1), off + rng.uniform(-1, 1)};
    check_sphere(t, p[0], p[1], p[2], p[3], p[4]);
  }
  report("insphere random", t);
}

TEST_CASE("insphere: nearly cospherical points moved by a few ulps") {
  Rng rng(22);
  Tally t;
  for (int i = 0; i < 70000; ++i) {
    const P3 o = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const double r = rng.uniform(0.25, 2);
    P3 p[5];
    for (auto& q : p) q = random_on_sphere(rng, o, r);
    const int k = rng.integer(0, 2), who = rng.integer(0, 4);
    p[who][k] = nudge(p[who][k], rng.integer(-3, 3));
    const int e = (i % 4 == 0) ? rng.integer(-800, 800) : 0;
    check_sphere(t, scaled(p[0], e), scaled(p[1], e), scaled(p[2], e), scaled(p[3], e),
                 scaled(p[4], e));
  }
  report("insphere nearly cospherical", t);
}

TEST_CASE("insphere: exactly cospherical lattice points and integer grids") {
  Rng rng(23);
  Tally t;
  std::vector<std::vector<P3>> spheres;
  for (int r2 : {3, 9, 11, 25, 27, 50, 75, 81, 125, 169, 243, 289, 325, 425})
    spheres.push_back(lattice_sphere(r2));
  for (int i = 0; i < 50000; ++i) {
    P3 p[5];
    if (i % 3 != 2) {  // five points of one lattice sphere, maybe one moved off it
      const auto& s = spheres[rng.integer(0, int(spheres.size()) - 1)];
      for (auto& q : p) q = s[rng.integer(0, int(s.size()) - 1)];
      if (i % 3 == 1) p[rng.integer(0, 4)][rng.integer(0, 2)] += rng.integer(-1, 1);
    } else {  // small integer grid: many coplanar and cospherical subsets
      for (auto& q : p)
        q = {double(rng.integer(-2, 2)), double(rng.integer(-2, 2)), double(rng.integer(-2, 2))};
    }
    // half-integer centre shift, then a power-of-two scale: still exact
    const P3 shift = {rng.integer(-99, 99) + 0.5, rng.integer(-99, 99) + 0.25,
                      std::ldexp(double(rng.integer(-1000, 1000)), rng.integer(-20, 20))};
    const int e = rng.integer(-1000, 900);
    for (auto& q : p) q = scaled(P3{q[0] + shift[0], q[1] + shift[1], q[2] + shift[2]}, e);
    check_sphere(t, p[0], p[1], p[2], p[3], p[4]);
  }
  report("insphere exact degenerate", t);
}

TEST_CASE("insphere: wide magnitudes") {
  Rng rng(24);
  Tally t;
  for (int i = 0; i < 50000; ++i) {
    P3 p[5];
    if (i % 2 == 0) {  // one scale per case, including 1e-60..1e60 and far beyond
      const int e = (i % 4 == 0) ? rng.integer(-200, 200) : rng.integer(-1070, 1000);
      for (auto& q : p) q = {rng.wide(e - 10, e), rng.wide(e - 10, e), rng.wide(e - 10, e)};
      if (i % 8 == 0) {  // and nearly cospherical at that scale
        const P3 o = {0.0, 0.0, 0.0};
        for (auto& q : p) q = scaled(random_on_sphere(rng, o, 1.0), e);
        p[4][0] = nudge(p[4][0], rng.integer(-2, 2));
      }
    } else {  // mixed magnitudes within M / w <= 2^413
      for (auto& q : p) q = {rng.wide(-178, 178), rng.wide(-178, 178), rng.wide(-178, 178)};
    }
    check_sphere(t, p[0], p[1], p[2], p[3], p[4]);
  }
  report("insphere wide magnitudes", t);
}

// ========================================== exact differences, inexact products
// Integer coordinates below 2^53 (so every difference is exact) whose
// determinant is tiny compared with its products, so that the plain
// floating-point evaluation rounds to a random sign: configurations with
// determinant +-1 or 0 built from unimodular integer matrices with entries
// near 2^40, and exactly cospherical points with coordinates near 2^21.

namespace {
// Returns (r, s) with p s - q r = gcd(p, q), by the extended Euclidean algorithm.
void bezout(std::int64_t p, std::int64_t q, std::int64_t& r, std::int64_t& s) {
  std::int64_t r0 = p, r1 = q, s0 = 1, s1 = 0, t0 = 0, t1 = 1;  // s_i p + t_i q = r_i
  while (r1 != 0) {
    const std::int64_t k = r0 / r1;
    std::int64_t tmp = r0 - k * r1;
    r0 = r1;
    r1 = tmp;
    tmp = s0 - k * s1;
    s0 = s1;
    s1 = tmp;
    tmp = t0 - k * t1;
    t0 = t1;
    t1 = tmp;
  }
  // s0 p + t0 q = g  =>  p t0 - q (-s0) = g
  s = t0;
  r = -s0;
}
}  // namespace

TEST_CASE("orient2d and orient3d: exact differences, determinant tiny against its products") {
  Rng rng(41);
  Tally t2, t3;
  const double base = std::ldexp(1.0, 40);
  for (int i = 0; i < 12000; ++i) {
    // 2D: rows (p, q), (r, s) with p s - q r = g (1 when coprime), or 0.
    const std::int64_t p = (std::int64_t(1) << 38) + std::int64_t(rng.uniform(0, 1) * 1e11);
    const std::int64_t q = (std::int64_t(1) << 37) + std::int64_t(rng.uniform(0, 1) * 1e11);
    std::int64_t r, s2;
    bezout(p, q, r, s2);
    const int k = rng.integer(-3, 3);
    if (i % 3 == 0)
      r = k * p, s2 = k * q;  // collinear
    else
      r += k * p, s2 += k * q;
    const P2 a = {std::floor(rng.uniform(-base, base)), std::floor(rng.uniform(-base, base))};
    const P2 b = {a[0] + double(p), a[1] + double(q)};
    const P2 c = {a[0] + double(r), a[1] + double(s2)};
    check2(t2, a, b, c);
    check2(t2, c, a, b);
  }
  for (int i = 0; i < 20000; ++i) {
    // 3D: a unimodular matrix from random row operations, entries < 2^45.
    std::int64_t m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    bool ok = true;
    for (int op = 0; op < 7 && ok; ++op) {
      const int r = rng.integer(0, 2), c = (r + rng.integer(1, 2)) % 3;
      const std::int64_t k = rng.integer(-(1 << 12), 1 << 12);
      for (int j = 0; j < 3; ++j) {
        m[r][j] += k * m[c][j];
        ok = ok && std::llabs(m[r][j]) < (std::int64_t(1) << 45);
      }
    }
    if (!ok) continue;
    if (i % 4 == 0)  // coplanar: third row a combination of the others
      for (int j = 0; j < 3; ++j) m[2][j] = m[0][j] - 2 * m[1][j];
    const P3 a = {std::floor(rng.uniform(-base, base)), std::floor(rng.uniform(-base, base)),
                  std::floor(rng.uniform(-base, base))};
    P3 q[3];
    for (int r = 0; r < 3; ++r)
      for (int j = 0; j < 3; ++j) q[r][j] = a[j] + double(m[r][j]);
    check3(t3, a, q[0], q[1], q[2]);
    check3(t3, q[1], a, q[0], q[2]);
  }
  report("orient2d exact differences, tiny determinant", t2);
  report("orient3d exact differences, tiny determinant", t3);
}

TEST_CASE("insphere: exactly cospherical points with large integer coordinates") {
  // All (m, n, k) with m^2 + n^2 + k^2 = R give the point
  // (2mk, 2nk, m^2 + n^2 - k^2) of norm R: one sphere. R = 4225 keeps the
  // coordinates below 2^13 (few bits, but too many for an exact plain
  // evaluation), R = 1000001 below 2^21.
  Rng rng(42);
  Tally t;
  for (const std::int64_t R : {std::int64_t(4225), std::int64_t(1000001)}) {
    std::vector<P3> sphere;
    const std::int64_t r = std::llround(std::sqrt(double(R)));
    for (std::int64_t m = -r; m <= r; ++m)
      for (std::int64_t n = -r; n <= r; ++n) {
        const std::int64_t rest = R - m * m - n * n;
        if (rest < 0) continue;
        const std::int64_t k = std::llround(std::sqrt(double(rest)));
        if (k * k != rest || k == 0) continue;
        sphere.push_back({double(2 * m * k), double(2 * n * k), double(m * m + n * n - k * k)});
      }
    REQUIRE(sphere.size() > 100);
    for (int i = 0; i < 8000; ++i) {
      const P3 shift = {double(rng.integer(-(1 << 20), 1 << 20)),
                        double(rng.integer(-(1 << 20), 1 << 20)),
                        double(rng.integer(-(1 << 20), 1 << 20))};
      P3 p[5];
      for (auto& q : p) {
        q = sphere[rng.integer(0, int(sphere.size()) - 1)];
        for (int j = 0; j < 3; ++j) q[j] += shift[j];
      }
      if (i % 5 == 0) p[rng.integer(0, 4)][rng.integer(0, 2)] += rng.integer(-1, 1);
      check_sphere(t, p[0], p[1], p[2], p[3], p[4]);
    }
  }
  report("insphere large-integer cospherical", t);
}

// ========================================================== edge cases

TEST_CASE("predicates: identical points, zeros, subnormals and huge values") {
  Tally t2, t3, ts;
  const double tiny = std::numeric_limits<double>::denorm_min();
  const double huge = std::ldexp(1.0, 1020);
  for (double s : {0.0, tiny, 3 * tiny, 1e-310, 1e-200, 1.0, 1e200, huge}) {
    const P2 a = {s, 0}, b = {0, s}, c = {-s, -s}, z = {0, 0};
    check2(t2, a, b, c);
    check2(t2, a, a, a);
    check2(t2, z, a, b);
    const P3 p = {s, 0, 0}, q = {0, s, 0}, r = {0, 0, s}, o = {0, 0, 0}, m = {-s, -s, -s};
    check3(t3, o, p, q, r);
    check3(t3, p, o, q, r);
    check3(t3, o, o, q, r);
    check_sphere(ts, p, q, r, m, o);
    check_sphere(ts, o, q, p, r, m);
    check_sphere(ts, p, q, r, o, o);
    check_sphere(ts, p, q, r, m, P3{-s, s, s});
  }
  CHECK(orient3d(P3{0, 0, 0}.data(), P3{1, 0, 0}.data(), P3{0, 1, 0}.data(), P3{0, 0, 1}.data()) ==
        1);
  CHECK(insphere(P3{0, 0, 0}.data(), P3{1, 0, 0}.data(), P3{0, 1, 0}.data(), P3{0, 0, 1}.data(),
                 P3{0.25, 0.25, 0.25}.data()) == 1);
  CHECK(orient2d(P2{0, 0}.data(), P2{1, 0}.data(), P2{0, 1}.data()) == 1);
  report("orient2d edge cases", t2);
  report("orient3d edge cases", t3);
  report("insphere edge cases", ts);
}

TEST_CASE("fast determinants have the documented signs") {
  Rng rng(31);
  long bad = 0, n = 0;
  for (int i = 0; i < 2000; ++i) {
    P3 p[5];
    for (auto& q : p) q = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    const double o =
        vtm_delaunay::orient3d_fast(p[0].data(), p[1].data(), p[2].data(), p[3].data());
    const double s = vtm_delaunay::insphere_fast(p[0].data(), p[1].data(), p[2].data(), p[3].data(),
                                                 p[4].data());
    const int os = ref_orient3d(p[0], p[1], p[2], p[3]);
    const int ss = ref_insphere(p[0], p[1], p[2], p[3], p[4]);
    // far from degenerate, the plain evaluation has the exact sign
    if (std::fabs(o) > 1e-6) bad += (o > 0 ? 1 : -1) != os, ++n;
    if (std::fabs(s) > 1e-6) bad += (s > 0 ? 1 : -1) != ss, ++n;
  }
  CHECK(n > 3000);
  CHECK(bad == 0);
}

// The first filter stage has a two-lane SSE2 form (predicates_filter.h) and a
// scalar one; the error analysis covers the scalar operation order, so the
// two must agree bit for bit: same determinant, same decision. The scalar
// reference is compiled here, in the test; it is only trusted without
// fused multiply-add hardware in the target (then no contraction can
// happen, whatever -ffp-contract the build system gives tests).
#include "delaunay/predicates_filter.h"

TEST_CASE("stage A: the SSE2 and scalar forms give identical determinants and decisions") {
#if VTM_PF_SSE2 && !defined(__FMA__)
  namespace pd = vtm_delaunay::detail;
  Rng rng(57);
  long differ = 0, certified = 0, n = 0;
  for (int i = 0; i < 150000; ++i) {
    double p[5][3];
    for (auto& q : p)
      for (double& x : q) {
        x = rng.uniform(-1, 1);
        if (i % 4 == 1) x = std::ldexp(x, int(rng.uniform(-300, 300)));  // wide and overflowing
        if (i % 4 == 2) x = std::round(x * 3);                           // exact zeros
        if (i % 4 == 3) x = 1 + std::ldexp(x, -40);                      // near-degenerate
      }
    double mx, my, mz;
    const double o_simd = pd::o3_det_sse2(p[0], p[1], p[2], p[3], mx, my, mz);
    const double o_scalar =
        pd::o3_det(pd::minus(p[1], p[0]), pd::minus(p[2], p[0]), pd::minus(p[3], p[0]));
    const double s_simd = pd::is_det_sse2(p[0], p[1], p[2], p[3], p[4], mx, my, mz);
    const double s_scalar = pd::is_det(pd::minus(p[0], p[4]), pd::minus(p[1], p[4]),
                                       pd::minus(p[2], p[4]), pd::minus(p[3], p[4]));
    // Bitwise equality (NaN == NaN included), as the error bounds need.
    differ += std::memcmp(&o_simd, &o_scalar, sizeof(double)) != 0;
    differ += std::memcmp(&s_simd, &s_scalar, sizeof(double)) != 0;
    const int o = pd::orient3d_filter(p[0], p[1], p[2], p[3]);
    const int s = pd::insphere_filter(p[0], p[1], p[2], p[3], p[4]);
    // The SSE2 orient3d guard against overflow certifies a subset of what the
    // scalar NaN trap does; insphere decides identically.
    differ += o != 0 && o != pd::orient3d_filter_scalar(p[0], p[1], p[2], p[3]);
    differ += s != pd::insphere_filter_scalar(p[0], p[1], p[2], p[3], p[4]);
    // Every certified sign is the exact one (GMP).
    P3 q[5];
    for (int k = 0; k < 5; ++k) q[k] = {p[k][0], p[k][1], p[k][2]};
    if (o != 0) differ += o != ref_orient3d(q[0], q[1], q[2], q[3]), ++certified;
    if (s != 0) differ += s != ref_insphere(q[0], q[1], q[2], q[3], q[4]), ++certified;
    n += 2;
  }
  CHECK(differ == 0);
  CHECK(certified > n / 2);
#else
  MESSAGE("skipped: no SSE2 form on this target, or FMA hardware (a contracted reference)");
#endif
}
