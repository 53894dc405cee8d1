#include "pcl_pwclo/odometry/odometry_runner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/file_io.h"
#include "pcl_pwclo/util/logging.h"
#include "pcl_pwclo/util/progress.h"

namespace pcl_pwclo {

GuessPolicy parseGuessPolicy(const std::string& name) {
  if (name == "identity") return GuessPolicy::Identity;
  if (name == "constant-velocity") return GuessPolicy::ConstantVelocity;
  throw pcl_pwclo::Error("unknown initial guess '" + name + "'; choose identity or constant-velocity");
}

std::string guessPolicyName(GuessPolicy policy) {
  return policy == GuessPolicy::Identity ? "identity" : "constant-velocity";
}

std::vector<pcl_pwclo::Scan> preloadScans(const pcl_pwclo::ScanSequence& sequence, std::size_t first, std::size_t count,
                                          bool progress, std::size_t stride) {
  if (stride == 0) throw pcl_pwclo::Error("stride 0: give 1 (every scan) or more (every stride-th scan)");
  if (first >= sequence.size()) {
    throw pcl_pwclo::Error("first frame " + std::to_string(first) + " is beyond the sequence's " +
                           std::to_string(sequence.size()) + " scans");
  }
  const std::size_t end = count == 0 ? sequence.size() : std::min(sequence.size(), first + count);
  std::vector<pcl_pwclo::Scan> scans;
  const std::size_t n = (end - first + stride - 1) / stride;
  scans.reserve(n);
  pcl_pwclo::Progress bar("loading scans", n, "scans", progress);
  for (std::size_t i = first; i < end; i += stride) {
    scans.push_back(sequence.scan(i));
    bar.advance();
  }
  bar.finish();
  return scans;
}

OdometryResult runOdometry(OdometryMethod& method, const std::vector<pcl_pwclo::Scan>& scans, GuessPolicy guess,
                           bool progress) {
  OdometryResult r;
  method.reset();
  pcl_pwclo::Progress bar(method.name(), scans.size(), "frames", progress);
  pcl_pwclo::SE3 last = pcl_pwclo::SE3::Identity();
  for (std::size_t j = 0; j < scans.size(); ++j) {
    const pcl_pwclo::SE3 g = guess == GuessPolicy::ConstantVelocity ? last : pcl_pwclo::SE3::Identity();
    FrameTiming timing;
    bool converged = false;
    pcl_pwclo::SE3 T = method.next(scans[j], g, timing, converged);
    if (!T.allFinite()) {
      pcl_pwclo::warn(method.name() + ": frame " + std::to_string(j) +
                      " gave a non-finite transform; using the initial guess instead");
      T = g;
      converged = false;
    }
    T = pcl_pwclo::orthonormalize(T);
    r.relatives.push_back(T);
    r.poses.push_back(j == 0 ? pcl_pwclo::SE3::Identity() : pcl_pwclo::SE3(r.poses.back() * T));
    r.timings.push_back(timing);
    r.converged.push_back(converged);
    if (j > 0) last = T;
    bar.advance();
  }
  bar.finish();
  return r;
}

void writeTimingsCsv(const std::string& path, const OdometryResult& result) {
  pcl_pwclo::writeFileAtomic(path, [&](std::ostream& out) {
    out << "frame,preprocess_ms,register_ms,total_ms,converged\n";
    char buf[160];
    for (std::size_t j = 0; j < result.timings.size(); ++j) {
      const auto& t = result.timings[j];
      std::snprintf(buf, sizeof buf, "%zu,%.3f,%.3f,%.3f,%d\n", j, t.preprocess_ms, t.register_ms, t.total_ms(),
                    result.converged[j] ? 1 : 0);
      out << buf;
    }
  });
}

TimingSummary summarizeTimings(const std::vector<FrameTiming>& timings) {
  std::vector<double> v;
  for (std::size_t j = 1; j < timings.size(); ++j) v.push_back(timings[j].total_ms());
  return pcl_pwclo::summarizeLatencies(std::move(v));
}

}  // namespace pcl_pwclo
