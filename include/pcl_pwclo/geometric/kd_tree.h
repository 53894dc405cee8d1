// A KD-tree over a cloud of 3-D points, for the geometric registration's neighbour searches
// (nanoflann behind a pointer: no nanoflann header reaches the public API).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "pcl_pwclo/dataset/scan.h"

namespace pcl_pwclo::geometric {

class KdTree {
 public:
  /// Builds the tree over `points` (copied: the tree owns its cloud).
  explicit KdTree(Points points);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;

  const Points& points() const;
  std::size_t size() const { return std::size_t(points().rows()); }

  /// The nearest point to q: its index, or -1 when the cloud is empty or it lies farther than
  /// max_distance (squared distance in `d2`).
  int nearest(const float* q, float max_distance, float& d2) const;
  /// The k nearest points to q, ascending distance (fewer when the cloud is smaller). With
  /// epsilon > 0 approximate: each found distance within (1 + epsilon) of the true k-th (nanoflann's
  /// eps; faster).
  void knn(const float* q, int k, std::vector<std::uint32_t>& index, std::vector<float>& d2, float epsilon = 0.f) const;

 private:
  struct Index;
  std::unique_ptr<Index> index_;  // the cloud and its tree (on the heap: the tree points into the cloud)
};

}  // namespace pcl_pwclo::geometric
