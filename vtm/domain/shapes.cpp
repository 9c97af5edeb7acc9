// Compiled as part of vtm.cpp. Built-in closed surfaces (vtm.h).
#include <cmath>
#include <array>
#include <map>
#include <utility>

#include "../../vtm.h"

namespace vtm {

Surface make_torus(double R, double r, int nu, int nv) {
  if (!(R > r && r > 0) || nu < 3 || nv < 3)
    throw Error(Error::Code::Usage, "make_torus: need R > r > 0 and at least 3 segments");
  Surface s;
  const double two_pi = 6.283185307179586;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = two_pi * i / nu, v = two_pi * j / nv;
      s.points.insert(s.points.end(), {(R + r * std::cos(v)) * std::cos(u),
                                       (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)});
    }
  auto id = [&](int i, int j) { return uint32_t(((i + nu) % nu) * nv + (j + nv) % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      // Counterclockwise seen from outside: u grows around z, v around the tube.
      const uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      s.triangles.insert(s.triangles.end(), {a, b, c, a, c, d});
    }
  return s;
}

Surface make_sphere(double r, int levels) {
  if (!(r > 0) || levels < 0 || levels > 10)
    throw Error(Error::Code::Usage, "make_sphere: need r > 0 and 0 <= levels <= 10");
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  Surface s;
  s.points = {-1, t,  0,  1, t, 0,  -1, -t, 0,  1, -t, 0, 0,  -1, t,  0,  1, t,
              0,  -1, -t, 0, 1, -t, t,  0,  -1, t, 0,  1, -t, 0,  -1, -t, 0, 1};
  s.triangles = {0, 11, 5,  0, 5,  1, 0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                 4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3,  9,  4, 3,  4,  2, 3, 2, 6, 3,
                 6, 8,  3,  8, 9,  4, 9, 5, 2, 4, 11, 6,  2, 10, 8,  6, 7, 9, 8, 1};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> middle;
    auto mid = [&](uint32_t a, uint32_t b) {
      auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = middle.find(key);
      if (it != middle.end()) return it->second;
      uint32_t m = uint32_t(s.num_vertices());
      for (int k = 0; k < 3; ++k)
        s.points.push_back(0.5 * (s.points[3 * a + k] + s.points[3 * b + k]));
      middle.emplace(key, m);
      return m;
    };
    std::vector<uint32_t> finer;
    for (size_t f = 0; f < s.num_triangles(); ++f) {
      const uint32_t a = s.triangles[3 * f], b = s.triangles[3 * f + 1], c = s.triangles[3 * f + 2];
      const uint32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
      finer.insert(finer.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    s.triangles.swap(finer);
  }
  for (size_t i = 0; i < s.num_vertices(); ++i) {
    double* p = &s.points[3 * i];
    const double scale = r / std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    for (int k = 0; k < 3; ++k) p[k] *= scale;
  }
  return s;
}

Surface make_box(const double lo[3], const double hi[3], int n) {
  if (n < 1 || !(lo[0] < hi[0] && lo[1] < hi[1] && lo[2] < hi[2]))
    throw Error(Error::Code::Usage, "make_box: need lo < hi and n >= 1");
  Surface s;
  std::map<std::array<int, 3>, uint32_t> index;  // lattice point -> vertex
  auto vertex = [&](std::array<int, 3> q) {
    auto it = index.find(q);
    if (it != index.end()) return it->second;
    uint32_t v = uint32_t(s.num_vertices());
    for (int k = 0; k < 3; ++k)
      s.points.push_back(q[k] == n ? hi[k] : lo[k] + (hi[k] - lo[k]) * q[k] / n);
    index.emplace(q, v);
    return v;
  };
  // Face with normal axis `a` at side 0 or n; (u, w) span it with u x w = outward normal.
  for (int a = 0; a < 3; ++a)
    for (int side = 0; side <= n; side += n) {
      int u = (a + 1) % 3, w = (a + 2) % 3;
      if (side == 0) std::swap(u, w);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto at = [&](int di, int dj) {
            std::array<int, 3> q;
            q[a] = side;
            q[u] = i + di;
            q[w] = j + dj;
            return vertex(q);
          };
          const uint32_t p00 = at(0, 0), p10 = at(1, 0), p11 = at(1, 1), p01 = at(0, 1);
          s.triangles.insert(s.triangles.end(), {p00, p10, p11, p00, p11, p01});
        }
    }
  return s;
}

Surface merge_surfaces(const std::vector<Surface>& parts) {
  Surface s;
  for (const Surface& part : parts) {
    const uint32_t base = uint32_t(s.num_vertices());
    s.points.insert(s.points.end(), part.points.begin(), part.points.end());
    for (uint32_t v : part.triangles) s.triangles.push_back(base + v);
  }
  return s;
}

Surface flipped(Surface s) {
  for (size_t f = 0; f < s.num_triangles(); ++f)
    std::swap(s.triangles[3 * f + 1], s.triangles[3 * f + 2]);
  return s;
}

}  // namespace vtm
