#include "pcl_pwclo/util/progress.h"

#include <unistd.h>

#include <cstdio>

namespace pcl_pwclo {

std::string formatDuration(double seconds) {
  if (!(seconds >= 0.0)) seconds = 0.0;
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

Progress::Progress(std::string label, std::size_t total, std::string unit, bool enabled)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      enabled_(enabled),
      tty_(::isatty(2) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() {
  finish();
}

double Progress::elapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::advance(std::size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += n;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  if (since >= (tty_ ? 0.2 : 5.0)) {
    last_draw_ = now;
    draw(false);
  }
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  draw(true);
}

void Progress::draw(bool final_line) {
  if (!enabled_) return;
  const double elapsed = elapsedSeconds();
  const double rate = elapsed > 0.0 ? static_cast<double>(done_) / elapsed : 0.0;
  char buf[256];
  if (total_ > 0) {
    const double pct = 100.0 * static_cast<double>(done_) / static_cast<double>(total_);
    const double eta = rate > 0.0 ? static_cast<double>(total_ - std::min(done_, total_)) / rate : 0.0;
    std::snprintf(buf, sizeof buf, "%s  %zu/%zu %s  %5.1f%%  %.2f %s/s  %s %s", label_.c_str(), done_, total_,
                  unit_.c_str(), pct, rate, unit_.c_str(), final_line ? "took" : "ETA",
                  formatDuration(final_line ? elapsed : eta).c_str());
  } else {
    std::snprintf(buf, sizeof buf, "%s  %zu %s  %.2f %s/s  %s", label_.c_str(), done_, unit_.c_str(), rate,
                  unit_.c_str(), formatDuration(elapsed).c_str());
  }
  if (tty_) {
    std::fprintf(stderr, "\r\033[K%s%s", buf, final_line ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", buf);
  }
  std::fflush(stderr);
}

}  // namespace pcl_pwclo
