// A scan-to-scan odometry method: each new scan j is registered against scan j-1.
//
// Direction as in PCL (docs/design.md, "Frames and conventions"): the result T maps scan j (the
// source) into scan j-1's frame (the target), so the trajectory is P_j = P_{j-1} * T.
#pragma once

#include <memory>
#include <string>

#include "pcl_pwclo/dataset/scan.h"
#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo {

/// Wall-clock split of one frame, in milliseconds.
struct FrameTiming {
  double preprocess_ms = 0.0;  ///< downsampling, normals, network sampling: the per-scan work
  double register_ms = 0.0;    ///< the registration itself (align)
  double total_ms() const { return preprocess_ms + register_ms; }
};

class OdometryMethod {
 public:
  virtual ~OdometryMethod() = default;
  /// The method's name in tables ("icp", "gicp", "pwclo", ...).
  virtual std::string name() const = 0;
  /// A one-line description of the parameters, for reports.
  virtual std::string parameters() const = 0;
  /// Threads the method uses (PCL 1.13's ICP, GICP and NDT: 1).
  virtual int threads() const { return 1; }
  /// What happened over the run, for the summary file: "key value" lines ending in '\n' (PWCLO-Net
  /// with the ground alignment: the pairs it aligned); empty by default.
  virtual std::string runSummary() const { return {}; }
  /// A warning about the run for the user (PWCLO-Net: pairs the ground alignment could not
  /// align); empty when there is none.
  virtual std::string runWarning() const { return {}; }
  /// Forgets the previous scan (the next call to next() starts a new sequence).
  virtual void reset() = 0;
  /// Takes scan j. Returns T mapping scan j into scan j-1 (identity for the first scan), starting
  /// from `guess` (the predicted T). `converged` reports the method's own verdict.
  virtual pcl_pwclo::SE3 next(const pcl_pwclo::Scan& scan, const pcl_pwclo::SE3& guess, FrameTiming& timing,
                              bool& converged) = 0;
};

}  // namespace pcl_pwclo
