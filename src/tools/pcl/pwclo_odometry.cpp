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
#include "pcl_pwclo/util/memory.h"
#include "pwclo_odometry_cli.h"
#include "tools/tool_main.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  CLI::App app;
  pwclo_tools::OdometryArgs args;
  pwclo_tools::setupOdometryCli(app, args);
  CLI11_PARSE(app, argc, argv);
  const auto& [method_name, dataset, sequence, scans_dir, out_dir, guess_given, first, frames, stride, quiet,
               baseline_params, base_overrides, net_, net_iterations, refine_name, refine_, sensor_height_m, map,
               map_options, map_insert_weight] = args;
  auto net = net_;
  auto refine = refine_;

  return pwclo_tools::runTool("pwclo_odometry", [&]() -> int {
    if (!refine_name.empty()) refine.method = pcl_pwclo::parseRefinement(refine_name);
    const std::string guess_name =
        guess_given.empty() ? pwclo_tools::defaultGuess(method_name, refine.method) : guess_given;
    if (sensor_height_m > 0.0) {
      net.preprocess.remove_ground = true;
      net.preprocess.ground_z_m = pcl_pwclo::groundCutForSensorHeight(sensor_height_m);
    }
    if (!refine_name.empty() && refine.method != pcl_pwclo::Refinement::kNone && method_name != "pwclo") {
      throw pwclo::Error("--refine " + refine_name + " refines PWCLO-Net's estimate: use it with --method pwclo");
    }
    // The PCL methods' parameter set, checked before any data is read (pwclo ignores it).
    const pcl_pwclo::BaselineOptions base =
        method_name == "pwclo" ? pcl_pwclo::BaselineOptions{} : pwclo_tools::baselineOptionsFor(args, method_name);
    if (dataset.empty() == scans_dir.empty())
      throw pwclo::Error("give either --dataset ROOT (with --sequence) or --scans FOLDER");
    std::unique_ptr<pwclo::ScanSequence> seq;
    pwclo::SE3 Tr = pwclo::SE3::Identity();
    std::vector<double> times;
    std::string stem = sequence;
    if (!dataset.empty()) {
      auto kitti = std::make_unique<pwclo::KittiSequence>(dataset, sequence);
      Tr = kitti->calibration().Tr;
      times = kitti->times();
      seq = std::move(kitti);
    } else {
      seq = pcl_pwclo::makeScanFolder(scans_dir);
      stem = fs::path(scans_dir).filename().string();
      if (stem.empty()) stem = fs::path(scans_dir).parent_path().filename().string();
    }
    if (net.threads == 0) net.threads = static_cast<int>(std::thread::hardware_concurrency());
    net.preprocess.num_points = 0;  // the model's N
    if (map && method_name != "pwclo")
      throw pwclo::Error("--map registers PWCLO-Net's scans: use it with --method pwclo");
    auto method = map                      ? pcl_pwclo::makeLocalMapMethod(net, refine, map_options, map_insert_weight)
                  : method_name == "pwclo" ? pcl_pwclo::makePwcloMethod(net, net_iterations, refine)
                                           : pcl_pwclo::makeBaseline(method_name, base);
    const auto guess = pcl_pwclo::parseGuessPolicy(guess_name);
    fs::create_directories(out_dir);

    const auto scans = pcl_pwclo::preloadScans(*seq, first, frames, !quiet, stride);
    const auto result = pcl_pwclo::runOdometry(*method, scans, guess, !quiet);

    std::vector<pwclo::SE3> cam;
    for (const auto& P : result.poses) cam.push_back(pwclo::lidarToCamera(P, Tr));
    const std::string base_path = (fs::path(out_dir) / stem).string();
    pwclo::writePosesKitti(base_path + ".txt", cam);
    std::vector<double> scan_times = times;  // the times of the scans used: times.txt if they are all of it
    if (times.size() != scans.size() || first != 0 || stride != 1) {
      scan_times.clear();
      for (std::size_t i = 0; i < scans.size(); ++i) scan_times.push_back(0.1 * double(first + i * stride));
    }
    pwclo::writePosesTum(base_path + ".tum", result.poses, scan_times);
    pcl_pwclo::writeTimingsCsv(base_path + "_timings.csv", result);
    const auto s = pcl_pwclo::summarizeTimings(result.timings);
    std::size_t not_converged = 0;
    for (bool c : result.converged) not_converged += c ? 0 : 1;
    char figures[512];  // fixed-width figures only; the free text (parameters) goes in separately
    std::snprintf(figures, sizeof figures,
                  "ms_per_pair_median %.2f\nms_per_pair_p90 %.2f\nms_per_pair_p99 %.2f\nms_per_pair_max %.2f\n"
                  "ms_per_pair_mean %.2f\nnot_converged %zu\npeak_rss_mib %.1f\n",
                  s.median_ms, s.p90_ms, s.p99_ms, s.max_ms, s.mean_ms, not_converged, pwclo::peakRssMiB());
    pwclo::writeFileAtomic(base_path + "_summary.txt", [&](std::ostream& o) {
      o << "method " << method->name() << "\nparameters " << method->parameters() << "\nthreads " << method->threads()
        << "\nguess " << guess_name << "\nframes " << scans.size() << "\nstride " << stride << "\npairs " << s.pairs
        << "\n"
        << figures << method->runSummary();
    });
    if (const std::string warning = method->runWarning(); !warning.empty())
      std::fprintf(stderr, "pwclo_odometry: warning: %s\n", warning.c_str());
    std::printf("%s: %zu frames, %.1f ms per pair (median; p99 %.1f, max %.1f), peak RSS %.0f MiB -> %s.txt\n",
                method->name().c_str(), scans.size(), s.median_ms, s.p99_ms, s.max_ms, pwclo::peakRssMiB(),
                base_path.c_str());
    return 0;
  });
}
