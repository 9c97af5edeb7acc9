// Inputs of several materials (issue 16), shared by the tests and
// bench_mesh --materials: each a list of closed surfaces, one material each.
#pragma once

#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "vtm.h"

namespace fixtures {

// Four nested spheres of radii 1, 0.75, 0.5, 0.25 (outermost first): four
// materials, three spherical interfaces.
inline std::vector<vtm::Surface> nested_spheres(int levels = 4) {
  std::vector<vtm::Surface> out;
  for (double r : {1.0, 0.75, 0.5, 0.25}) out.push_back(vtm::make_sphere(r, levels));
  return out;
}

// An axis-aligned block on the integer lattice of spacing 1 / n: corners
// lo / n and hi / n (lattice units), each face split into unit squares of
// two triangles. Every coordinate is computed as (lattice index) / n and
// every square split along the diagonal from its lowest to its highest
// corner, so blocks that share a face share its triangles exactly.
inline vtm::Surface make_block(std::array<int, 3> lo, std::array<int, 3> hi, int n) {
  vtm::Surface s;
  std::map<std::array<int, 3>, uint32_t> index;
  auto vertex = [&](std::array<int, 3> q) {
    auto it = index.find(q);
    if (it != index.end()) return it->second;
    const uint32_t v = uint32_t(s.num_vertices());
    for (int k = 0; k < 3; ++k) s.points.push_back(double(q[k]) / double(n));
    index.emplace(q, v);
    return v;
  };
  for (int a = 0; a < 3; ++a)
    for (int side = 0; side < 2; ++side) {
      const int u = (a + 1) % 3, w = (a + 2) % 3;  // u x w = +e_a
      for (int i = lo[u]; i < hi[u]; ++i)
        for (int j = lo[w]; j < hi[w]; ++j) {
          auto at = [&](int di, int dj) {
            std::array<int, 3> q;
            q[a] = side ? hi[a] : lo[a];
            q[u] = i + di;
            q[w] = j + dj;
            return vertex(q);
          };
          const uint32_t p00 = at(0, 0), p10 = at(1, 0), p11 = at(1, 1), p01 = at(0, 1);
          if (side)  // outward +e_a: counterclockwise in (u, w)
            s.triangles.insert(s.triangles.end(), {p00, p10, p11, p00, p11, p01});
          else
            s.triangles.insert(s.triangles.end(), {p00, p11, p10, p00, p01, p11});
        }
    }
  return s;
}

// Two unit cubes sharing the face x = 1: two materials, one flat interface.
inline std::vector<vtm::Surface> two_boxes(int n = 4) {
  return {make_block({0, 0, 0}, {n, n, n}, n), make_block({n, 0, 0}, {2 * n, n, n}, n)};
}

// Three blocks meeting along the line x = 1, y = 1: the cubes [0,1]^3 and
// [1,2] x [0,1]^2 below, the block [0,2] x [1,2] x [0,1] on both; the
// line is a junction of three materials, its ends corners.
inline std::vector<vtm::Surface> three_blocks(int n = 4) {
  return {make_block({0, 0, 0}, {n, n, n}, n), make_block({n, 0, 0}, {2 * n, n, n}, n),
          make_block({0, n, 0}, {2 * n, 2 * n, n}, n)};
}

// A surface inside a sphere: the sphere's radius is 1.3 times half the
// diagonal of the surface's bounding box, its centre the box's centre.
inline std::vector<vtm::Surface> inside_sphere(const vtm::Surface& inner, int levels = 4) {
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t v = 0; v < inner.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], inner.points[3 * v + k]);
      hi[k] = std::max(hi[k], inner.points[3 * v + k]);
    }
  const double r = 1.3 * 0.5 *
                   std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                             (hi[2] - lo[2]) * (hi[2] - lo[2]));
  vtm::Surface sphere = vtm::make_sphere(r, levels);
  for (size_t v = 0; v < sphere.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) sphere.points[3 * v + k] += 0.5 * (lo[k] + hi[k]);
  return {sphere, inner};
}

}  // namespace fixtures
