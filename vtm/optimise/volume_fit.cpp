// Compiled as part of vtm.cpp. The boundary vertices moved off the input
// surface by the mean chord gap of their triangles (volume_fit.h).
#include "volume_fit.h"

#include <algorithm>
#include <cmath>

#include "../../delaunay/predicates.h"
#include "../report/quality.h"

namespace vtm {

namespace volume_fit_detail {

void cross(const double* u, const double* w, double* n) {
  n[0] = u[1] * w[2] - u[2] * w[1];
  n[1] = u[2] * w[0] - u[0] * w[2];
  n[2] = u[0] * w[1] - u[1] * w[0];
}

}  // namespace volume_fit_detail

size_t fit_boundary_volume(TetMesh& mesh, const std::vector<VertexFreedom>& freedom,
                           const AabbTree& tree) {
  using volume_fit_detail::cross;
  const size_t nv = mesh.num_vertices(), nf = mesh.triangles.size() / 3;
  std::vector<double>& P = mesh.points;
  // Per boundary triangle: its area vector (outward) and its mean gap to
  // the input surface, positive where the surface lies outside.
  std::vector<double> normal(3 * nv, 0.0), gap(nv, 0.0), weight(nv, 0.0);
  for (size_t f = 0; f < nf; ++f) {
    const uint32_t* t = &mesh.triangles[3 * f];
    const double *a = &P[3 * size_t(t[0])], *b = &P[3 * size_t(t[1])], *c = &P[3 * size_t(t[2])];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]},
                 w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3];
    cross(u, w, n);
    const double area2 = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(area2 > 0)) continue;
    double mean = 0;
    for (int k = 0; k < 3; ++k) {
      const double* p = &P[3 * size_t(t[k])];
      const double* q = &P[3 * size_t(t[(k + 1) % 3])];
      const double m[3] = {0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2])};
      const AabbTree::Closest cl = tree.closest(m);
      const double d[3] = {cl.point[0] - m[0], cl.point[1] - m[1], cl.point[2] - m[2]};
      mean += (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) / area2 / 3;
    }
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = t[k];
      for (int j = 0; j < 3; ++j) normal[3 * size_t(v) + size_t(j)] += n[j];
      gap[v] += area2 * mean;
      weight[v] += area2;
    }
  }
  // The tets of every vertex, for the checks.
  std::vector<uint32_t> first(nv + 1, 0), of(mesh.tets.size());
  for (uint32_t v : mesh.tets) ++first[v + 1];
  for (size_t v = 0; v < nv; ++v) first[v + 1] += first[v];
  {
    std::vector<uint32_t> fill(first.begin(), first.end() - 1);
    for (size_t i = 0; i < mesh.tets.size(); ++i) of[fill[mesh.tets[i]]++] = uint32_t(i / 4);
  }
  auto worst = [&](uint32_t v, bool* inverted) {
    double lo = 1;
    *inverted = false;
    for (uint32_t i = first[v]; i < first[v + 1]; ++i) {
      const uint32_t* q = &mesh.tets[4 * size_t(of[i])];
      const double *a = &P[3 * size_t(q[0])], *b = &P[3 * size_t(q[1])], *c = &P[3 * size_t(q[2])],
                   *d = &P[3 * size_t(q[3])];
      if (vtm_delaunay::orient3d(a, b, c, d) <= 0) *inverted = true;
      lo = std::min(lo, tet_radius_ratio(a, b, c, d));
    }
    return lo;
  };
  size_t moved = 0;
  for (uint32_t v = 0; v < nv; ++v) {
    if (freedom[v] != VertexFreedom::on_surface || !(weight[v] > 0)) continue;
    const double delta = gap[v] / weight[v];
    const double* n = &normal[3 * size_t(v)];
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0) || delta == 0) continue;
    double* x = &P[3 * size_t(v)];
    const double start[3] = {x[0], x[1], x[2]};
    bool inverted;
    const double floor = std::min(kFloorRadiusRatio, worst(v, &inverted));
    for (double s = 1; s >= 0.25; s *= 0.5) {
      for (int k = 0; k < 3; ++k) x[k] = start[k] + s * delta * n[k] / len;
      if (worst(v, &inverted) >= floor && !inverted) break;
      std::copy(start, start + 3, x);
    }
    moved += x[0] != start[0] || x[1] != start[1] || x[2] != start[2];
  }
  return moved;
}

}  // namespace vtm
