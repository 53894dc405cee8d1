#include "pcl_pwclo/geometric/scan_geometry.h"

#include <cmath>
#include <string>
#include <utility>

#include "pcl_pwclo/geometric/voxel_downsample.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::geometric {

void validate(const GeometryOptions& o) {
  if (!(o.voxel_m > 0) || !std::isfinite(o.voxel_m))
    throw pcl_pwclo::Error("geometric registration: the voxel size must be > 0 m, got " + std::to_string(o.voxel_m));
  if (o.neighbours < 3)
    throw pcl_pwclo::Error("geometric registration: the neighbours of a covariance must be at least 3, got " +
                           std::to_string(o.neighbours));
  if (!(o.covariance_cell_m >= 0) || !std::isfinite(o.covariance_cell_m))
    throw pcl_pwclo::Error("geometric registration: the covariance cell must be >= 0 m (0: neighbours), got " +
                           std::to_string(o.covariance_cell_m));
}

namespace {
Points checkedDownsample(const Points& raw, const GeometryOptions& o, std::vector<std::uint32_t>* voxel_of) {
  validate(o);
  return voxelDownsample(raw, o.voxel_m, voxel_of);
}
}  // namespace

ScanGeometry::ScanGeometry(const Points& raw, const GeometryOptions& options, std::vector<std::uint32_t>* voxel_of)
    : options_(options), tree_(checkedDownsample(raw, options, voxel_of)) {
  if (options_.covariance_cell_m > 0) {
    estimateSharedCovariances(tree_, options_.covariance_cell_m, options_.neighbours, covariances_, normals_);
  } else {
    estimateCovariances(tree_, options_.neighbours, covariances_, normals_);
  }
}

ScanGeometry::ScanGeometry(Points points, Covariances covariances, Normals normals, const GeometryOptions& options)
    : options_(options), tree_(std::move(points)), covariances_(std::move(covariances)), normals_(std::move(normals)) {
  validate(options_);
  if (covariances_.size() != tree_.size() || normals_.size() != tree_.size()) {
    throw pcl_pwclo::Error("geometric registration: " + std::to_string(tree_.size()) + " points with " +
                           std::to_string(covariances_.size()) + " covariances and " + std::to_string(normals_.size()) +
                           " normals; give one of each per point");
  }
}

const VoxelDistributions& ScanGeometry::voxels(double voxel_m) const {
  if (voxels_[0] && voxels_[0]->voxelSize() == voxel_m) return *voxels_[0];
  std::swap(voxels_[0], voxels_[1]);
  if (!voxels_[0] || voxels_[0]->voxelSize() != voxel_m) {
    voxels_[0] = std::make_unique<VoxelDistributions>(points(), covariances_, voxel_m);
  }
  return *voxels_[0];
}

}  // namespace pcl_pwclo::geometric
