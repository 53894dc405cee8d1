// The robust kernel of the geometric registration: Geman-McClure weights in iteratively
// reweighted least squares (Black and Rangarajan, IJCV 1996: rho(d) = c^2 d^2 / (2 (c^2 + d^2)),
// whose IRLS weight rho'(d) / d is (c^2 / (c^2 + d^2))^2), with a scale c that adapts to the
// residuals: 3 robust standard deviations (1.4826 x the median residual, the median absolute
// deviation of a zero-mean Gaussian) of the previous iteration, never below a floor.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

namespace pcl_pwclo::geometric {

enum class RobustKernel {
  kNone,          ///< plain least squares
  kGemanMcClure,  ///< Geman-McClure, adaptive or fixed scale
};

/// "none", "geman-mcclure".
std::string robustKernelName(RobustKernel k);
/// The inverse of robustKernelName; throws pcl_pwclo::Error naming the value and the choices.
RobustKernel parseRobustKernel(const std::string& name);

/// The IRLS weight of a residual of length d under kernel k at scale c (> 0).
inline double robustWeight(RobustKernel k, double d, double c) {
  if (k == RobustKernel::kNone) return 1.0;
  const double c2 = c * c, s = c2 / (c2 + d * d);
  return s * s;
}

/// The adaptive scale from the residual lengths of an iteration (reordered in place): 3 x 1.4826 x
/// their median, at least `floor`; `floor` when there are none.
double adaptiveScale(std::vector<double>& residuals, double floor);

}  // namespace pcl_pwclo::geometric
