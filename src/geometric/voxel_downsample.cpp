#include "pcl_pwclo/geometric/voxel_downsample.h"

#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

#include "geometric/voxel_key.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::geometric {

Points voxelDownsample(const Points& points, double voxel_m, std::vector<std::uint32_t>* voxel_of) {
  if (!(voxel_m > 0) || !std::isfinite(voxel_m))
    throw pcl_pwclo::Error("voxel downsampling: the voxel size must be > 0 m, got " + std::to_string(voxel_m));
  const double inv = 1.0 / voxel_m;
  std::unordered_map<std::uint64_t, std::uint32_t> slot;
  slot.reserve(std::size_t(points.rows()) / 2 + 1);
  std::vector<Eigen::Vector4d> sums;  // x y z count
  if (voxel_of) voxel_of->assign(std::size_t(points.rows()), kNoVoxel);
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::Vector3f p = points.row(i).transpose();
    if (!p.allFinite()) continue;
    const std::uint64_t key = voxelKey(p, inv, "voxel downsampling", voxel_m);
    auto [it, fresh] = slot.try_emplace(key, std::uint32_t(sums.size()));
    if (fresh) sums.emplace_back(Eigen::Vector4d::Zero());
    sums[it->second] += Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
    if (voxel_of) (*voxel_of)[std::size_t(i)] = it->second;
  }
  Points out(Eigen::Index(sums.size()), 3);
  for (std::size_t v = 0; v < sums.size(); ++v) {
    out.row(Eigen::Index(v)) = (sums[v].head<3>() / sums[v][3]).cast<float>().transpose();
  }
  return out;
}

}  // namespace pcl_pwclo::geometric
