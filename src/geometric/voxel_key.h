// The hash key of a point's voxel: three 21-bit signed voxel indices packed into 64 bits.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <string>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::geometric {

/// Voxel indices beyond +-2^20 do not fit the key: a cloud that wide for its voxel is refused.
constexpr std::int64_t kVoxelIndexLimit = std::int64_t(1) << 20;

inline Eigen::Vector3i voxelIndex(const Eigen::Vector3f& p, double inv_voxel) {
  return Eigen::Vector3i(int(std::floor(p.x() * inv_voxel)), int(std::floor(p.y() * inv_voxel)),
                         int(std::floor(p.z() * inv_voxel)));
}

inline std::uint64_t packVoxelKey(const Eigen::Vector3i& v) {
  auto part = [](int c) { return std::uint64_t(std::int64_t(c) + kVoxelIndexLimit) & ((std::uint64_t(1) << 21) - 1); };
  return part(v.x()) | (part(v.y()) << 21) | (part(v.z()) << 42);
}

/// The key of p's voxel; throws pcl_pwclo::Error (naming `what` and the voxel) when p is too far out.
inline std::uint64_t voxelKey(const Eigen::Vector3f& p, double inv_voxel, const char* what, double voxel_m) {
  for (int a = 0; a < 3; ++a) {
    if (std::abs(double(p[a]) * inv_voxel) >= double(kVoxelIndexLimit)) {
      throw pcl_pwclo::Error(std::string(what) + ": a point at " + std::to_string(p[a]) +
                             " m is more than 2^20 voxels of " + std::to_string(voxel_m) +
                             " m from the origin; use a larger voxel or crop the cloud");
    }
  }
  return packVoxelKey(voxelIndex(p, inv_voxel));
}

}  // namespace pcl_pwclo::geometric
