// The sizing field mu (paper §2.3, Eq. 9, and §3.3): the largest
// K-Lipschitz function not exceeding the local feature size on the boundary,
//   mu(x) = min over boundary points s of [ K |x - s| + lfs(s) ],
// stored on a uniform grid and computed by fast marching.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "../util/cancel.h"

namespace vtm {

// Points on the boundary with their local feature size.
struct BoundarySizes {
  std::vector<double> xyz;  // 3 per sample
  std::vector<double> lfs;  // 1 per sample, > 0
  size_t size() const { return lfs.size(); }
};

// A uniform grid of nodes: node (i, j, k) sits at origin + h * (i, j, k),
// 0 <= i < n[0] etc., stored with i fastest.
struct GridSpec {
  double origin[3] = {0, 0, 0};
  double h = 1;
  int n[3] = {0, 0, 0};

  size_t num_nodes() const { return size_t(n[0]) * size_t(n[1]) * size_t(n[2]); }
  size_t index(int i, int j, int k) const {
    return (size_t(k) * size_t(n[1]) + size_t(j)) * size_t(n[0]) + size_t(i);
  }
  void position(int i, int j, int k, double out[3]) const {
    out[0] = origin[0] + h * i;
    out[1] = origin[1] + h * j;
    out[2] = origin[2] + h * k;
  }
};

// Chooses a grid over the box [lo, hi] enlarged by a margin of two cells on
// each side, with cubic cells of side h chosen so that the grid has about
// `target_nodes` nodes, and never more than `max_nodes`.
GridSpec make_grid(const double lo[3], const double hi[3], size_t target_nodes, size_t max_nodes);

// The field on a grid: mu per node and whether the node is inside the
// domain (the initial sampling only uses inside nodes).
struct SizingGrid {
  GridSpec grid;
  std::vector<float> mu;        // 1 per node
  std::vector<uint8_t> inside;  // 1 per node: 1 inside the domain, 0 outside

  // mu at any point by trilinear interpolation of the 8 surrounding nodes.
  // Outside the grid the point is first clamped to the grid's box, so the
  // value is that of the nearest point of the box (the grid has a margin of
  // two cells around the domain, so the mesher never needs more).
  double eval(const double p[3]) const;
};

// Fast marching (§3.3), with the boundary samples as the paper's "buddy"
// cells: every node of the cell holding a sample starts with the sample as
// candidate buddy; a priority queue pops the node of smallest candidate
// value, freezes it, and offers its buddy to its 6 neighbours. Each node
// ends with K |x - buddy| + lfs(buddy) for the best buddy that reached it,
// which is the exact minimum except in rare cases where the best sample's
// region of influence is thinner than a cell (the tests measure the error).
//
// Inputs:  grid      the node layout (see make_grid)
//          samples   boundary points and their lfs (non-empty)
//          K         the gradation, >= 0 (0 gives a uniform field)
//          inside    one flag per node (moved into the result)
//          cancel    polled while marching (may throw Error(Cancelled))
//          threads   for the samples' nearest neighbours (the march is
//                    sequential); the field is the same on any count
// Output:  the field on the grid.
// Complexity: O(M log M) for M nodes.
SizingGrid sizing_by_fast_marching(const GridSpec& grid, const BoundarySizes& samples, double K,
                                   std::vector<uint8_t> inside, const Canceller* cancel = nullptr,
                                   unsigned threads = 1);

// The exact field at arbitrary points: the minimum over all samples, pruned
// with a kd-tree (for tests and for checking the fast marching).
class ExactSizing {
 public:
  ExactSizing(const BoundarySizes& samples, double K);
  ~ExactSizing();
  ExactSizing(const ExactSizing&) = delete;
  ExactSizing& operator=(const ExactSizing&) = delete;
  double eval(const double p[3]) const;

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace vtm
