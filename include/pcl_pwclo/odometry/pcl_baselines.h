// PCL's own registrations as odometry baselines: ICP point-to-point, ICP point-to-plane
// (IterativeClosestPointWithNormals, normals timed as preprocessing), GICP and NDT. Two parameter
// sets: "shared", one documented set for all four (BaselineOptions' defaults: voxel 0.25 m, maximum
// correspondence distance 1.0 m, the KITTI setting of fast_gicp's and small_gicp's benchmarks), and
// "tuned", one set per method selected on validation data by scripts/tune-baselines.sh
// (tunedBaselineOptions; docs/benchmarks.md, "Tuned baselines"). PCL 1.13's four are single-threaded.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <memory>
#include <string>
#include <vector>

#include "pcl_pwclo/odometry/odometry_method.h"

namespace pcl_pwclo {

struct BaselineOptions {
  double voxel_m = 0.25;              ///< voxel-grid downsampling of every scan
  double max_correspondence_m = 1.0;  ///< ICP, ICP point-to-plane and GICP
  double max_range_m = 0.0;           ///< drop points farther than this (0: keep all)
  int max_iterations = 50;            ///< ICP, ICP point-to-plane, GICP
  double transformation_epsilon = 1e-6;
  int normal_k = 20;              ///< neighbours for point-to-plane normals
  double ndt_resolution_m = 1.0;  ///< NDT voxel size
  double ndt_step_m = 0.1;        ///< NDT line-search step
  int ndt_max_iterations = 35;
  double ndt_epsilon = 1e-4;  ///< PCL's tutorial value 0.01 stops 1.13's NDT after one step
};

/// The shared settings of ICP, ICP point-to-plane and GICP: correspondence distance, iterations, epsilon.
template <typename Reg>
void applyCorrespondenceOptions(Reg& reg, const BaselineOptions& o) {
  reg.setMaxCorrespondenceDistance(o.max_correspondence_m);
  reg.setMaximumIterations(o.max_iterations);
  reg.setTransformationEpsilon(o.transformation_epsilon);
}

/// The settings of NDT (a pcl::NormalDistributionsTransform).
template <typename Ndt>
void applyNdtOptions(Ndt& reg, const BaselineOptions& o) {
  reg.setResolution(float(o.ndt_resolution_m));
  reg.setStepSize(o.ndt_step_m);
  reg.setMaximumIterations(o.ndt_max_iterations);
  reg.setTransformationEpsilon(o.ndt_epsilon);
}

/// `cloud` with surface normals from its `k` nearest neighbours (what ICP point-to-plane needs);
/// points whose neighbourhood gives no plane are dropped.
pcl::PointCloud<pcl::PointNormal>::Ptr estimateNormals(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud, int k);

/// The names accepted by makeBaseline: icp, icp_plane, gicp, ndt (the one list of them: the tools'
/// --method, pwclo_odometry --list-methods and through it the scripts).
inline const std::vector<std::string>& baselineNames() {
  static const std::vector<std::string> names{"icp", "icp_plane", "gicp", "ndt"};
  return names;
}

/// Which parameter set a baseline runs with (pwclo_odometry --baseline-params).
enum class BaselineParams {
  kShared,  ///< BaselineOptions' defaults, the same for every method
  kTuned    ///< tunedBaselineOptions(method)
};

/// "shared" or "tuned"; throws pcl_pwclo::Error naming the value and the choices for anything else.
BaselineParams parseBaselineParams(const std::string& name);

/// The parameter set of `method` selected by scripts/tune-baselines.sh on validation sequences only
/// (docs/benchmarks.md, "Tuned baselines": the grid, the rule and every configuration tried).
/// Throws pcl_pwclo::Error for a name that is not in baselineNames().
BaselineOptions tunedBaselineOptions(const std::string& method);

/// BaselineOptions{} for kShared, tunedBaselineOptions(method) for kTuned.
BaselineOptions baselineOptions(const std::string& method, BaselineParams params);

/// Creates one of PCL's registrations as an odometry method; throws pcl_pwclo::Error for an unknown name.
std::unique_ptr<OdometryMethod> makeBaseline(const std::string& name, const BaselineOptions& options = {});

}  // namespace pcl_pwclo
