// pwclo_odometry: scan-to-scan odometry over a sequence with PWCLO-Net or one of PCL's registrations.
#include <CLI/CLI.hpp>
#include <sys/resource.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <thread>

#include "pcl_pwclo/core/error.h"
#include "pcl_pwclo/core/file_io.h"
#include "pcl_pwclo/core/kitti.h"
#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/odometry/odometry_runner.h"
#include "pcl_pwclo/odometry/pcl_baselines.h"
#include "pcl_pwclo/odometry/pwclo_method.h"

namespace fs = std::filesystem;

namespace {
double peakRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "pwclo_odometry - scan-to-scan LiDAR odometry over a sequence.\n\n"
      "Registers every scan j against scan j-1 (T maps scan j into scan j-1; P_j = P_{j-1} T) with\n"
      "the chosen method, after pre-loading all scans so that disk reads are not timed. Writes, in\n"
      "--out DIR:\n"
      "  NN.txt            KITTI poses in the camera frame (Tr of the sequence's calib.txt), so that\n"
      "                    `pwclo_eval --result-dir DIR` reads it; for --scans, the sensor frame\n"
      "  NN.tum            the same trajectory in TUM format (sensor frame, times.txt or 0.1 s steps)\n"
      "  NN_timings.csv    per frame: preprocess_ms, register_ms, total_ms, converged\n"
      "  NN_summary.txt    method, parameters, time per pair (median, p90, p99, max), peak memory\n\n"
      "Methods: icp (point-to-point), icp_plane (point-to-plane, IterativeClosestPointWithNormals),\n"
      "gicp, ndt: PCL 1.13's, single-threaded, with shared parameters (voxel 0.25 m, maximum\n"
      "correspondence distance 1.0 m). pwclo: PWCLO-Net through PWCLORegistration with swap reuse\n"
      "(each scan encoded once), the shipped model unless --model is given.\n\n"
      "Examples:\n"
      "  pwclo_odometry --method gicp --dataset /data/kitti --sequence 07 --out results/gicp\n"
      "  pwclo_odometry --method icp --scans my_scans/ --out results/icp --guess constant-velocity\n"};
  std::string method_name, dataset, sequence = "00", scans_dir, out_dir, guess_name = "constant-velocity";
  std::size_t first = 0, frames = 0;
  bool quiet = false;
  pcl_pwclo::BaselineOptions base;
  pcl_pwclo::RegistrationOptions net;
  int net_iterations = 1;
  app.add_option("--method", method_name, "icp | icp_plane | gicp | ndt | pwclo")->required();
  auto* ds = app.add_option("--dataset", dataset, "KITTI-layout dataset root (holds sequences/NN and poses/NN.txt)");
  app.add_option("--sequence", sequence, "sequence folder name under ROOT/sequences")->capture_default_str();
  auto* sc = app.add_option("--scans", scans_dir, "a folder of .bin / .pcd / .ply scans, sorted by name (no ground truth)");
  ds->excludes(sc);
  app.add_option("--out", out_dir, "output folder")->required();
  app.add_option("--guess", guess_name, "initial guess of each pair: identity | constant-velocity")
      ->capture_default_str()->check(CLI::IsMember({"identity", "constant-velocity"}));
  app.add_option("--first", first, "first frame")->capture_default_str();
  app.add_option("--frames", frames, "number of frames (0: to the end; pwclo_eval needs the whole sequence)")->capture_default_str();
  app.add_option("--voxel", base.voxel_m, "PCL methods: voxel size in metres")->capture_default_str();
  app.add_option("--max-correspondence", base.max_correspondence_m, "ICP / ICP plane / GICP: maximum correspondence distance in metres")->capture_default_str();
  app.add_option("--max-iterations", base.max_iterations, "ICP / ICP plane / GICP: maximum iterations")->capture_default_str();
  app.add_option("--max-range", base.max_range_m, "PCL methods: drop points farther than this (0: keep all)")->capture_default_str();
  app.add_option("--ndt-resolution", base.ndt_resolution_m, "NDT: voxel resolution in metres")->capture_default_str();
  app.add_option("--model", net.model_path, "pwclo: model file (default: the shipped model)");
  app.add_option("--device", net.device, "pwclo: cpu | cuda | cuda:N")->capture_default_str();
  app.add_option("--threads", net.threads, "pwclo: libtorch threads (0: all cores)")->capture_default_str();
  app.add_option("--iterations", net_iterations, "pwclo: network runs per pair on the re-warped source")->capture_default_str();
  app.add_option("--seed", net.seed, "pwclo: point-sampling seed")->capture_default_str();
  app.add_flag("--quiet", quiet, "no progress lines");
  CLI11_PARSE(app, argc, argv);

  try {
    if (dataset.empty() == scans_dir.empty()) throw pwclo::Error("give either --dataset ROOT (with --sequence) or --scans FOLDER");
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
    auto method = method_name == "pwclo" ? pcl_pwclo::makePwcloMethod(net, net_iterations)
                                         : pcl_pwclo::makeBaseline(method_name, base);
    const auto guess = pcl_pwclo::parseGuessPolicy(guess_name);
    fs::create_directories(out_dir);

    const auto scans = pcl_pwclo::preloadScans(*seq, first, frames, !quiet);
    const auto result = pcl_pwclo::runOdometry(*method, scans, guess, !quiet);

    std::vector<pwclo::SE3> cam;
    for (const auto& P : result.poses) cam.push_back(pwclo::lidarToCamera(P, Tr));
    const std::string base_path = (fs::path(out_dir) / stem).string();
    pwclo::writePosesKitti(base_path + ".txt", cam);
    if (times.size() != scans.size() || first != 0) {
      times.clear();
      for (std::size_t i = 0; i < scans.size(); ++i) times.push_back(0.1 * double(first + i));
    }
    pwclo::writePosesTum(base_path + ".tum", result.poses, times);
    pcl_pwclo::writeTimingsCsv(base_path + "_timings.csv", result);
    const auto s = pcl_pwclo::summarizeTimings(result.timings);
    std::size_t not_converged = 0;
    for (bool c : result.converged) not_converged += c ? 0 : 1;
    char line[512];
    std::snprintf(line, sizeof line,
                  "method %s\nparameters %s\nthreads %d\nguess %s\nframes %zu\npairs %zu\n"
                  "ms_per_pair_median %.2f\nms_per_pair_p90 %.2f\nms_per_pair_p99 %.2f\nms_per_pair_max %.2f\n"
                  "ms_per_pair_mean %.2f\nnot_converged %zu\npeak_rss_mib %.1f\n",
                  method->name().c_str(), method->parameters().c_str(), method->threads(), guess_name.c_str(),
                  scans.size(), s.pairs, s.median_ms, s.p90_ms, s.p99_ms, s.max_ms, s.mean_ms, not_converged, peakRssMiB());
    pwclo::writeFileAtomic(base_path + "_summary.txt", [&](std::ostream& o) { o << line; });
    std::printf("%s: %zu frames, %.1f ms per pair (median; p99 %.1f, max %.1f), peak RSS %.0f MiB -> %s.txt\n",
                method->name().c_str(), scans.size(), s.median_ms, s.p99_ms, s.max_ms, peakRssMiB(), base_path.c_str());
  } catch (const pwclo::Error& e) {
    std::cerr << "pwclo_odometry: error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
