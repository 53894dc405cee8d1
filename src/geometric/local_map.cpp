#include "pcl_pwclo/geometric/local_map.h"

#include <cmath>
#include <string>

#include "geometric/voxel_key.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::geometric {

void validate(const LocalMapOptions& o) {
  auto fail = [](const std::string& what) { throw pcl_pwclo::Error("local map: " + what); };
  if (!(o.voxel_m > 0) || !std::isfinite(o.voxel_m)) fail("the voxel must be > 0 m, got " + std::to_string(o.voxel_m));
  if (o.points_per_voxel < 1)
    fail("the points per voxel must be at least 1, got " + std::to_string(o.points_per_voxel));
  if (!(o.min_spacing_m >= 0) || !std::isfinite(o.min_spacing_m))
    fail("the minimum spacing must be >= 0 m, got " + std::to_string(o.min_spacing_m));
  if (!(o.radius_m > 0) || !std::isfinite(o.radius_m))
    fail("the radius must be > 0 m, got " + std::to_string(o.radius_m));
  validate(o.geometry);
}

LocalMap::LocalMap(const LocalMapOptions& options) : options_(options) {
  validate(options_);
}
LocalMap::~LocalMap() = default;
LocalMap::LocalMap(LocalMap&&) noexcept = default;
LocalMap& LocalMap::operator=(LocalMap&&) noexcept = default;

void LocalMap::clear() {
  voxels_.clear();
  size_ = 0;
  geometry_.reset();
}

void LocalMap::insert(const ScanGeometry& scan, const SE3& pose, const std::vector<float>& weights, float min_weight) {
  if (!weights.empty() && weights.size() != scan.size()) {
    throw pcl_pwclo::Error("local map: " + std::to_string(weights.size()) + " weights for a scan of " +
                           std::to_string(scan.size()) + " points; give one per point or none");
  }
  const Eigen::Matrix3d R = pose.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = pose.topRightCorner<3, 1>();
  const double inv = 1.0 / options_.voxel_m;
  const float spacing2 = float(options_.min_spacing_m * options_.min_spacing_m);
  const std::size_t cap = std::size_t(options_.points_per_voxel);
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!weights.empty() && weights[i] < min_weight) continue;
    const Eigen::Vector3f p = (R * scan.points().row(Eigen::Index(i)).transpose().cast<double>() + t).cast<float>();
    std::vector<Entry>& voxel = voxels_[voxelKey(p, inv, "local map", options_.voxel_m)];
    // The newest observation replaces the voxel's point within the spacing, else its oldest when
    // the voxel is full; the voxel's points stay in the order they were observed.
    std::size_t replaced = voxel.size();
    for (std::size_t k = 0; k < voxel.size() && replaced == voxel.size(); ++k) {
      if ((voxel[k].point - p).squaredNorm() < spacing2) replaced = k;
    }
    if (replaced == voxel.size() && voxel.size() >= cap) replaced = 0;
    if (replaced < voxel.size()) {
      voxel.erase(voxel.begin() + std::ptrdiff_t(replaced));
    } else {
      ++size_;
    }
    voxel.push_back(Entry{p, R * scan.covariances()[i] * R.transpose(), R * scan.normals()[i]});
  }
  // Keep the voxels near the sensor.
  const float r2 = float(options_.radius_m * options_.radius_m);
  const Eigen::Vector3f centre = t.cast<float>();
  for (auto it = voxels_.begin(); it != voxels_.end();) {
    if (it->second.empty() || (it->second.front().point - centre).squaredNorm() > r2) {
      size_ -= it->second.size();
      it = voxels_.erase(it);
    } else {
      ++it;
    }
  }
  geometry_.reset();
}

const ScanGeometry& LocalMap::geometry() const {
  if (geometry_) return *geometry_;
  if (size_ == 0) throw pcl_pwclo::Error("local map: the map is empty; insert a scan first");
  Points points(Eigen::Index(size_), 3);
  Covariances covariances;
  Normals normals;
  covariances.reserve(size_);
  normals.reserve(size_);
  Eigen::Index row = 0;
  for (const auto& [key, voxel] : voxels_) {
    for (const Entry& e : voxel) {
      points.row(row++) = e.point.transpose();
      covariances.push_back(e.covariance);
      normals.push_back(e.normal);
    }
  }
  geometry_ =
      std::make_unique<ScanGeometry>(std::move(points), std::move(covariances), std::move(normals), options_.geometry);
  return *geometry_;
}

}  // namespace pcl_pwclo::geometric
