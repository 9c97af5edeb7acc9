// The generalized winding number of a triangle soup (Jacobson, Kavan and
// Sorkine-Hornung 2013): w(q) = sum over the triangles of their signed
// solid angle seen from q, over 4 pi. For a closed, outward-oriented
// surface it is 1 inside and 0 outside; for an imperfect one (holes,
// self-intersections, overlapping shells, non-manifold bits) it varies
// smoothly across the gaps, and {w >= 1/2} is the solid the triangles
// "mean" (the domain of `--repair`, issue 17).
//
// Fast evaluation (Barill, Dickson, Schmidt, Levin and Jacobson 2018): a
// tree of triangle clusters, each summarised about its area-weighted centre
// p by the first two terms of the far-field expansion of its solid angle,
// Omega(q) = sum_t N_t . G(c_t - q), G(r) = r / |r|^3 (N_t the area vector
// of triangle t, c_t its centroid; exact for the linear term):
//   Omega ~ N . G(d) + sum_ij C_ij dG_i/dd_j(d),   d = p - q,
//   N = sum_t N_t,  C_ij = sum_t N_t,i (c_t - p)_j.
// A cluster seen from farther than `accuracy` times its radius contributes
// these terms; nearer ones are opened, down to the exact solid angles of
// the triangles of a leaf.
#pragma once

#include <cstdint>
#include <vector>

#include "../../vtm.h"

namespace vtm {

// The signed solid angle of triangle (a, b, c) seen from q, in [-2 pi,
// 2 pi]: positive when q sees the triangle counterclockwise (q is behind
// its normal (b - a) x (c - a)). 0 for q in the triangle's plane.
// (Van Oosterom and Strackee's formula.)
double triangle_solid_angle(const double* a, const double* b, const double* c, const double* q);

class WindingNumber {
 public:
  static constexpr int kLeafSize = 8;
  // Measured on bunny00 (75K triangles) over its bounding box: accuracy 2
  // gives |error| up to 0.04 (mean 0.007) at 6 us a query, 4 up to 0.008,
  // 8 below 1e-3 (the error falls as 1 / accuracy^2).
  static constexpr double kDefaultAccuracy = 2.0;
  static constexpr double kFineAccuracy = 8.0;
  // Points with a fast value within this of 1/2 are decided at kFineAccuracy.
  static constexpr double kDecisionMargin = 0.1;

  WindingNumber() = default;
  // Over the triangles of s (indices must be valid; any orientation, open or
  // not). accuracy > 1: how many radii away a cluster is summarised.
  explicit WindingNumber(const Surface& s, double accuracy = kDefaultAccuracy);

  // The winding number at q, fast (see above). Const, no allocation: safe
  // from many threads.
  double operator()(const double q[3]) const;
  // The same with another accuracy.
  double at(const double q[3], double accuracy) const;
  // The same summed over every triangle exactly (for tests).
  double exact(const double q[3]) const;
  // w(q) >= 1/2, decided at the fine accuracy when the fast value is near
  // 1/2 (where the answer matters and the error could flip it).
  bool inside(const double q[3]) const;

  size_t num_triangles() const { return pts_.size() / 9; }

 private:
  // A cluster: its area-weighted centre, total area vector (half the sum of
  // the triangles' cross products), the radius of a ball around the centre
  // holding its triangles, and either two children (first >= 0: nodes
  // first and first + 1) or a leaf's triangle range.
  struct Node {
    double centre[3];
    double area[3];
    double moment[9];  // C, row-major
    double radius;
    int32_t first;   // >= 0: first child; < 0: ~(first triangle slot)
    uint32_t count;  // triangles under the node
  };

  void build(uint32_t self, std::vector<uint32_t>& order, const std::vector<double>& centroids,
             uint32_t b, uint32_t e);

  std::vector<Node> nodes_;
  std::vector<double> pts_;  // 9 per triangle, in tree order
  double accuracy_ = kDefaultAccuracy;
};

}  // namespace vtm
