// A progress line for long work: "label  123/1000  12.3%  45.6 items/s  ETA 0:00:19" on stderr,
// redrawn in place on a terminal and printed every few seconds otherwise (logs stay readable).
#pragma once

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace pcl_pwclo {

class Progress {
 public:
  /// `unit` names what is counted ("frames", "samples"). total = 0: unknown total, no ETA.
  Progress(std::string label, std::size_t total, std::string unit = "items", bool enabled = true);
  ~Progress();
  /// Adds `n` finished items (thread-safe) and redraws when due.
  void advance(std::size_t n = 1);
  /// Prints the final line with the total time.
  void finish();
  double elapsedSeconds() const;

 private:
  void draw(bool final_line);

  std::string label_, unit_;
  std::size_t total_, done_ = 0;
  bool enabled_, tty_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mutex_;
};

/// "h:mm:ss".
std::string formatDuration(double seconds);

}  // namespace pcl_pwclo
