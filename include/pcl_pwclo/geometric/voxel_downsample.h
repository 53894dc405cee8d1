// Voxel downsampling: one point per occupied cubic voxel, the centroid of the points in it.
#pragma once

#include <cstdint>
#include <vector>

#include "pcl_pwclo/dataset/scan.h"

namespace pcl_pwclo::geometric {

/// The centroids of the occupied voxels of edge `voxel_m` (> 0) of the finite points of `points`,
/// in the order of the voxels' first points (deterministic). Non-finite points are skipped.
/// Throws pcl_pwclo::Error for a voxel that is not > 0 or too small for the cloud's extent (a voxel
/// index beyond 2^20 along an axis). With `voxel_of`, each input point's output row (kNoVoxel for
/// a non-finite point), so that per-point values can be averaged per voxel.
constexpr std::uint32_t kNoVoxel = 0xffffffffu;
Points voxelDownsample(const Points& points, double voxel_m, std::vector<std::uint32_t>* voxel_of = nullptr);

}  // namespace pcl_pwclo::geometric
