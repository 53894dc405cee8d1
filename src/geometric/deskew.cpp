// Deskewing (geometric/deskew.h): the constant-velocity motion interpolated over the sweep.
#include "pcl_pwclo/geometric/deskew.h"

#include <cmath>

namespace pcl_pwclo::geometric {

double sweepFraction(float x, float y) {
  constexpr double kTwoPi = 6.283185307179586476925;
  return -std::atan2(double(y), double(x)) / kTwoPi;
}

void deskewSweep(Points& points, const SE3& motion) {
  const Eigen::AngleAxisd turn(Mat3(motion.topLeftCorner<3, 3>()));
  const Vec3 shift = motion.topRightCorner<3, 1>();
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const double tau = sweepFraction(points(i, 0), points(i, 1));
    const Mat3 R = Eigen::AngleAxisd(tau * turn.angle(), turn.axis()).toRotationMatrix();
    const Vec3 p = R * points.row(i).transpose().cast<double>() + tau * shift;
    points.row(i) = p.cast<float>().transpose();
  }
}

}  // namespace pcl_pwclo::geometric
