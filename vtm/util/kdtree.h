// A static kd-tree over 3D points (nanoflann), for nearest-point queries:
// poles for the local feature size, boundary samples for the exact sizing
// field, mesh vertices for the boundary quadrature.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include <nanoflann.hpp>

namespace vtm {

class PointTree {
 public:
  // Indexes n points at xyz[3i..3i+2]. The coordinates are referenced, not
  // copied: they must outlive the tree and not move.
  PointTree(const double* xyz, size_t n) : cloud_{xyz, n} {
    if (n > 0) {
      index_ = std::make_unique<Index>(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(12));
      index_->buildIndex();
    }
  }

  // The index refers to cloud_ by address: no copies, no moves.
  PointTree(const PointTree&) = delete;
  PointTree& operator=(const PointTree&) = delete;

  size_t size() const { return cloud_.n; }

  // Index of the point nearest to p (ties: nanoflann's order, deterministic),
  // and its squared distance. The tree must not be empty.
  uint32_t nearest(const double p[3], double* distance2 = nullptr) const {
    uint32_t index = 0;
    double d2 = 0;
    nanoflann::KNNResultSet<double, uint32_t> result(1);
    result.init(&index, &d2);
    index_->findNeighbors(result, p, nanoflann::SearchParams());
    if (distance2) *distance2 = d2;
    return index;
  }

  // The k nearest points to p, closest first: indices and squared
  // distances into idx and d2 (room for k each). Returns how many (< k only
  // when the tree has fewer points).
  size_t knn(const double p[3], size_t k, uint32_t* idx, double* d2) const {
    if (!index_) return 0;
    return index_->knnSearch(p, k, idx, d2);
  }

  // All points within squared distance r2 of p, as (index, squared distance).
  void within(const double p[3], double r2, std::vector<std::pair<uint32_t, double>>& out) const {
    out.clear();
    if (index_) index_->radiusSearch(p, r2, out, nanoflann::SearchParams(32, 0, false));
  }

 private:
  struct Cloud {
    const double* xyz;
    size_t n;
    size_t kdtree_get_point_count() const { return n; }
    double kdtree_get_pt(size_t i, size_t dim) const { return xyz[3 * i + dim]; }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
      return false;
    }
  };
  using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>,
                                                    Cloud, 3, uint32_t>;
  Cloud cloud_;
  std::unique_ptr<Index> index_;
};

}  // namespace vtm
