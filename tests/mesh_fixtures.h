// Small tet meshes and helpers shared by the format, quality and `vtm
// quality` tests.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <sys/wait.h>
#include <tuple>
#include <vector>

#include "cli_run.h"
#include "delaunay/delaunay.h"
#include "vtm.h"
#include "vtm/report/quality.h"

namespace vtm_test {

// A sphere of radius 1 (20 * 4^levels triangles) whose vertices are moved
// radially by up to +-amplitude/2 of the radius, deterministically from
// seed: scan-like noise, with hundreds of edges sharper than 20 degrees
// between their two triangles at levels 4 and amplitude 0.02.
inline vtm::Surface jittered_sphere(uint64_t seed, int levels = 4, double amplitude = 0.02) {
  vtm::Surface s = vtm::make_sphere(1.0, levels);
  uint64_t state = seed;
  for (size_t v = 0; v < s.num_vertices(); ++v) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    const double u = double(state >> 11) / 9007199254740992.0 - 0.5;
    for (int k = 0; k < 3; ++k) s.points[3 * v + size_t(k)] *= 1 + amplitude * u;
  }
  return s;
}

// The cube [lo, lo + side]^3 split into 6 positively oriented tets around
// the diagonal from corner 0 to corner 6; no triangles, no refs.
// A torus around z for any radii (make_torus wants R > r): nu x nv quads,
// outward when R > r.
inline vtm::Surface any_torus(double R, double r, int nu, int nv) {
  vtm::Surface s;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
      s.points.insert(s.points.end(), {(R + r * std::cos(v)) * std::cos(u),
                                       (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)});
    }
  auto id = [&](int i, int j) { return uint32_t((i % nu) * nv + j % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j)
      s.triangles.insert(s.triangles.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j),
                                             id(i + 1, j + 1), id(i, j + 1)});
  return s;
}

// The volume of {w >= 1/2} of any_torus(R, r) with R < r (a spindle
// torus): the apple swept by the meridian disk at +R, less the lemon swept
// by the disk at -R (the sheets around the axis face it, so the lemon has
// w = 0); by the midpoint rule on the meridian half-plane.
inline double spindle_torus_solid(double R, double r, int m = 800) {
  double solid = 0;
  const double h = (R + r) / m, hz = 2 * r / m;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const double rho = (i + 0.5) * h, z = -r + (j + 0.5) * hz;
      const bool apple = (rho - R) * (rho - R) + z * z <= r * r;
      const bool lemon = (rho + R) * (rho + R) + z * z <= r * r;
      if (apple && !lemon) solid += 2 * M_PI * rho * h * hz;
    }
  return solid;
}

// The unit cube [0, 1]^3 (make_box, n x n squares a face) without the
// triangles of its face x = 1: an open surface with one square hole.
inline vtm::Surface cube_without_face_x1(int n = 4) {
  const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  const vtm::Surface box = vtm::make_box(lo, hi, n);
  vtm::Surface s;
  s.points = box.points;
  for (size_t t = 0; t < box.num_triangles(); ++t) {
    bool on_face = true;
    for (int v = 0; v < 3; ++v) on_face = on_face && box.points[3 * box.triangles[3 * t + v]] == 1;
    if (!on_face)
      for (int v = 0; v < 3; ++v) s.triangles.push_back(box.triangles[3 * t + v]);
  }
  return s;
}

inline vtm::TetMesh cube_mesh(double lo = 0.0, double side = 1.0) {
  static const int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                    {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  static const uint32_t kTets[6][4] = {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6},
                                       {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};
  vtm::TetMesh m;
  for (const auto& c : kCorner)
    for (int k = 0; k < 3; ++k) m.points.push_back(lo + side * c[k]);
  for (const auto& t : kTets) {
    uint32_t v[4] = {t[0], t[1], t[2], t[3]};
    if (vtm::tet_volume(&m.points[3 * v[0]], &m.points[3 * v[1]], &m.points[3 * v[2]],
                        &m.points[3 * v[3]]) < 0)
      std::swap(v[2], v[3]);
    m.tets.insert(m.tets.end(), v, v + 4);
  }
  return m;
}

// The Delaunay tetrahedralization of n random points in a box (random
// doubles, all 53 bits used), with its boundary triangles; refs when asked:
// two materials, tet refs 1 or 2 (by the centroid's x, then the tets around
// an edge or a vertex where a material's own boundary is not a manifold
// moved to material 1 until there is none, so that check_mesh finds it
// valid), the triangles and their refs those of region_triangles (the
// boundary, refs 1 and 2, and the interface, 1002).
inline vtm::TetMesh delaunay_mesh(size_t n, uint64_t seed, bool refs) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  vtm::TetMesh m;
  for (size_t i = 0; i < n; ++i) {
    m.points.push_back(0.3 + 2.0 * u(rng));
    m.points.push_back(-1.7 + 0.5 * u(rng));
    m.points.push_back(1e3 + u(rng) / 3.0);
  }
  vtm_delaunay::Delaunay d;
  d.build(m.points.data(), n);
  m.tets = d.finite_tets();  // 4 vertex indices per tet, positively oriented
  m.triangles = vtm::boundary_triangles(m);
  if (refs) {
    for (size_t t = 0; t < m.num_tets(); ++t) {
      double x = 0;
      for (int k = 0; k < 4; ++k) x += m.points[3 * size_t(m.tets[4 * t + k])];
      m.tet_refs.push_back(x / 4 < 0.3 ? 1 : 2);
    }
    m.triangles.clear();  // check the tets only
    for (;;) {
      std::vector<char> bad(m.num_vertices(), 0);
      std::vector<std::pair<uint32_t, uint32_t>> bad_edges;
      for (const std::string& p : vtm::check_mesh(m, size_t(-1))) {
        int label;
        unsigned a, b;
        if (std::sscanf(p.c_str(), "material %d: boundary edge (%u, %u)", &label, &a, &b) == 3)
          bad_edges.emplace_back(a, b);
        else if (std::sscanf(p.c_str(), "material %d: boundary vertex %u:", &label, &a) == 2)
          bad[a] = 1;
      }
      if (bad_edges.empty() && std::find(bad.begin(), bad.end(), 1) == bad.end()) break;
      for (size_t t = 0; t < m.num_tets(); ++t) {
        const uint32_t* v = &m.tets[4 * t];
        auto has = [&](uint32_t x) { return std::find(v, v + 4, x) != v + 4; };
        bool move = bad[v[0]] || bad[v[1]] || bad[v[2]] || bad[v[3]];
        for (const auto& e : bad_edges) move = move || (has(e.first) && has(e.second));
        if (move) m.tet_refs[t] = 1;
      }
    }
    m.triangles = vtm::region_triangles(m, &m.triangle_refs);
  }
  return m;
}

// Elements as sorted (vertices..., ref) tuples: the same set whatever order
// a format groups them in. The vertex order inside each element is kept.
template <size_t N>
std::vector<std::array<int64_t, N + 1>> element_set(const std::vector<uint32_t>& elements,
                                                    const std::vector<int>& refs) {
  std::vector<std::array<int64_t, N + 1>> s(elements.size() / N);
  for (size_t i = 0; i < s.size(); ++i) {
    for (size_t k = 0; k < N; ++k) s[i][k] = elements[N * i + k];
    s[i][N] = refs.empty() ? 0 : refs[i];
  }
  std::sort(s.begin(), s.end());
  return s;
}

inline bool same_bits(double a, double b) {
  uint64_t x, y;
  std::memcpy(&x, &a, 8);
  std::memcpy(&y, &b, 8);
  return x == y;
}

// Number of coordinates that differ in their bits (or the size difference).
inline size_t coordinate_mismatches(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return std::max(a.size(), b.size());
  size_t bad = 0;
  for (size_t i = 0; i < a.size(); ++i) bad += !same_bits(a[i], b[i]);
  return bad;
}

// The shell runner of the CLI tests, for the format round trips.
using CommandResult = RunResult;

}  // namespace vtm_test
