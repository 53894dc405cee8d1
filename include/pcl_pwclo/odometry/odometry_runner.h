// Runs a scan-to-scan odometry method over a sequence: scans pre-loaded before timing, the
// initial guess policy (identity or constant velocity), per-frame timings, KITTI/TUM output.
#pragma once

#include <string>
#include <vector>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/metrics/latency.h"
#include "pcl_pwclo/odometry/odometry_method.h"

namespace pcl_pwclo {

enum class GuessPolicy {
  Identity,          ///< every pair starts at the identity
  ConstantVelocity,  ///< pair j starts at the previous pair's result T_{j-1}
};
/// "identity" or "constant-velocity"; throws pcl_pwclo::Error otherwise.
GuessPolicy parseGuessPolicy(const std::string& name);
std::string guessPolicyName(GuessPolicy policy);

struct OdometryResult {
  std::vector<pcl_pwclo::SE3> poses;      ///< P_j in scan 0's sensor frame (P_0 = identity)
  std::vector<pcl_pwclo::SE3> relatives;  ///< T_j mapping scan j into scan j-1 (T_0 = identity)
  std::vector<FrameTiming> timings;       ///< per frame (frame 0: preprocessing only)
  std::vector<bool> converged;            ///< the method's own verdict per frame
};

/// Reads scans first, first + stride, first + 2 stride, ... below first + count of a sequence into
/// memory (count 0: to the end; stride > 1 is a lower frame rate), with a progress line, so that
/// the timing of the method excludes disk reads. Throws pcl_pwclo::Error for stride 0.
std::vector<pcl_pwclo::Scan> preloadScans(const pcl_pwclo::ScanSequence& sequence, std::size_t first = 0,
                                          std::size_t count = 0, bool progress = true, std::size_t stride = 1);

/// Runs `method` over `scans` in order.
OdometryResult runOdometry(OdometryMethod& method, const std::vector<pcl_pwclo::Scan>& scans, GuessPolicy guess,
                           bool progress = true);

/// Writes per-frame timings as CSV: frame,preprocess_ms,register_ms,total_ms,converged.
void writeTimingsCsv(const std::string& path, const OdometryResult& result);

/// Median, p90, p99 and max of the per-pair total times (frames >= 1), in ms.
using TimingSummary = pcl_pwclo::LatencySummary;
TimingSummary summarizeTimings(const std::vector<FrameTiming>& timings);

}  // namespace pcl_pwclo
