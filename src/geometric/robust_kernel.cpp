#include "pcl_pwclo/geometric/robust_kernel.h"

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::geometric {

std::string robustKernelName(RobustKernel k) {
  return k == RobustKernel::kGemanMcClure ? "geman-mcclure" : "none";
}

RobustKernel parseRobustKernel(const std::string& name) {
  for (RobustKernel k : {RobustKernel::kNone, RobustKernel::kGemanMcClure}) {
    if (name == robustKernelName(k)) return k;
  }
  throw pcl_pwclo::Error("unknown robust kernel '" + name + "'; choose none or geman-mcclure");
}

double adaptiveScale(std::vector<double>& residuals, double floor) {
  if (residuals.empty()) return floor;
  auto mid = residuals.begin() + std::ptrdiff_t(residuals.size() / 2);
  std::nth_element(residuals.begin(), mid, residuals.end());
  return std::max(floor, 3.0 * 1.4826 * *mid);
}

}  // namespace pcl_pwclo::geometric
