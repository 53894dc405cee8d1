// The points PWCLORegistration takes from a PCL cloud, and the conversions of those rows for the
// network (x y z reflectance) and the refinement (x y z): finite, at least the minimum range from
// the sensor, and, for the source, those of setIndices(). LocalMapOdometry selects its scans' points
// by the same rule.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_traits.h>
#include <pcl/point_types.h>
#include <pcl/types.h>

#include <cmath>
#include <string>
#include <vector>

#include "pcl_pwclo/dataset/scan.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {
namespace detail {

/// The rows of `cloud` the registration uses: those of `indices` (every row when null) whose
/// point is finite and at least min_range_m from the sensor (the origin of the cloud's frame).
/// Throws pcl_pwclo::Error naming `which` cloud for an index outside it.
template <typename PointT>
std::vector<int> usableRows(const pcl::PointCloud<PointT>& cloud, const pcl::Indices* indices, double min_range_m,
                            const char* which) {
  const double min2 = min_range_m * min_range_m;
  std::vector<int> rows;
  rows.reserve(indices ? indices->size() : cloud.size());
  auto keep = [&](std::size_t i) {
    const PointT& p = cloud[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return;
    if (double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z < min2) return;
    rows.push_back(static_cast<int>(i));
  };
  if (indices) {
    for (const auto i : *indices) {
      if (i < 0 || static_cast<std::size_t>(i) >= cloud.size()) {
        throw pcl_pwclo::Error(std::string("PWCLORegistration: index ") + std::to_string(i) +
                               " of setIndices() is outside the " + which + " cloud of " +
                               std::to_string(cloud.size()) + " points");
      }
      keep(static_cast<std::size_t>(i));
    }
  } else {
    for (std::size_t i = 0; i < cloud.size(); ++i) keep(i);
  }
  return rows;
}

/// Throws pcl_pwclo::Error naming `which` cloud when `rows` (usableRows) is empty.
inline void requireRows(const std::vector<int>& rows, std::size_t cloud_size, const pcl::Indices* indices,
                        double min_range_m, const char* which) {
  if (!rows.empty()) return;
  throw pcl_pwclo::Error(
      std::string("PWCLORegistration ") + which + ": no usable point (" + std::to_string(cloud_size) + " points" +
      (indices ? ", " + std::to_string(indices->size()) + " of them in setIndices()" : std::string()) +
      "; none finite and at least " + std::to_string(min_range_m) +
      " m from the sensor); lower setMinimumRange() or check the cloud");
}

/// Those rows' x y z and, when the point type has one, intensity as reflectance.
template <typename PointT>
pcl_pwclo::Scan toScan(const pcl::PointCloud<PointT>& cloud, const std::vector<int>& rows) {
  pcl_pwclo::Scan scan(static_cast<Eigen::Index>(rows.size()), 4);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const PointT& p = cloud[static_cast<std::size_t>(rows[k])];
    float reflectance = 0.0f;
    if constexpr (pcl::traits::has_intensity_v<PointT>) reflectance = p.intensity;
    scan.row(static_cast<Eigen::Index>(k)) << p.x, p.y, p.z, reflectance;
  }
  return scan;
}

/// Those rows as x y z, for the refinement.
template <typename PointT>
pcl::PointCloud<pcl::PointXYZ>::ConstPtr toXYZ(const pcl::PointCloud<PointT>& cloud, const std::vector<int>& rows) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  xyz->resize(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const PointT& p = cloud[static_cast<std::size_t>(rows[k])];
    (*xyz)[k] = pcl::PointXYZ(p.x, p.y, p.z);
  }
  return xyz;
}

}  // namespace detail

}  // namespace pcl_pwclo
