// Test helpers for the Delaunay kernel: deterministic point generators and an
// exact validity checker. Header-only; used by tests/test_delaunay.cpp.
//
// The checker verifies, with the exact predicates of delaunay/predicates.h
// (and, when given, a second independent exact oracle such as CGAL's
// Epick predicates, which must agree):
//   - the tet slots: each used slot is finite (4 distinct real vertices, no
//     duplicate, orient3d > 0) or a ghost (exactly one kInfinite vertex);
//   - adjacency: tet_neighbor_ref is an involution, glued facets have the same
//     3 vertices, and every facet (counting ghosts) belongs to exactly 2 tets;
//   - topology: V - E + F - T = 1 for the finite tets (a triangulated ball);
//   - Delaunay: every interior facet is locally Delaunay (insphere <= 0 of the
//     opposite vertex, cospherical ties allowed);
//   - convex hull: the ghost facets form a locally convex surface and input
//     points (all, or a sample for large sets) lie on their inner side; with
//     an expected exact volume, the finite tets' total volume equals it;
//   - vertices: each distinct point is used, vertex_tet is incident,
//     duplicates point to the first equal point and have no tet;
//   - finite_tets() and num_finite_tets() agree with the scan, and
//     Delaunay::check() returns an empty string.
#pragma once

#include <gmpxx.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "delaunay/delaunay.h"
#include "delaunay/predicates.h"
#include "vtm/util/random.h"

namespace dcheck {

using vtm_delaunay::Delaunay;
using vtm_delaunay::kInfinite;
using vtm_delaunay::kNone;

// ---------------------------------------------------------------------------
// Deterministic random numbers (splitmix64): same sequence on every platform.
// The engine's SplitMix64 from a scrambled seed, with the draws the tests
// and benchmarks need.
struct Rng : vtm::SplitMix64 {
  explicit Rng(uint64_t seed) : vtm::SplitMix64(seed * 0x9E3779B97F4A7C15ull + 0x1234567ull) {}
  using vtm::SplitMix64::uniform;
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  uint64_t below(uint64_t n) { return next() % n; }
  double gauss() {
    double u = uniform(), v = uniform();
    if (u < 1e-300) u = 1e-300;
    return std::sqrt(-2.0 * std::log(u)) * std::cos(6.283185307179586 * v);
  }
};

using Points = std::vector<double>;  // 3 doubles per point

inline size_t npoints(const Points& p) { return p.size() / 3; }

template <class T>
void shuffle_vec(std::vector<T>& v, Rng& rng) {
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.below(i)]);
}

// Points permuted by a random permutation.
inline Points shuffled(const Points& p, uint64_t seed) {
  Rng rng(seed);
  std::vector<uint32_t> perm(npoints(p));
  std::iota(perm.begin(), perm.end(), 0u);
  shuffle_vec(perm, rng);
  Points out(p.size());
  for (size_t i = 0; i < perm.size(); ++i)
    for (int k = 0; k < 3; ++k) out[3 * i + k] = p[3 * size_t(perm[i]) + k];
  return out;
}

// ---------------------------------------------------------------------------
// Generators.
inline Points gen_cube(size_t n, uint64_t seed) {
  Rng rng(seed);
  Points p(3 * n);
  for (double& x : p) x = rng.uniform();
  return p;
}

inline Points gen_ball(size_t n, uint64_t seed) {
  Rng rng(seed);
  Points p;
  p.reserve(3 * n);
  while (p.size() < 3 * n) {
    double x = rng.uniform(-1, 1), y = rng.uniform(-1, 1), z = rng.uniform(-1, 1);
    if (x * x + y * y + z * z < 1.0) p.insert(p.end(), {x, y, z});
  }
  return p;
}

inline Points gen_clusters(size_t n, uint64_t seed, int k = 8, double sigma = 0.02) {
  Rng rng(seed);
  std::vector<double> centers(3 * size_t(k));
  for (double& c : centers) c = rng.uniform();
  Points p(3 * n);
  for (size_t i = 0; i < n; ++i) {
    size_t c = rng.below(k);
    for (int d = 0; d < 3; ++d) p[3 * i + d] = centers[3 * c + d] + sigma * rng.gauss();
  }
  return p;
}

inline Points gen_near_sphere(size_t n, uint64_t seed, double noise = 1e-3) {
  Rng rng(seed);
  Points p(3 * n);
  for (size_t i = 0; i < n; ++i) {
    double x, y, z, r2;
    do {
      x = rng.gauss(), y = rng.gauss(), z = rng.gauss();
      r2 = x * x + y * y + z * z;
    } while (r2 < 1e-6);
    double s = (1.0 + rng.uniform(-noise, noise)) / std::sqrt(r2);
    p[3 * i] = x * s, p[3 * i + 1] = y * s, p[3 * i + 2] = z * s;
  }
  return p;
}

// Integer grid {0..n-1}^3 scaled by h, in x-fastest order.
inline Points gen_grid(int n, double h = 1.0) {
  Points p;
  p.reserve(3 * size_t(n) * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) p.insert(p.end(), {i * h, j * h, k * h});
  return p;
}

// All integer points with x^2 + y^2 + z^2 = r^2.
inline Points gen_lattice_sphere(int r) {
  Points p;
  long r2 = long(r) * r;
  for (int x = -r; x <= r; ++x)
    for (int y = -r; y <= r; ++y) {
      long rest = r2 - long(x) * x - long(y) * y;
      if (rest < 0) continue;
      long z = std::lround(std::sqrt(double(rest)));
      if (z * z != rest) continue;
      p.insert(p.end(), {double(x), double(y), double(z)});
      if (z != 0) p.insert(p.end(), {double(x), double(y), double(-z)});
    }
  return p;
}

// `planes` parallel planes z = 0..planes-1, each with m random points (double
// coordinates in [0,1)^2, or integers in [0, 20) if integer is true, which
// also makes many points cocircular in a plane and cospherical across planes).
inline Points gen_layers(int planes, size_t m, uint64_t seed, bool integer) {
  Rng rng(seed);
  Points p;
  for (int k = 0; k < planes; ++k)
    for (size_t i = 0; i < m; ++i) {
      double x = integer ? double(rng.below(20)) : rng.uniform();
      double y = integer ? double(rng.below(20)) : rng.uniform();
      p.insert(p.end(), {x, y, double(k)});
    }
  return p;
}

// Tilted exactly coplanar layers: z = x + 2y + 3k with small integers x, y.
inline Points gen_tilted_layers(int planes, size_t m, uint64_t seed) {
  Rng rng(seed);
  Points p;
  for (int k = 0; k < planes; ++k)
    for (size_t i = 0; i < m; ++i) {
      double x = double(rng.below(50)), y = double(rng.below(50));
      p.insert(p.end(), {x, y, x + 2 * y + 3.0 * k});
    }
  return p;
}

// Integer points on the boundary of the cube [0,k]^3 (all exactly coplanar in
// 6 hull planes) plus `interior` random interior points.
inline Points gen_cube_surface(int k, size_t interior, uint64_t seed) {
  Points p;
  for (int z = 0; z <= k; ++z)
    for (int y = 0; y <= k; ++y)
      for (int x = 0; x <= k; ++x)
        if (x == 0 || y == 0 || z == 0 || x == k || y == k || z == k)
          p.insert(p.end(), {double(x), double(y), double(z)});
  Rng rng(seed);
  for (size_t i = 0; i < interior; ++i)
    p.insert(p.end(),
             {rng.uniform(0.5, k - 0.5), rng.uniform(0.5, k - 0.5), rng.uniform(0.5, k - 0.5)});
  return p;
}

// A pyramid: m random points on the square base z = 0 (coplanar hull facet),
// the apex, and a few interior points.
inline Points gen_pyramid(size_t m, uint64_t seed) {
  Rng rng(seed);
  Points p = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0.5, 0.5, 1};
  for (size_t i = 0; i < m; ++i) p.insert(p.end(), {rng.uniform(), rng.uniform(), 0.0});
  for (int i = 0; i < 10; ++i) {
    double z = rng.uniform(0.05, 0.5), h = 0.5 * (1 - z);
    p.insert(p.end(), {0.5 + rng.uniform(-h, h) * 0.9, 0.5 + rng.uniform(-h, h) * 0.9, z});
  }
  return p;
}

// Each point repeated 2..5 times, then shuffled.
inline Points with_duplicates(const Points& base, uint64_t seed) {
  Rng rng(seed);
  Points p;
  for (size_t i = 0; i < npoints(base); ++i) {
    int reps = 2 + int(rng.below(4));
    for (int r = 0; r < reps; ++r) p.insert(p.end(), &base[3 * i], &base[3 * i] + 3);
  }
  return shuffled(p, seed + 1);
}

// Writes points as "x y z" lines (%.17g) so a failing case can be replayed.
inline void write_points(const std::string& path, const double* xyz, size_t n) {
  FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return;
  for (size_t i = 0; i < n; ++i)
    std::fprintf(f, "%.17g %.17g %.17g\n", xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  std::fclose(f);
}

// ---------------------------------------------------------------------------
// Exact arithmetic: every double is an integer times a power of two. With E the
// smallest exponent over a point set, each coordinate is an exact integer
// multiple of 2^E, so determinants of coordinates are exact in mpz.
inline int min_exponent(const double* xyz, size_t n) {
  int e_min = 0;
  bool any = false;
  for (size_t i = 0; i < 3 * n; ++i) {
    double c = xyz[i];
    if (c == 0) continue;
    int e;
    double m = std::frexp(std::fabs(c), &e);   // c = m 2^e, m in [0.5, 1)
    uint64_t M = uint64_t(std::ldexp(m, 53));  // exact 53-bit integer
    e -= 53;
    while (!(M & 1)) M >>= 1, ++e;
    if (!any || e < e_min) e_min = e, any = true;
  }
  return e_min;
}

inline mpz_class scaled(double c, int E) {
  if (c == 0) return 0;
  int e;
  double m = std::frexp(c, &e);
  mpz_class z;
  mpz_set_d(z.get_mpz_t(), std::ldexp(m, 53));  // exact integer
  int shift = e - 53 - E;
  if (shift >= 0)
    mpz_mul_2exp(z.get_mpz_t(), z.get_mpz_t(), shift);
  else
    mpz_tdiv_q_2exp(z.get_mpz_t(), z.get_mpz_t(), -shift);  // exact by choice of E
  return z;
}

struct ExactPoints {
  int E = 0;
  std::vector<mpz_class> z;  // 3 per point: coordinate / 2^E
  ExactPoints(const double* xyz, size_t n) : E(min_exponent(xyz, n)), z(3 * n) {
    for (size_t i = 0; i < 3 * n; ++i) z[i] = scaled(xyz[i], E);
  }
};

// 6 * signed volume of (a, b, c, d), in units of 2^(3E).
inline mpz_class six_volume(const mpz_class* a, const mpz_class* b, const mpz_class* c,
                            const mpz_class* d) {
  mpz_class b0 = b[0] - a[0], b1 = b[1] - a[1], b2 = b[2] - a[2];
  mpz_class c0 = c[0] - a[0], c1 = c[1] - a[1], c2 = c[2] - a[2];
  mpz_class d0 = d[0] - a[0], d1 = d[1] - a[1], d2 = d[2] - a[2];
  return b0 * (c1 * d2 - c2 * d1) - b1 * (c0 * d2 - c2 * d0) + b2 * (c0 * d1 - c1 * d0);
}

// ---------------------------------------------------------------------------
// The checker.
using Orient3 = int (*)(const double*, const double*, const double*, const double*);
using Insphere = int (*)(const double*, const double*, const double*, const double*, const double*);

struct CheckOptions {
  // Check every input point against every hull facet when n <= this, else a
  // random sample of `hull_sample` points (the local convexity of the hull
  // surface and the volume check cover the rest).
  size_t all_points_hull_max = 1500;
  size_t hull_sample = 300;
  // Expected 6 * volume of the convex hull in units of 2^(3E), E =
  // min_exponent of the input; null to skip the volume check.
  const mpz_class* expected_six_volume = nullptr;
  // A second, independent exact oracle (e.g. CGAL); null to skip.
  Orient3 orient2 = nullptr;
  Insphere insphere2 = nullptr;
  bool kernel_check = true;
};

struct CheckStats {
  size_t finite = 0, ghosts = 0, free_slots = 0, hull_facets = 0;
  size_t cospherical_facets = 0;  // interior facets with insphere == 0
  size_t duplicates = 0;
};

inline std::string fmt_tet(const Delaunay& D, uint32_t t) {
  std::ostringstream s;
  s << "tet " << t << " (";
  for (int i = 0; i < 4; ++i) {
    uint32_t v = D.tet_vertex(t, i);
    if (i) s << ", ";
    if (v == kInfinite)
      s << "inf";
    else
      s << v;
  }
  s << ")";
  return s.str();
}

#define DCHECK_FAIL(msg)    \
  do {                      \
    std::ostringstream os_; \
    os_ << msg;             \
    return os_.str();       \
  } while (0)

inline std::string validate(const Delaunay& D, const double* xyz, size_t n,
                            const CheckOptions& opt = {}, CheckStats* stats_out = nullptr) {
  using vtm_delaunay::insphere;
  using vtm_delaunay::orient3d;
  CheckStats st;
  std::string deferred;  // first minor violation, returned if nothing worse
  if (D.num_vertices() != n) DCHECK_FAIL("num_vertices " << D.num_vertices() << " != " << n);
  for (size_t v = 0; v < n; ++v)
    for (int k = 0; k < 3; ++k)
      if (!(D.point(uint32_t(v))[k] == xyz[3 * v + k]))
        DCHECK_FAIL("point(" << v << ") differs from the input");

  // First occurrence of each distinct point.
  std::vector<uint32_t> first(n);
  {
    std::vector<uint32_t> idx(n);
    std::iota(idx.begin(), idx.end(), 0u);
    auto less = [&](uint32_t a, uint32_t b) {
      for (int k = 0; k < 3; ++k) {
        if (xyz[3 * size_t(a) + k] < xyz[3 * size_t(b) + k]) return true;
        if (xyz[3 * size_t(b) + k] < xyz[3 * size_t(a) + k]) return false;
      }
      return a < b;
    };
    std::sort(idx.begin(), idx.end(), less);
    for (size_t i = 0; i < n; ++i) {
      uint32_t v = idx[i];
      bool same = i > 0;
      if (same)
        for (int k = 0; k < 3; ++k)
          if (!(xyz[3 * size_t(v) + k] == xyz[3 * size_t(idx[i - 1]) + k])) same = false;
      first[v] = same ? first[idx[i - 1]] : v;
    }
  }

  const size_t slots = D.num_tet_slots();
  if (slots >= kNone / 4) DCHECK_FAIL("too many slots " << slots);
  std::vector<uint8_t> used_finite(n, 0), used_any(n, 0);
  std::vector<std::array<uint32_t, 4>> scan_tets;
  std::vector<std::array<uint32_t, 3>> facets;
  facets.reserve(4 * slots);

  auto P = [&](uint32_t v) { return &xyz[3 * size_t(v)]; };

  // Slots, orientation.
  for (uint32_t t = 0; t < slots; ++t) {
    if (D.is_free(t)) {
      ++st.free_slots;
      // Not fatal at once, so the rest is still checked; reported at the end.
      if ((D.is_ghost(t) || D.is_finite(t)) && deferred.empty()) {
        std::ostringstream os;
        os << "free slot " << t << " has is_ghost() = " << D.is_ghost(t)
           << ", is_finite() = " << D.is_finite(t) << " (must both be false)";
        deferred = os.str();
      }
      continue;
    }
    const auto tv = D.tet_vertices(t);
    int ninf = 0;
    for (int i = 0; i < 4; ++i) {
      uint32_t v = tv[i];
      if (v == kInfinite) {
        ++ninf;
        continue;
      }
      if (v >= n) DCHECK_FAIL(fmt_tet(D, t) << ": vertex index out of range");
      if (first[v] != v) DCHECK_FAIL(fmt_tet(D, t) << ": uses duplicate vertex " << v);
      used_any[v] = 1;
      for (int j = 0; j < i; ++j)
        if (tv[j] == v) DCHECK_FAIL(fmt_tet(D, t) << ": repeated vertex");
    }
    if (ninf > 1) DCHECK_FAIL(fmt_tet(D, t) << ": more than one infinite vertex");
    bool ghost = ninf == 1;
    if (D.is_ghost(t) != ghost) DCHECK_FAIL(fmt_tet(D, t) << ": is_ghost() is " << D.is_ghost(t));
    if (D.is_finite(t) == ghost) DCHECK_FAIL(fmt_tet(D, t) << ": is_finite() wrong");
    if (ghost) {
      ++st.ghosts;
    } else {
      ++st.finite;
      int o = orient3d(P(tv[0]), P(tv[1]), P(tv[2]), P(tv[3]));
      if (o <= 0)
        DCHECK_FAIL(fmt_tet(D, t) << (o == 0 ? ": flat" : ": inverted") << " (orient3d " << o
                                  << ")");
      if (opt.orient2 && opt.orient2(P(tv[0]), P(tv[1]), P(tv[2]), P(tv[3])) != o)
        DCHECK_FAIL(fmt_tet(D, t) << ": predicates.h orient3d disagrees with the oracle");
      for (int i = 0; i < 4; ++i) used_finite[tv[i]] = 1;
      std::array<uint32_t, 4> s = {tv[0], tv[1], tv[2], tv[3]};
      std::sort(s.begin(), s.end());
      scan_tets.push_back(s);
    }
    for (int f = 0; f < 4; ++f) {
      std::array<uint32_t, 3> fc;
      int k = 0;
      for (int i = 0; i < 4; ++i)
        if (i != f) fc[k++] = tv[i];
      std::sort(fc.begin(), fc.end());
      facets.push_back(fc);
    }
  }

  // Adjacency.
  for (uint32_t t = 0; t < slots; ++t) {
    if (D.is_free(t)) continue;
    for (int f = 0; f < 4; ++f) {
      uint32_t ref = D.tet_neighbor_ref(t, f);
      uint32_t nt = ref >> 2;
      int nf = int(ref & 3);
      if (D.tet_neighbor(t, f) != nt) DCHECK_FAIL("tet_neighbor != ref >> 2");
      if (nt >= slots || D.is_free(nt))
        DCHECK_FAIL(fmt_tet(D, t) << " facet " << f << ": neighbour " << nt
                                  << " is invalid or free");
      if (nt == t) DCHECK_FAIL(fmt_tet(D, t) << ": neighbour of itself");
      if (D.tet_neighbor_ref(nt, nf) != 4 * t + uint32_t(f))
        DCHECK_FAIL(fmt_tet(D, t) << " facet " << f << ": neighbour " << fmt_tet(D, nt) << " facet "
                                  << nf << " does not point back");
      uint32_t a[3], b[3];
      int ka = 0, kb = 0;
      for (int i = 0; i < 4; ++i) {
        if (i != f) a[ka++] = D.tet_vertex(t, i);
        if (i != nf) b[kb++] = D.tet_vertex(nt, i);
      }
      std::sort(a, a + 3);
      std::sort(b, b + 3);
      if (!std::equal(a, a + 3, b))
        DCHECK_FAIL(fmt_tet(D, t) << " facet " << f << " and " << fmt_tet(D, nt) << " facet " << nf
                                  << " have different vertices");
      uint32_t opp = D.tet_vertex(nt, nf);
      for (int i = 0; i < 4; ++i)
        if (D.tet_vertex(t, i) == opp)
          DCHECK_FAIL(fmt_tet(D, t) << " and neighbour " << fmt_tet(D, nt) << " share 4 vertices");
    }
  }
  {
    std::sort(facets.begin(), facets.end());
    for (size_t i = 0; i < facets.size();) {
      size_t j = i;
      while (j < facets.size() && facets[j] == facets[i]) ++j;
      if (j - i != 2)
        DCHECK_FAIL("facet (" << facets[i][0] << "," << facets[i][1] << ","
                              << (facets[i][2] == kInfinite ? std::string("inf")
                                                            : std::to_string(facets[i][2]))
                              << ") belongs to " << (j - i) << " tets");
      i = j;
    }
  }

  // Counts and finite_tets().
  if (D.num_finite_tets() != st.finite)
    DCHECK_FAIL("num_finite_tets() " << D.num_finite_tets() << " != scan " << st.finite);
  {
    std::vector<uint32_t> ft = D.finite_tets();
    if (ft.size() != 4 * st.finite)
      DCHECK_FAIL("finite_tets().size() " << ft.size() << " != 4 * " << st.finite);
    std::vector<std::array<uint32_t, 4>> listed(st.finite);
    for (size_t i = 0; i < st.finite; ++i) {
      const uint32_t* q = &ft[4 * i];
      for (int k = 0; k < 4; ++k)
        if (q[k] >= n) DCHECK_FAIL("finite_tets() entry " << i << " has a bad vertex");
      if (orient3d(P(q[0]), P(q[1]), P(q[2]), P(q[3])) <= 0)
        DCHECK_FAIL("finite_tets() entry " << i << " is not positively oriented");
      listed[i] = {q[0], q[1], q[2], q[3]};
      std::sort(listed[i].begin(), listed[i].end());
    }
    std::sort(listed.begin(), listed.end());
    std::sort(scan_tets.begin(), scan_tets.end());
    if (listed != scan_tets) DCHECK_FAIL("finite_tets() differs from the slot scan");
  }

  // Euler characteristic of the finite complex (a ball): V - E + F - T = 1.
  {
    std::vector<uint64_t> edges;
    edges.reserve(6 * scan_tets.size());
    for (auto& s : scan_tets)
      for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) edges.push_back(uint64_t(s[i]) << 32 | s[j]);
    std::sort(edges.begin(), edges.end());
    long E = long(std::unique(edges.begin(), edges.end()) - edges.begin());
    long F = 0;
    for (size_t i = 0; i < facets.size(); i += 2)
      if (facets[i][2] != kInfinite) ++F;  // sorted: kInfinite is last
    long V = 0;
    for (size_t v = 0; v < n; ++v) V += used_finite[v];
    long chi = V - E + F - long(st.finite);
    if (chi != 1)
      DCHECK_FAIL("Euler characteristic V-E+F-T = " << chi << " (V=" << V << " E=" << E << " F="
                                                    << F << " T=" << st.finite << "), expected 1");
  }

  // Local Delaunay property of interior facets.
  for (uint32_t t = 0; t < slots; ++t) {
    if (!D.is_finite(t)) continue;
    const auto tv = D.tet_vertices(t);
    for (int f = 0; f < 4; ++f) {
      uint32_t nt = D.tet_neighbor(t, f);
      if (nt < t || !D.is_finite(nt)) continue;
      uint32_t e = D.tet_vertex(nt, D.tet_neighbor_ref(t, f) & 3);
      int s = insphere(P(tv[0]), P(tv[1]), P(tv[2]), P(tv[3]), P(e));
      if (opt.insphere2 && opt.insphere2(P(tv[0]), P(tv[1]), P(tv[2]), P(tv[3]), P(e)) != s)
        DCHECK_FAIL(fmt_tet(D, t) << ", vertex " << e
                                  << ": predicates.h insphere disagrees with the oracle");
      if (s > 0)
        DCHECK_FAIL("facet " << f << " of " << fmt_tet(D, t) << " is not locally Delaunay: vertex "
                             << e << " of " << fmt_tet(D, nt) << " is strictly inside");
      if (s == 0) ++st.cospherical_facets;
    }
  }

  // Convex hull: ghost facets.
  struct HullFacet {
    uint32_t a, b, c;
    int inner;  // orient3d(a, b, c, inner point) sign
  };
  std::vector<HullFacet> hull;
  for (uint32_t g = 0; g < slots; ++g) {
    if (D.is_free(g) || !D.is_ghost(g)) continue;
    int fi = 0;
    while (D.tet_vertex(g, fi) != kInfinite) ++fi;
    uint32_t q[3];
    int k = 0;
    for (int i = 0; i < 4; ++i)
      if (i != fi) q[k++] = D.tet_vertex(g, i);
    uint32_t ref = D.tet_neighbor_ref(g, fi);
    uint32_t ft = ref >> 2;
    if (!D.is_finite(ft)) DCHECK_FAIL(fmt_tet(D, g) << ": hull facet not glued to a finite tet");
    uint32_t o = D.tet_vertex(ft, ref & 3);
    int s = orient3d(P(q[0]), P(q[1]), P(q[2]), P(o));
    if (s == 0) DCHECK_FAIL(fmt_tet(D, g) << ": hull facet coplanar with its inner tet");
    hull.push_back({q[0], q[1], q[2], s});
    // Local convexity across each hull edge.
    for (int f = 0; f < 4; ++f) {
      if (f == fi) continue;
      uint32_t ng = D.tet_neighbor(g, f);
      if (!D.is_ghost(ng))
        DCHECK_FAIL(fmt_tet(D, g) << ": ghost glued to a finite tet by an "
                                     "infinite facet");
      uint32_t w = D.tet_vertex(ng, D.tet_neighbor_ref(g, f) & 3);
      if (w == kInfinite) DCHECK_FAIL(fmt_tet(D, g) << ": bad ghost adjacency");
      if (orient3d(P(q[0]), P(q[1]), P(q[2]), P(w)) * s < 0)
        DCHECK_FAIL("hull is not convex at " << fmt_tet(D, g) << ": vertex " << w << " is outside");
    }
  }
  st.hull_facets = hull.size();
  if (hull.empty()) DCHECK_FAIL("no ghost tets");
  {
    std::vector<uint32_t> sample;
    if (n <= opt.all_points_hull_max) {
      sample.resize(n);
      std::iota(sample.begin(), sample.end(), 0u);
    } else {
      Rng rng(n);
      for (size_t i = 0; i < opt.hull_sample; ++i) sample.push_back(uint32_t(rng.below(n)));
    }
    for (const HullFacet& h : hull)
      for (uint32_t v : sample)
        if (orient3d(P(h.a), P(h.b), P(h.c), P(v)) * h.inner < 0)
          DCHECK_FAIL("point " << v << " is outside hull facet (" << h.a << "," << h.b << "," << h.c
                               << ")");
  }

  // Exact volume.
  if (opt.expected_six_volume) {
    ExactPoints X(xyz, n);
    mpz_class sum = 0;
    for (auto& s : scan_tets) {
      // scan_tets are sorted tuples: recover the orientation sign.
      int o = orient3d(P(s[0]), P(s[1]), P(s[2]), P(s[3]));
      mpz_class v = six_volume(&X.z[3 * size_t(s[0])], &X.z[3 * size_t(s[1])],
                               &X.z[3 * size_t(s[2])], &X.z[3 * size_t(s[3])]);
      if (sgn(v) != o) DCHECK_FAIL("exact volume sign disagrees with orient3d for a tet");
      sum += o > 0 ? v : mpz_class(-v);
    }
    if (sum != *opt.expected_six_volume)
      DCHECK_FAIL("total volume of the tets " << sum.get_str() << " (x 2^" << 3 * X.E
                                              << " / 6) != convex hull volume "
                                              << opt.expected_six_volume->get_str());
  }

  // Vertices and duplicates.
  for (uint32_t v = 0; v < n; ++v) {
    if (first[v] == v) {
      if (D.duplicate_of(v) != v)
        DCHECK_FAIL("vertex " << v << " is distinct but duplicate_of = " << D.duplicate_of(v));
      uint32_t t = D.vertex_tet(v);
      if (t == kNone) DCHECK_FAIL("distinct vertex " << v << " has vertex_tet kNone");
      if (t >= slots || D.is_free(t)) DCHECK_FAIL("vertex_tet(" << v << ") is invalid or free");
      bool inc = false;
      for (int i = 0; i < 4; ++i) inc |= D.tet_vertex(t, i) == v;
      if (!inc) DCHECK_FAIL("vertex_tet(" << v << ") = " << fmt_tet(D, t) << " is not incident");
      if (!used_finite[v]) DCHECK_FAIL("distinct vertex " << v << " is in no finite tet");
    } else {
      ++st.duplicates;
      if (D.duplicate_of(v) != first[v])
        DCHECK_FAIL("duplicate " << v << ": duplicate_of = " << D.duplicate_of(v)
                                 << ", expected first equal point " << first[v]);
      if (D.vertex_tet(v) != kNone)
        DCHECK_FAIL("duplicate " << v << " has vertex_tet " << D.vertex_tet(v));
      if (used_any[v]) DCHECK_FAIL("duplicate " << v << " is used by a tet");
    }
  }
  if (D.num_duplicates() != st.duplicates)
    DCHECK_FAIL("num_duplicates() " << D.num_duplicates() << " != " << st.duplicates);

  if (opt.kernel_check) {
    std::string k = D.check();
    if (!k.empty()) DCHECK_FAIL("Delaunay::check(): " << k);
  }
  if (stats_out) *stats_out = st;
  return deferred;
}

#undef DCHECK_FAIL

// The finite tets as sorted tuples of coordinates (12 doubles each), sorted:
// independent of vertex numbering, so comparable across input orders.
inline std::vector<std::array<double, 12>> coordinate_tets(const Delaunay& D) {
  std::vector<uint32_t> ft = D.finite_tets();
  std::vector<std::array<double, 12>> out(ft.size() / 4);
  for (size_t i = 0; i < out.size(); ++i) {
    std::array<std::array<double, 3>, 4> q;
    for (int k = 0; k < 4; ++k) {
      const double* p = D.point(ft[4 * i + k]);
      q[k] = {p[0], p[1], p[2]};
    }
    std::sort(q.begin(), q.end());
    for (int k = 0; k < 4; ++k)
      for (int d = 0; d < 3; ++d) out[i][3 * k + d] = q[k][d];
  }
  std::sort(out.begin(), out.end());
  return out;
}

// vtm's finite tets as sorted index tuples, sorted.
inline std::vector<std::array<uint32_t, 4>> index_tets(const Delaunay& D) {
  std::vector<uint32_t> ft = D.finite_tets();
  std::vector<std::array<uint32_t, 4>> out(ft.size() / 4);
  for (size_t i = 0; i < out.size(); ++i) {
    out[i] = {ft[4 * i], ft[4 * i + 1], ft[4 * i + 2], ft[4 * i + 3]};
    std::sort(out[i].begin(), out[i].end());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace dcheck
