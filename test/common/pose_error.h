// The error of an estimated transform against the truth, and the tests' "[ measured ]" line.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo::test_util {

struct PoseError {
  double t_m, r_deg;  ///< translation (m) and rotation angle (deg) of truth^-1 * estimate
};

inline PoseError poseError(const pcl_pwclo::SE3& estimate, const pcl_pwclo::SE3& truth) {
  const pcl_pwclo::SE3 e = pcl_pwclo::inverse(truth) * estimate;
  return {e.topRightCorner<3, 1>().norm(), pcl_pwclo::rotationAngle(e) * 180.0 / M_PI};
}

/// Prints the error as the tests' measured figures ("[ measured ] what  t m  r deg").
inline void report(const std::string& what, const PoseError& e) {
  std::printf("[ measured ] %-52s %.5f m  %.5f deg\n", what.c_str(), e.t_m, e.r_deg);
}

}  // namespace pcl_pwclo::test_util
