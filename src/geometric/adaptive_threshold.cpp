#include "pcl_pwclo/geometric/adaptive_threshold.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::geometric {

AdaptiveThreshold::AdaptiveThreshold(const AdaptiveThresholdOptions& o) : options_(o) {
  auto fail = [](const std::string& what) { throw pcl_pwclo::Error("adaptive threshold: " + what); };
  if (!(o.min_m > 0) || !std::isfinite(o.min_m)) fail("the minimum must be > 0 m, got " + std::to_string(o.min_m));
  if (!(o.max_m >= o.min_m) || !std::isfinite(o.max_m))
    fail("the maximum must be >= the minimum (" + std::to_string(o.min_m) + " m), got " + std::to_string(o.max_m));
  if (!(o.max_range_m > 0) || !std::isfinite(o.max_range_m))
    fail("the range must be > 0 m, got " + std::to_string(o.max_range_m));
  if (!(o.min_motion_m >= 0) || !std::isfinite(o.min_motion_m))
    fail("the minimum motion must be >= 0 m, got " + std::to_string(o.min_motion_m));
  if (o.window < 1) fail("the window must hold at least 1 correction");
}

double AdaptiveThreshold::displacement(const pcl_pwclo::SE3& correction) const {
  const double theta = pcl_pwclo::rotationAngle(correction);
  return 2.0 * options_.max_range_m * std::sin(0.5 * theta) + correction.topRightCorner<3, 1>().norm();
}

void AdaptiveThreshold::update(const pcl_pwclo::SE3& correction) {
  const double d = displacement(correction);
  if (!std::isfinite(d) || d <= options_.min_motion_m) return;
  recent_.push_back(d);
  if (recent_.size() > options_.window) recent_.pop_front();
}

double AdaptiveThreshold::threshold() const {
  if (recent_.empty()) return options_.min_m;
  double sum2 = 0.0;
  for (double d : recent_) sum2 += d * d;
  const double sigma = std::sqrt(sum2 / double(recent_.size()));
  return std::clamp(3.0 * sigma, options_.min_m, options_.max_m);
}

}  // namespace pcl_pwclo::geometric
