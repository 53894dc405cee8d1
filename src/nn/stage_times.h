// Wall-clock time per named stage of the network's forward pass (bench_pwclo_forward,
// bench_train_step): filled when a module's `profile` points at one.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace pcl_pwclo::nn {

/// Milliseconds per named stage, in first-seen order (CPU timing, no device synchronisation).
struct StageTimes {
  std::vector<std::pair<std::string, double>> ms;
  /// Adds t to the stage `name` (a new stage goes last).
  void add(const std::string& name, double t);
};

}  // namespace pcl_pwclo::nn
