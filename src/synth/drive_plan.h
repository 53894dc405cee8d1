// Where the ego vehicle drives, in the plane: the route (main road and side streets) and the
// vehicle's planar state at every frame. Either planned from a motion preset (curvature-continuous
// straights, clothoids and arcs; speed profile with lateral and longitudinal limits and stops;
// docs/spec/synthetic-lidar.md §3.5) or taken from a real trajectory (a KITTI ground-truth file).
#pragma once

#include <cstddef>
#include <vector>

#include "pcl_pwclo/util/geometry.h"
#include "pcl_pwclo/util/random.h"
#include "synth/preset.h"
#include "synth/route.h"

namespace pcl_pwclo::synth {

struct PlanarState {
  Vec2 xy = Vec2::Zero();
  double yaw = 0.0;      ///< radians
  double speed = 0.0;    ///< m/s
  double accel = 0.0;    ///< m/s^2, longitudinal
  double route_s = 0.0;  ///< arc length along the main road
};

struct DrivePlan {
  Route route;
  /// One state per frame from frame -1 to frame N (states[i + 1] is frame i): the extra frames
  /// let a rolling-shutter sweep interpolate beyond the first and last frame.
  std::vector<PlanarState> states;
  double period_s = 0.1;

  std::size_t frames() const { return states.size() - 2; }
  /// Ego arc length along the main road at a time (0 = frame 0), interpolated.
  double routeSAt(double time_s) const;
};

/// Scenery and traffic extend this far behind the first and beyond the last frame (metres).
constexpr double kRouteMargin_m = 150.0;

/// Plans `frames` frames of driving with the preset's speeds, turns and stops.
DrivePlan planPresetDrive(const Preset& preset, std::size_t frames, double period_s, Rng& rng);

/// Follows a given LiDAR-frame trajectory (frame 0 at the origin): its horizontal path and
/// heading are kept exactly; the road is laid along it with the ego in the preset's lane.
DrivePlan planDriveAlong(const std::vector<SE3>& lidar_poses, const Preset& preset, double period_s, Rng& rng);

}  // namespace pcl_pwclo::synth
