// The adaptive correspondence threshold of the map mode (after KISS-ICP, Vizzo et al., RA-L 2023,
// Sec. III-C): how far the registration had to move each scan from its prediction, measured as
// the largest displacement that correction causes to a point within max_range_m, sets how wide
// the next scan's first pass pairs points: 3 sigma of the recent corrections.
#pragma once

#include <cstddef>
#include <deque>

#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo::geometric {

struct AdaptiveThresholdOptions {
  double min_m = 1.0;         ///< the threshold at least (the refinement's coarse pass; > 0)
  double max_m = 4.0;         ///< and at most (>= min_m)
  double max_range_m = 50.0;  ///< the range at which a correction's rotation is measured (> 0)
  /// Corrections that move no point by more than this are not counted (KISS-ICP: 0.1 m; >= 0): a
  /// scan registered where it was predicted says nothing about the spread.
  double min_motion_m = 0.1;
  std::size_t window = 20;  ///< the last this many counted corrections (>= 1)
};

class AdaptiveThreshold {
 public:
  /// Throws pcl_pwclo::Error naming the option when one is out of range.
  explicit AdaptiveThreshold(const AdaptiveThresholdOptions& o = {});

  /// The displacement a correction causes within max_range_m: 2 r sin(theta / 2) + |t|.
  double displacement(const pcl_pwclo::SE3& correction) const;
  /// Counts one scan's correction (prediction^-1 * registered pose).
  void update(const pcl_pwclo::SE3& correction);
  /// 3 sigma of the counted displacements (sigma their root mean square), within [min_m, max_m];
  /// min_m before any is counted.
  double threshold() const;
  void clear() { recent_.clear(); }
  const AdaptiveThresholdOptions& options() const { return options_; }

 private:
  AdaptiveThresholdOptions options_;
  std::deque<double> recent_;
};

}  // namespace pcl_pwclo::geometric
