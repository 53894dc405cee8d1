// Deskewing (geometric/deskew.h): the constant-velocity motion interpolated over the sweep.
#include "pcl_pwclo/geometric/deskew.h"

#include <cmath>

namespace pcl_pwclo::geometric {

double sweepFraction(float x, float y) {
  constexpr double kTwoPi = 6.283185307179586476925;
  return -std::atan2(double(y), double(x)) / kTwoPi;
}

SweepDeskew::SweepDeskew(const SE3& motion)
    : turn_(Mat3(motion.topLeftCorner<3, 3>())), shift_(motion.topRightCorner<3, 1>()) {}

Eigen::Vector3f SweepDeskew::operator()(const Eigen::Vector3f& p) const {
  const double tau = sweepFraction(p.x(), p.y());
  const Mat3 R = Eigen::AngleAxisd(tau * turn_.angle(), turn_.axis()).toRotationMatrix();
  return (R * p.cast<double>() + tau * shift_).cast<float>();
}

}  // namespace pcl_pwclo::geometric
