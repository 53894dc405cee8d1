// What the geometric registration computes for one cloud, once: the voxel-downsampled points,
// their KD-tree, plane-regularised covariances and normals, and (on first use) the voxel
// distributions of voxelised GICP. A cloud prepared as a source serves as a target too, so that
// scan-to-scan odometry prepares every scan once.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "pcl_pwclo/dataset/scan.h"
#include "pcl_pwclo/geometric/covariances.h"
#include "pcl_pwclo/geometric/kd_tree.h"
#include "pcl_pwclo/geometric/voxel_distributions.h"

namespace pcl_pwclo::geometric {

struct GeometryOptions {
  double voxel_m = 0.25;  ///< voxel downsampling of the cloud (> 0)
  int neighbours = 10;    ///< k of each point's covariance and normal (>= 3)
  /// > 0: one covariance per cubic cell of this edge, shared by the cell's points
  /// (estimateSharedCovariances: a search per cell); 0: each point's own k nearest neighbours
  double covariance_cell_m = 0.0;
};

/// Throws pcl_pwclo::Error naming the option when one is out of range.
void validate(const GeometryOptions& o);

class ScanGeometry {
 public:
  /// Downsamples the finite points of `raw`, builds the tree and the covariances. With `voxel_of`:
  /// each raw point's row in points() (voxelDownsample).
  ScanGeometry(const Points& raw, const GeometryOptions& options, std::vector<std::uint32_t>* voxel_of = nullptr);
  /// Points whose covariances and normals are known already (a local map's, each computed in its
  /// own scan): only the tree is built. Throws pcl_pwclo::Error when the counts differ.
  ScanGeometry(Points points, Covariances covariances, Normals normals, const GeometryOptions& options);

  const GeometryOptions& options() const { return options_; }
  const Points& points() const { return tree_.points(); }
  std::size_t size() const { return tree_.size(); }
  const KdTree& tree() const { return tree_; }
  const Covariances& covariances() const { return covariances_; }
  const Normals& normals() const { return normals_; }
  /// The voxel distributions of edge voxel_m, built on the first call for that size and kept
  /// (the last two sizes: a coarse and a precise pass); not thread-safe: call it before sharing a
  /// ScanGeometry between threads.
  const VoxelDistributions& voxels(double voxel_m) const;

 private:
  GeometryOptions options_;
  KdTree tree_;
  Covariances covariances_;
  Normals normals_;
  mutable std::unique_ptr<VoxelDistributions> voxels_[2];  // [0] the last used
};

}  // namespace pcl_pwclo::geometric
