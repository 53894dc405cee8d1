// A local map for scan-to-map odometry: the registered scans' downsampled points with their
// plane-regularised covariances and normals (each computed once, in its own scan, and turned into
// the map frame on insertion), held in a voxel hash with at most points_per_voxel points a voxel,
// no two of a voxel closer than min_spacing_m, and only voxels within radius_m of the last
// insertion's sensor position: bounded in memory whatever the sequence's length (a voxel map as
// in KISS-ICP, Vizzo et al., RA-L 2023, Sec. III-D). Unlike KISS-ICP's, which keeps a voxel's
// first points, the newest observation replaces the nearest within the spacing, or the oldest
// when the voxel is full: a surface first seen from far away, sparse and with poor covariances, is
// re-observed from close by as the sensor approaches (on the validation highway 0.13 % t_rel
// against 0.41 % keeping the first: docs/benchmarks.md, "The map mode").
#pragma once

#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "pcl_pwclo/geometric/scan_geometry.h"
#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo::geometric {

struct LocalMapOptions {
  double voxel_m = 0.5;        ///< the hash's voxel edge (> 0)
  int points_per_voxel = 8;    ///< at most this many points a voxel (>= 1)
  double min_spacing_m = 0.2;  ///< a new point this close to one of its voxel's is not added (>= 0)
  double radius_m = 50.0;      ///< voxels farther from the last insertion's sensor position are dropped (> 0)
  GeometryOptions geometry;    ///< the tree's and the registration's view of the map (its voxel_m unused)
};

/// Throws pcl_pwclo::Error naming the option when one is out of range.
void validate(const LocalMapOptions& o);

class LocalMap {
 public:
  explicit LocalMap(const LocalMapOptions& options = {});
  ~LocalMap();
  LocalMap(LocalMap&&) noexcept;
  LocalMap& operator=(LocalMap&&) noexcept;

  const LocalMapOptions& options() const { return options_; }
  /// Adds the points of `scan` (placed by `pose`: scan -> map) whose weight is at least
  /// min_weight (`weights`: one per point of the scan; empty: all), then drops the voxels farther
  /// than radius_m from the pose's position. Throws pcl_pwclo::Error for a weight count that does not
  /// match or a point beyond the voxel hash's range.
  void insert(const ScanGeometry& scan, const SE3& pose, const std::vector<float>& weights = {},
              float min_weight = 0.0f);
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  void clear();
  /// The map as a target for alignScans (points, tree, covariances, normals), rebuilt on the first
  /// call after an insertion. Throws pcl_pwclo::Error when the map is empty.
  const ScanGeometry& geometry() const;

 private:
  struct Entry {
    Eigen::Vector3f point;
    Eigen::Matrix3d covariance;
    Eigen::Vector3d normal;
  };
  LocalMapOptions options_;
  std::unordered_map<std::uint64_t, std::vector<Entry>> voxels_;
  std::size_t size_ = 0;
  mutable std::unique_ptr<ScanGeometry> geometry_;  // null: stale
};

}  // namespace pcl_pwclo::geometric
