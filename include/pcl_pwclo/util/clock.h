// The one clock every timing of pcl_pwclo reads (stage times of the network, per-pair times of
// the odometry tools, the benchmarks): a monotonic clock in milliseconds.
#pragma once

namespace pcl_pwclo {

/// Milliseconds on std::chrono::steady_clock (monotonic; only differences are meaningful).
double nowMs();

}  // namespace pcl_pwclo
