// pwclo_odometry: scan-to-scan odometry over a sequence with PWCLO-Net or one of PCL's registrations.
#include <sys/resource.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/odometry/local_map_method.h"
#include "pcl_pwclo/odometry/odometry_runner.h"
#include "pcl_pwclo/odometry/pcl_baselines.h"
#include "pcl_pwclo/odometry/pwclo_method.h"
#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/file_io.h"
#include "pwclo_odometry_cli.h"
#include "tools/tool_main.h"
#include "util/memory.h"

namespace fs = std::filesystem;

namespace {

using pcl_pwclo::tools::OdometryArgs;

/// The scans to register, their calibration (identity for a folder of scans), times and the
/// result files' stem.
struct OpenedSequence {
  std::unique_ptr<pcl_pwclo::ScanSequence> scans;
  pcl_pwclo::SE3 Tr = pcl_pwclo::SE3::Identity();
  std::vector<double> times;
  std::string stem;
};

OpenedSequence openSequence(const OdometryArgs& a) {
  if (a.dataset.empty() == a.scans_dir.empty())
    throw pcl_pwclo::Error("give either --dataset ROOT (with --sequence) or --scans FOLDER");
  OpenedSequence opened;
  opened.stem = a.sequence;
  if (!a.dataset.empty()) {
    auto kitti = std::make_unique<pcl_pwclo::KittiSequence>(a.dataset, a.sequence);
    opened.Tr = kitti->calibration().Tr;
    opened.times = kitti->times();
    opened.scans = std::move(kitti);
  } else {
    opened.scans = pcl_pwclo::makeScanFolder(a.scans_dir);
    opened.stem = fs::path(a.scans_dir).filename().string();
    if (opened.stem.empty()) opened.stem = fs::path(a.scans_dir).parent_path().filename().string();
  }
  return opened;
}

/// The refinement, the ground cut and the combinations the options allow, checked before any data
/// is read; returns the guess policy's name.
std::string settleOptions(OdometryArgs& a) {
  if (!a.refine_name.empty()) a.refine.method = pcl_pwclo::parseRefinement(a.refine_name);
  if (a.sensor_height_m > 0.0) {
    a.net.preprocess.remove_ground = true;
    a.net.preprocess.ground_z_m = pcl_pwclo::groundCutForSensorHeight(a.sensor_height_m);
  }
  if (!a.refine_name.empty() && a.refine.method != pcl_pwclo::Refinement::kNone && a.method_name != "pwclo") {
    throw pcl_pwclo::Error("--refine " + a.refine_name + " refines PWCLO-Net's estimate: use it with --method pwclo");
  }
  if (a.map && a.method_name != "pwclo")
    throw pcl_pwclo::Error("--map registers PWCLO-Net's scans: use it with --method pwclo");
  return a.guess_name.empty() ? pcl_pwclo::tools::defaultGuess(a.method_name, a.refine.method) : a.guess_name;
}

/// The method the options name: PWCLO-Net scan to scan or against a local map, or a PCL baseline
/// with its parameter set.
std::unique_ptr<pcl_pwclo::OdometryMethod> makeMethod(OdometryArgs& a, const pcl_pwclo::BaselineOptions& base) {
  if (a.net.threads == 0) a.net.threads = static_cast<int>(std::thread::hardware_concurrency());
  a.net.preprocess.num_points = 0;  // the model's N
  if (a.map) return pcl_pwclo::makeLocalMapMethod(a.net, a.refine, a.map_settings);
  if (a.method_name == "pwclo") return pcl_pwclo::makePwcloMethod(a.net, a.net_iterations, a.refine);
  return pcl_pwclo::makeBaseline(a.method_name, base);
}

/// STEM.txt (camera frame, KITTI), STEM.tum (LiDAR frame with the scans' times), STEM_timings.csv and
/// STEM_summary.txt; prints the run's line.
void writeResults(const OdometryArgs& a, const OpenedSequence& opened, const std::vector<pcl_pwclo::Scan>& scans,
                  const pcl_pwclo::OdometryResult& result, const pcl_pwclo::OdometryMethod& method,
                  const std::string& guess_name) {
  std::vector<pcl_pwclo::SE3> cam;
  for (const auto& P : result.poses) cam.push_back(pcl_pwclo::lidarToCamera(P, opened.Tr));
  const std::string base_path = (fs::path(a.out_dir) / opened.stem).string();
  pcl_pwclo::writePosesKitti(base_path + ".txt", cam);
  std::vector<double> scan_times = opened.times;  // the times of the scans used: times.txt if they are all of it
  if (opened.times.size() != scans.size() || a.first != 0 || a.stride != 1) {
    scan_times.clear();
    for (std::size_t i = 0; i < scans.size(); ++i) scan_times.push_back(0.1 * double(a.first + i * a.stride));
  }
  pcl_pwclo::writePosesTum(base_path + ".tum", result.poses, scan_times);
  pcl_pwclo::writeTimingsCsv(base_path + "_timings.csv", result);
  const auto s = pcl_pwclo::summarizeTimings(result.timings);
  std::size_t not_converged = 0;
  for (bool c : result.converged) not_converged += c ? 0 : 1;
  char figures[512];  // fixed-width figures only; the free text (parameters) goes in separately
  std::snprintf(figures, sizeof figures,
                "ms_per_pair_median %.2f\nms_per_pair_p90 %.2f\nms_per_pair_p99 %.2f\nms_per_pair_max %.2f\n"
                "ms_per_pair_mean %.2f\nnot_converged %zu\npeak_rss_mib %.1f\n",
                s.median_ms, s.p90_ms, s.p99_ms, s.max_ms, s.mean_ms, not_converged, pcl_pwclo::peakRssMiB());
  pcl_pwclo::writeFileAtomic(base_path + "_summary.txt", [&](std::ostream& o) {
    o << "method " << method.name() << "\nparameters " << method.parameters() << "\nthreads " << method.threads()
      << "\nguess " << guess_name << "\nframes " << scans.size() << "\nstride " << a.stride << "\npairs " << s.pairs
      << "\n"
      << figures << method.runSummary();
  });
  if (const std::string warning = method.runWarning(); !warning.empty())
    std::fprintf(stderr, "pwclo_odometry: warning: %s\n", warning.c_str());
  std::printf("%s: %zu frames, %.1f ms per pair (median; p99 %.1f, max %.1f), peak RSS %.0f MiB -> %s.txt\n",
              method.name().c_str(), scans.size(), s.median_ms, s.p99_ms, s.max_ms, pcl_pwclo::peakRssMiB(),
              base_path.c_str());
}

int runOdometryTool(OdometryArgs& a) {
  const std::string guess_name = settleOptions(a);
  // The PCL methods' parameter set, checked before any data is read (pwclo ignores it).
  const pcl_pwclo::BaselineOptions base =
      a.method_name == "pwclo" ? pcl_pwclo::BaselineOptions{} : pcl_pwclo::tools::baselineOptionsFor(a, a.method_name);
  const OpenedSequence opened = openSequence(a);
  auto method = makeMethod(a, base);
  const auto guess = pcl_pwclo::parseGuessPolicy(guess_name);
  fs::create_directories(a.out_dir);

  const auto scans = pcl_pwclo::preloadScans(*opened.scans, a.first, a.frames, !a.quiet, a.stride);
  const auto result = pcl_pwclo::runOdometry(*method, scans, guess, !a.quiet);
  writeResults(a, opened, scans, result, *method, guess_name);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app;
  OdometryArgs args;
  pcl_pwclo::tools::setupOdometryCli(app, args);
  CLI11_PARSE(app, argc, argv);
  return pcl_pwclo::tools::runTool("pwclo_odometry", [&]() -> int { return runOdometryTool(args); });
}
