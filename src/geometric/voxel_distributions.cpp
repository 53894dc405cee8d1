#include "pcl_pwclo/geometric/voxel_distributions.h"

#include <cmath>
#include <string>

#include "geometric/voxel_key.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::geometric {

VoxelDistributions::VoxelDistributions(const Points& points, const Covariances& covariances, double voxel_m)
    : voxel_m_(voxel_m), inv_(1.0 / voxel_m) {
  if (!(voxel_m > 0) || !std::isfinite(voxel_m))
    throw pcl_pwclo::Error("voxelised GICP: the voxel size must be > 0 m, got " + std::to_string(voxel_m));
  std::vector<double> counts;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::Vector3f p = points.row(i).transpose();
    auto [it, fresh] = slot_.try_emplace(voxelKey(p, inv_, "voxelised GICP", voxel_m), std::uint32_t(means_.size()));
    if (fresh) {
      means_.emplace_back(Eigen::Vector3d::Zero());
      covariances_.emplace_back(Eigen::Matrix3d::Zero());
      counts.push_back(0.0);
    }
    means_[it->second] += p.cast<double>();
    covariances_[it->second] += covariances[std::size_t(i)];
    counts[it->second] += 1.0;
  }
  for (std::size_t v = 0; v < means_.size(); ++v) {
    means_[v] /= counts[v];
    covariances_[v] /= counts[v];
  }
}

int VoxelDistributions::find(const Eigen::Vector3f& q) const {
  for (int a = 0; a < 3; ++a) {
    if (!(std::abs(double(q[a]) * inv_) < double(kVoxelIndexLimit))) return -1;
  }
  const auto it = slot_.find(packVoxelKey(voxelIndex(q, inv_)));
  return it == slot_.end() ? -1 : int(it->second);
}

}  // namespace pcl_pwclo::geometric
