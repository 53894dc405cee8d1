// Latency statistics of per-frame times as every timing table of pcl_pwclo reports them: the
// median, nearest-rank p90 and p99, the maximum and the mean (the tail matters: single pairs of
// ICP-like methods can take 10x the median, fast_gicp #17, small_gicp #83).
#pragma once

#include <cstddef>
#include <vector>

namespace pcl_pwclo {

struct LatencySummary {
  double median_ms = 0, p90_ms = 0, p99_ms = 0, max_ms = 0, mean_ms = 0;
  std::size_t pairs = 0;  ///< how many times were summarised
};

/// Summarises `ms` (any order). The median of an even count is the mean of the middle two; p90
/// and p99 are nearest-rank (a value that occurred). Empty input: every field zero.
LatencySummary summarizeLatencies(std::vector<double> ms);

}  // namespace pcl_pwclo
