// A bounding-volume tree of axis-aligned boxes over the triangles of a
// surface: closest point on the surface, triangles whose boxes overlap a box,
// triangles whose boxes an axis-parallel line (or part of it) passes through.
//
// Layout: flat arrays, no pointers. Each internal node stores the boxes of
// its two children side by side, so a query decides both children from one
// cache line pair before descending. Leaves are ranges of at most kLeafSize
// triangles in "slot" order; the tree keeps its own copy of the 9 corner
// coordinates of every triangle in slot order (bitwise equal to the
// surface's doubles, so exact predicates on them are exact on the surface),
// which makes it independent of the Surface once built.
//
// Built by median split of the triangle centroids along the longest axis of
// their bounds: O(n log n) (nth_element per level), balanced depth.
// Queries are const and allocate nothing on the heap: safe from many threads.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "../../vtm.h"

namespace vtm {

class WindingNumber;

// A uniform grid over a closed surface's box, for inside() (inside.h). A
// cell that no triangle box meets is whole: inside (1) or outside (0) as a
// whole, and a point in it is off the surface, so its exact answer is the
// cell's. The other cells are mixed (2); a point in one is decided by a
// short axis ray to the nearest whole cell along that axis (exit), instead
// of a ray across the whole surface. Built by build_inside_cells; empty by
// default.
struct InsideCells {
  static constexpr uint8_t kOutside = 0, kInside = 1, kMixed = 2;
  static constexpr size_t kNoCell = ~size_t(0);
  static constexpr int kMaxExitSteps = 8;
  double origin[3] = {0, 0, 0};
  double h = 0, inv_h = 0;
  int n[3] = {0, 0, 0};
  std::vector<uint8_t> side;  // per cell, x fastest
  // Per mixed cell, its exit: 0 for none, else 1 + direction + 6 (steps - 1),
  // direction 2 axis + (0 for -, 1 for +), the whole cell steps cells away.
  std::vector<uint8_t> exit;

  // The cell holding p, kNoCell outside the grid or when there is none.
  size_t cell_of(const double p[3], int ijk[3]) const {
    if (side.empty()) return kNoCell;
    size_t index = 0;
    for (int k = 2; k >= 0; --k) {
      const double u = std::floor((p[k] - origin[k]) * inv_h);
      if (!(u >= 0 && u < double(n[k]))) return kNoCell;  // NaN too
      ijk[k] = int(u);
      index = index * size_t(n[k]) + size_t(u);
    }
    return index;
  }
};

class AabbTree {
 public:
  static constexpr int kLeafSize = 4;
  static constexpr uint32_t kNone = 0xffffffffu;

  AabbTree() = default;
  explicit AabbTree(const Surface& s) { build(s); }
  // Builds over the triangles of s (indices must be valid). Replaces any
  // previous content.
  void build(const Surface& s);
  void build(const double* points, size_t num_points, const uint32_t* triangles,
             size_t num_triangles);

  size_t num_triangles() const { return tri_id_.size(); }
  bool empty() const { return tri_id_.empty(); }
  // The box of all triangles (undefined when empty).
  const double* lo() const { return root_lo_; }
  const double* hi() const { return root_hi_; }
  // The 9 coordinates (a, b, c) of triangle t (original index), as stored.
  const double* triangle_points(uint32_t t) const { return &pts_[9 * size_t(slot_of_[t])]; }

  struct Closest {
    double sq_distance = std::numeric_limits<double>::infinity();
    double distance = std::numeric_limits<double>::infinity();
    double point[3] = {0, 0, 0};
    uint32_t triangle = kNone;  // original triangle index; kNone if nothing found
  };
  // The point of the surface closest to p. Only triangles strictly closer
  // than sqrt(max_sq_distance) are considered: with a finite bound, a miss
  // returns triangle == kNone. `hint` (a triangle likely near p, e.g. the
  // answer for a neighbouring query) only speeds the search up.
  Closest closest(const double p[3],
                  double max_sq_distance = std::numeric_limits<double>::infinity(),
                  uint32_t hint = kNone) const;
  double distance(const double p[3]) const { return closest(p).distance; }

  // Calls f(triangle, pts) for every triangle whose box meets the closed box
  // [lo, hi]; pts are its 9 coordinates. Order unspecified.
  template <class F>
  void for_each_in_box(const double lo[3], const double hi[3], F&& f) const;
  std::vector<uint32_t> triangles_in_box(const double lo[3], const double hi[3]) const;

  // Calls f(triangle, pts) for every triangle whose box meets the part of
  // the line {p + t e_axis} with p[axis] + t in [tmin, tmax] (closed; pass
  // -inf/+inf for the whole line). p[axis] itself is ignored.
  template <class F>
  void for_each_on_line(int axis, const double p[3], double tmin, double tmax, F&& f) const;
  std::vector<uint32_t> triangles_on_line(
      int axis, const double p[3], double tmin = -std::numeric_limits<double>::infinity(),
      double tmax = std::numeric_limits<double>::infinity()) const;

  // The domain of a repaired surface (`--repair`, issue 17) is not the ray
  // parity of its triangles, which may have cuts and overlaps, but
  // {w >= 1/2} of the input's winding number: inside(tree, p) and
  // inside_line ask w when it is set (not owned; null by default, kept by
  // build()).
  void set_winding(const WindingNumber* w) { winding_ = w; }
  const WindingNumber* winding() const { return winding_; }
  // With several materials (issue 16) the tree holds the interfaces too,
  // for distances and projections, while the domain is bounded by the
  // outer boundary alone: inside(tree, p) and inside_line ask this other
  // tree when it is set (not owned; null by default, kept by build()).
  void set_inside_tree(const AabbTree* t) { inside_tree_ = t; }
  const AabbTree* inside_tree() const { return inside_tree_; }
  // The whole cells that spare inside() its ray (see InsideCells; cleared
  // by build()).
  void set_inside_cells(InsideCells cells) { cells_ = std::move(cells); }
  const InsideCells& inside_cells() const { return cells_; }

 private:
  // Internal node: the boxes of child 0 and child 1, and their references.
  // A reference r >= 0 is an internal node index; r < 0 is a leaf,
  // ~r = first_slot << 3 | (count - 1).
  // Boxes in float, rounded outward (they contain the exact double boxes):
  // a node fills one 64-byte cache line, which halves the misses of a
  // query; the exact per-triangle tests in the leaves keep every query exact.
  struct alignas(64) Node {
    float lo[2][3];
    float hi[2][3];
    int32_t child[2];
  };
  static bool is_leaf(int32_t r) { return r < 0; }
  static uint32_t leaf_first(int32_t r) { return uint32_t(~r) >> 3; }
  static uint32_t leaf_count(int32_t r) { return (uint32_t(~r) & 7u) + 1; }

  int32_t build_range(std::vector<uint32_t>& idx, const std::vector<double>& centroid,
                      const std::vector<double>& box, uint32_t b, uint32_t e, double lo[3],
                      double hi[3]);

  std::vector<Node> nodes_;
  std::vector<double> pts_;        // 9 per slot
  std::vector<uint32_t> tri_id_;   // slot -> original triangle
  std::vector<uint32_t> slot_of_;  // original triangle -> slot
  const WindingNumber* winding_ = nullptr;
  const AabbTree* inside_tree_ = nullptr;
  InsideCells cells_;
  int32_t root_ = 0;
  double root_lo_[3] = {0, 0, 0}, root_hi_[3] = {0, 0, 0};
};

// ---- template definitions ----------------------------------------------

namespace aabb_detail {
template <class T, class U>
inline bool box_overlap(const T* alo, const T* ahi, const U* blo, const U* bhi) {
  return alo[0] <= bhi[0] && blo[0] <= ahi[0] && alo[1] <= bhi[1] && blo[1] <= ahi[1] &&
         alo[2] <= bhi[2] && blo[2] <= ahi[2];
}
inline double min3(double a, double b, double c) {
  return a < b ? (a < c ? a : c) : (b < c ? b : c);
}
inline double max3(double a, double b, double c) {
  return a > b ? (a > c ? a : c) : (b > c ? b : c);
}
// Does the box of the triangle pts meet the closed box [lo, hi]?
inline bool tri_box_overlap(const double* pts, const double* lo, const double* hi) {
  for (int k = 0; k < 3; ++k) {
    if (min3(pts[k], pts[3 + k], pts[6 + k]) > hi[k]) return false;
    if (max3(pts[k], pts[3 + k], pts[6 + k]) < lo[k]) return false;
  }
  return true;
}
}  // namespace aabb_detail

template <class F>
void AabbTree::for_each_in_box(const double lo[3], const double hi[3], F&& f) const {
  if (empty() || !aabb_detail::box_overlap(root_lo_, root_hi_, lo, hi)) return;
  int32_t stack[128];
  int top = 0;
  stack[top++] = root_;
  while (top > 0) {
    const int32_t r = stack[--top];
    if (is_leaf(r)) {
      const uint32_t first = leaf_first(r), count = leaf_count(r);
      for (uint32_t s = first; s < first + count; ++s) {
        const double* pts = &pts_[9 * size_t(s)];
        if (aabb_detail::tri_box_overlap(pts, lo, hi)) f(tri_id_[s], pts);
      }
      continue;
    }
    const Node& n = nodes_[r];
    for (int c = 0; c < 2; ++c)
      if (aabb_detail::box_overlap(n.lo[c], n.hi[c], lo, hi)) stack[top++] = n.child[c];
  }
}

template <class F>
void AabbTree::for_each_on_line(int axis, const double p[3], double tmin, double tmax,
                                F&& f) const {
  // The line segment as a degenerate box: exact closed containment tests.
  double lo[3] = {p[0], p[1], p[2]}, hi[3] = {p[0], p[1], p[2]};
  lo[axis] = tmin;
  hi[axis] = tmax;
  for_each_in_box(lo, hi, f);
}

}  // namespace vtm
