// Compiled as part of vtm.cpp. See winding.h.
#include "winding.h"

#include <algorithm>
#include <cmath>

namespace vtm {

namespace winding_detail {

constexpr double kFourPi = 4 * 3.14159265358979323846;

inline double dot3(const double* u, const double* v) {
  return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

// The area vector of the triangle with corners p[0..8]: half the cross
// product of two of its sides.
inline void area_vector(const double* p, double* n) {
  const double u[3] = {p[3] - p[0], p[4] - p[1], p[5] - p[2]};
  const double v[3] = {p[6] - p[0], p[7] - p[1], p[8] - p[2]};
  n[0] = 0.5 * (u[1] * v[2] - u[2] * v[1]);
  n[1] = 0.5 * (u[2] * v[0] - u[0] * v[2]);
  n[2] = 0.5 * (u[0] * v[1] - u[1] * v[0]);
}

}  // namespace winding_detail

double triangle_solid_angle(const double* A, const double* B, const double* C, const double* q) {
  using winding_detail::dot3;
  const double a[3] = {A[0] - q[0], A[1] - q[1], A[2] - q[2]};
  const double b[3] = {B[0] - q[0], B[1] - q[1], B[2] - q[2]};
  const double c[3] = {C[0] - q[0], C[1] - q[1], C[2] - q[2]};
  const double bxc[3] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2],
                         b[0] * c[1] - b[1] * c[0]};
  const double la = std::sqrt(dot3(a, a)), lb = std::sqrt(dot3(b, b)), lc = std::sqrt(dot3(c, c));
  const double det = dot3(a, bxc);
  const double den = la * lb * lc + dot3(a, b) * lc + dot3(b, c) * la + dot3(c, a) * lb;
  return 2 * std::atan2(det, den);
}

WindingNumber::WindingNumber(const Surface& s, double accuracy) : accuracy_(accuracy) {
  const size_t n = s.num_triangles();
  if (n == 0) return;
  std::vector<double> centroids(3 * n);
  for (size_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) {
      double sum = 0;
      for (int v = 0; v < 3; ++v) sum += s.points[3 * size_t(s.triangles[3 * t + v]) + k];
      centroids[3 * t + k] = sum / 3;
    }
  // The corners first (in input order), so that build() can summarise.
  pts_.resize(9 * n);
  for (size_t t = 0; t < n; ++t)
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k)
        pts_[9 * t + 3 * v + k] = s.points[3 * size_t(s.triangles[3 * t + v]) + k];
  std::vector<uint32_t> order(n);
  for (uint32_t t = 0; t < n; ++t) order[t] = t;
  nodes_.reserve(4 * (n / kLeafSize + 1));
  nodes_.resize(1);
  build(0, order, centroids, 0, uint32_t(n));
  // Then in tree order: a leaf's triangles are contiguous.
  std::vector<double> sorted(9 * n);
  for (size_t i = 0; i < n; ++i) std::copy_n(&pts_[9 * size_t(order[i])], 9, &sorted[9 * i]);
  pts_ = std::move(sorted);
}

// Summarises triangles order[b, e) into node `self`, then, when they are
// more than a leaf holds, splits them at the median centroid along the
// longest axis of their centroids' bounds into two children, allocated as
// a pair (first, first + 1).
void WindingNumber::build(uint32_t self, std::vector<uint32_t>& order,
                          const std::vector<double>& centroids, uint32_t b, uint32_t e) {
  Node node{};
  double weight = 0, mean[3] = {0, 0, 0};
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (uint32_t i = b; i < e; ++i) {
    double n[3];
    winding_detail::area_vector(&pts_[9 * size_t(order[i])], n);
    const double area = std::sqrt(winding_detail::dot3(n, n));
    const double* c = &centroids[3 * size_t(order[i])];
    for (int k = 0; k < 3; ++k) {
      node.area[k] += n[k];
      node.centre[k] += area * c[k];
      mean[k] += c[k];
      lo[k] = std::min(lo[k], c[k]);
      hi[k] = std::max(hi[k], c[k]);
    }
    weight += area;
  }
  for (int k = 0; k < 3; ++k)
    node.centre[k] = weight > 0 ? node.centre[k] / weight : mean[k] / double(e - b);
  for (uint32_t i = b; i < e; ++i) {
    double n[3];
    winding_detail::area_vector(&pts_[9 * size_t(order[i])], n);
    const double* c = &centroids[3 * size_t(order[i])];
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) node.moment[3 * r + k] += n[r] * (c[k] - node.centre[k]);
  }
  for (uint32_t i = b; i < e; ++i)
    for (int v = 0; v < 3; ++v) {
      const double* p = &pts_[9 * size_t(order[i]) + 3 * v];
      const double d[3] = {p[0] - node.centre[0], p[1] - node.centre[1], p[2] - node.centre[2]};
      node.radius = std::max(node.radius, std::sqrt(winding_detail::dot3(d, d)));
    }
  node.count = e - b;
  if (e - b <= uint32_t(kLeafSize)) {
    node.first = ~int32_t(b);
    nodes_[self] = node;
    return;
  }
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
  const uint32_t mid = b + (e - b) / 2;
  // Ties broken by index: the same tree on every platform.
  std::nth_element(order.begin() + b, order.begin() + mid, order.begin() + e,
                   [&](uint32_t x, uint32_t y) {
                     const double cx = centroids[3 * size_t(x) + axis];
                     const double cy = centroids[3 * size_t(y) + axis];
                     return cx < cy || (cx == cy && x < y);
                   });
  const uint32_t first = uint32_t(nodes_.size());
  node.first = int32_t(first);
  nodes_[self] = node;
  nodes_.resize(first + 2);
  build(first, order, centroids, b, mid);
  build(first + 1, order, centroids, mid, e);
}

double WindingNumber::operator()(const double q[3]) const { return at(q, accuracy_); }

bool WindingNumber::inside(const double q[3]) const {
  const double w = at(q, accuracy_);
  if (std::abs(w - 0.5) > kDecisionMargin || accuracy_ >= kFineAccuracy) return w >= 0.5;
  return at(q, kFineAccuracy) >= 0.5;
}

double WindingNumber::at(const double q[3], double accuracy) const {
  if (nodes_.empty()) return 0;
  uint32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  double w = 0;
  const double acc2 = accuracy * accuracy;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    const double d[3] = {node.centre[0] - q[0], node.centre[1] - q[1], node.centre[2] - q[2]};
    const double d2 = winding_detail::dot3(d, d);
    if (d2 > acc2 * node.radius * node.radius) {
      // N . d / |d|^3 + trace(C) / |d|^3 - 3 d.C.d / |d|^5.
      const double inv3 = 1 / (d2 * std::sqrt(d2));
      const double* C = node.moment;
      const double Cd[3] = {winding_detail::dot3(C, d), winding_detail::dot3(C + 3, d),
                            winding_detail::dot3(C + 6, d)};
      w += inv3 * (winding_detail::dot3(node.area, d) + C[0] + C[4] + C[8] -
                   3 * winding_detail::dot3(d, Cd) / d2);
      continue;
    }
    if (node.first < 0) {
      const size_t first = size_t(~node.first);
      for (size_t t = first; t < first + node.count; ++t) {
        const double* p = &pts_[9 * t];
        w += triangle_solid_angle(p, p + 3, p + 6, q);
      }
      continue;
    }
    stack[top++] = uint32_t(node.first) + 1;
    stack[top++] = uint32_t(node.first);
  }
  return w / winding_detail::kFourPi;
}

double WindingNumber::exact(const double q[3]) const {
  double w = 0;
  for (size_t t = 0; t < num_triangles(); ++t) {
    const double* p = &pts_[9 * t];
    w += triangle_solid_angle(p, p + 3, p + 6, q);
  }
  return w / winding_detail::kFourPi;
}

}  // namespace vtm
