// The time per frame pair of a result folder, as pwclo_odometry writes it beside the poses
// (NN_timings.csv per frame, NN_summary.txt with threads, guess and peak memory), so that
// pwclo_eval prints accuracy and speed of every method in one table.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "pcl_pwclo/metrics/latency.h"

namespace pcl_pwclo {

/// One method's run over one sequence.
struct SequenceTiming {
  std::string sequence;
  std::vector<double> pair_ms;  ///< total_ms (preprocessing + registration) of frames 1.. in order
  LatencySummary summary;       ///< of pair_ms
  double peak_rss_mib = std::numeric_limits<double>::quiet_NaN();  ///< NaN: no NN_summary.txt
  int threads = 0;                                                 ///< 0: not recorded
  std::string guess;  ///< "identity", "constant-velocity"; empty: not recorded
};

/// One method over every evaluated sequence.
struct MethodTiming {
  std::vector<SequenceTiming> sequences;                           ///< in the evaluation's order
  LatencySummary pooled;                                           ///< over every pair of every sequence
  double peak_rss_mib = std::numeric_limits<double>::quiet_NaN();  ///< the largest of the runs'
  int threads = 0;    ///< the runs' thread count; -1 when they differ, 0 when not recorded
  std::string guess;  ///< the runs' guess policy; "mixed" when they differ
};

/// Reads DIR/NN_timings.csv (its total_ms column; frame 0 has no pair and is skipped) and, when
/// present, DIR/NN_summary.txt for each of `sequences`. No value when the folder holds no
/// timings for any of them; a warning and no value when only some have them. Throws pcl_pwclo::Error
/// naming the file and line for a malformed file.
std::optional<MethodTiming> readMethodTiming(const std::string& dir, const std::vector<std::string>& sequences);

}  // namespace pcl_pwclo
