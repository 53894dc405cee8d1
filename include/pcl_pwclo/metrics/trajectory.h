// Trajectory errors reported next to the KITTI metric, the way evo and KISS-ICP do: the absolute
// trajectory error after a rigid alignment, and the relative error of every frame pair.
#pragma once

#include <cstddef>
#include <vector>

#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo {

/// The rigid transform (rotation + translation, no scale) that best maps the result's positions
/// onto the ground truth's in the least-squares sense (Umeyama 1991, through Eigen::umeyama).
/// Needs equal sizes (throws pcl_pwclo::Error naming both counts).
SE3 alignRigid(const std::vector<SE3>& gt, const std::vector<SE3>& result);

/// ATE: the RMSE in metres of the result's positions, aligned by alignRigid(), against the ground
/// truth's. Exactly 0 for an identical result.
double absoluteTrajectoryError(const std::vector<SE3>& gt, const std::vector<SE3>& result);

/// The errors at one frame i.
struct FrameError {
  std::size_t frame = 0;
  double distance_m = 0.0;        ///< ground-truth path distance from frame 0 to frame i
  double position_error_m = 0.0;  ///< |aligned result position - ground-truth position|
  /// Relative error of the pair (i-1, i): E = (P_{i-1}^-1 P_i)^-1 (G_{i-1}^-1 G_i), the KITTI error
  /// of a one-frame segment. 0 for frame 0.
  double relative_t_m = 0.0;
  double relative_r_deg = 0.0;
  /// The pair's rotation error as a rotation vector [deg] about the trajectory's own axes (camera
  /// frame for KITTI poses: x pitch, y yaw, z roll), signed as the estimate against the ground
  /// truth: log((G_{i-1}^-1 G_i)^-1 (P_{i-1}^-1 P_i)). Its norm is relative_r_deg. Its mean over
  /// the pairs is a bias, which adds up along the trajectory (and so into r_rel) where random
  /// errors partly cancel.
  Vec3 relative_r_axis_deg = Vec3::Zero();
  /// The pair's true and estimated rotations as rotation vectors [deg] about the same axes:
  /// log(G_{i-1}^-1 G_i) and log(P_{i-1}^-1 P_i).
  Vec3 true_r_axis_deg = Vec3::Zero();
  Vec3 estimated_r_axis_deg = Vec3::Zero();
};

/// The errors of every frame (position after alignRigid(), and frame-to-frame relative errors).
std::vector<FrameError> frameErrors(const std::vector<SE3>& gt, const std::vector<SE3>& result);

/// How much of each axis' true one-pair rotation the estimate follows: per axis, the least-squares
/// slope (with an intercept) of the estimated on the true rotation-vector component over the pairs
/// (frame 0 excluded): 1 tracks it, 0 ignores it (an estimate stuck at a constant), 0.4 follows
/// 40 % of it. NaN for an axis whose true component does not vary (or with fewer than 3 pairs).
Vec3 rotationTrackingSlope(const std::vector<FrameError>& frames);

}  // namespace pcl_pwclo
