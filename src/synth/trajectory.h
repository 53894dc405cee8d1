// The ego sensor's 6-DoF trajectory in the world: the planar drive placed on the ground with the
// sensor at its mount height above the road (KITTI: 1.73 m) and tilted by its mount pitch, pitch
// and roll from the road surface plus a little body motion (pitch from braking and accelerating,
// a slow sway; docs/spec/synthetic-lidar.md §3.5).
#pragma once

#include <vector>

#include "pcl_pwclo/util/geometry.h"
#include "pcl_pwclo/util/random.h"
#include "synth/drive_plan.h"
#include "synth/ground.h"

namespace pcl_pwclo::synth {

class EgoTrajectory {
 public:
  EgoTrajectory(std::vector<SE3> world_poses, double period_s) : world_(std::move(world_poses)), period_s_(period_s) {}

  std::size_t frames() const { return world_.size() - 2; }
  double period() const { return period_s_; }
  /// World pose of the sensor at frame i (0 <= i < frames()).
  const SE3& frame(std::size_t i) const { return world_[i + 1]; }
  /// World pose at a time (0 = frame 0), interpolated (slerp), within [-period, frames * period].
  SE3 at(double time_s) const;
  /// The KITTI ground truth in the LiDAR frame: frame(0)^-1 * frame(i).
  std::vector<SE3> lidarPoses() const;

 private:
  std::vector<SE3> world_;  // frames -1 .. N
  double period_s_;
};

/// The sensor's orientation on the vehicle: Rz(yaw) Ry(pitch) Rx(roll), radians (SensorConfig's
/// mount_yaw_deg, mount_pitch_deg, mount_roll_deg).
struct MountAngles {
  double yaw_rad = 0.0, pitch_rad = 0.0, roll_rad = 0.0;
  bool isLevelForward() const { return yaw_rad == 0.0 && pitch_rad == 0.0 && roll_rad == 0.0; }
  Mat3 rotation() const;
};

/// Places the planar drive on the ground, the sensor origin `sensor_height_m` above it. The
/// sensor is turned on its mount by `mount` (pitch positive: forward beams down), so each pose is
/// the vehicle's pose times the mount's rotation: the poses are the sensor's. With
/// `vibration_rad` > 0 each frame's pitch and roll get independent N(0, vibration_rad) offsets
/// (drawn from `rng` after the sway; none are drawn at 0, so the poses keep their bits).
EgoTrajectory placeOnGround(const DrivePlan& plan, const Ground& ground, double sensor_height_m, Rng& rng,
                            const MountAngles& mount = {}, double vibration_rad = 0.0);

}  // namespace pcl_pwclo::synth
