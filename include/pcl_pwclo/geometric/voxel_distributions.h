// The target of voxelised GICP (Koide, Yokozuka, Oishi and Banno, "Voxelized GICP for fast and
// accurate 3D point cloud registration", ICRA 2021, Sec. III): a hash of cubic voxels, each holding
// the mean of the points in it and the mean of their covariances, so that a source point finds its
// distribution by one hash look-up instead of a nearest-neighbour search.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "pcl_pwclo/dataset/scan.h"
#include "pcl_pwclo/geometric/covariances.h"

namespace pcl_pwclo::geometric {

class VoxelDistributions {
 public:
  /// The voxels of edge voxel_m (> 0; pcl_pwclo::Error otherwise) of `points` with their covariances.
  VoxelDistributions(const Points& points, const Covariances& covariances, double voxel_m);

  double voxelSize() const { return voxel_m_; }
  std::size_t size() const { return means_.size(); }
  /// The voxel holding q, or -1 when it is empty (or q lies beyond the key's range).
  int find(const Eigen::Vector3f& q) const;
  const Eigen::Vector3d& mean(int v) const { return means_[std::size_t(v)]; }
  const Eigen::Matrix3d& covariance(int v) const { return covariances_[std::size_t(v)]; }

 private:
  double voxel_m_, inv_;
  std::unordered_map<std::uint64_t, std::uint32_t> slot_;
  std::vector<Eigen::Vector3d> means_;
  std::vector<Eigen::Matrix3d> covariances_;
};

}  // namespace pcl_pwclo::geometric
