// Deskewing a spinning LiDAR's sweep: each point moved from where the sensor was when it fired
// to the sensor's pose at the frame time, under constant velocity.
#pragma once

#include "pcl_pwclo/dataset/scan.h"
#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo::geometric {

/// The fraction of a revolution between a point's firing and the frame time, from its azimuth in
/// the sensor frame: a Velodyne-style sweep starts behind the sensor and turns clockwise seen from
/// above, the frame time is mid-sweep (forward), so tau = -atan2(y, x) / (2 pi), in [-0.5, 0.5]
/// (left of the sensor fired before the frame time, right after).
double sweepFraction(float x, float y);

/// Moves a point of a sweep (in the sensor frame at its firing time) into the sensor frame at the
/// frame time: p -> V^tau p, with tau its sweepFraction, V the motion of one revolution (`motion`:
/// maps the scan into the previous scan's frame, PCL's direction, as constant velocity predicts
/// the next one) and V^tau its rotation angle and translation scaled by tau (exact for a constant
/// yaw rate along a straight line, within 1e-4 of the screw motion for a few degrees a revolution).
class SweepDeskew {
 public:
  explicit SweepDeskew(const SE3& motion);
  Eigen::Vector3f operator()(const Eigen::Vector3f& p) const;

 private:
  Eigen::AngleAxisd turn_;
  Vec3 shift_;
};

}  // namespace pcl_pwclo::geometric
