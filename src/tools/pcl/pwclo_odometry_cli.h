// The command line of pwclo_odometry (its options, checks and defaults), apart from main() so
// that the fuzz target fuzz/fuzz_cli_odometry.cpp parses an argv exactly as the tool does.
#pragma once

#include <CLI/CLI.hpp>

#include <cstddef>
#include <string>

#include "pcl_pwclo/odometry/pcl_baselines.h"
#include "pcl_pwclo/refinement.h"
#include "pcl_pwclo/registration_core.h"

namespace pwclo_tools {

/// What the command line sets.
struct OdometryArgs {
  std::string method_name, dataset, sequence = "00", scans_dir, out_dir, guess_name = "constant-velocity";
  std::size_t first = 0, frames = 0;
  bool quiet = false;
  pcl_pwclo::BaselineOptions base;
  pcl_pwclo::RegistrationOptions net;
  int net_iterations = 1;
  std::string refine_name = "none";  ///< pwclo: the refinement after the network (parseRefinement)
  pcl_pwclo::RefinementOptions refine;
  double sensor_height_m = 0.0;  ///< pwclo: > 0 sets the ground removal for this mount height
};

/// Describes the tool in `app` and binds every option to a field of `a`.
inline void setupOdometryCli(CLI::App& app, OdometryArgs& a) {
  app.description(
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
      "(each scan encoded once), the shipped model unless --model is given; --refine point-to-plane\n"
      "or gicp adds a few iterations of PCL's point-to-plane ICP or GICP after the network, from its\n"
      "estimate, on voxel-downsampled clouds, each source point weighted by the network's embedding\n"
      "mask (moving points pull less).\n\n"
      "Examples:\n"
      "  pwclo_odometry --method gicp --dataset /data/kitti --sequence 07 --out results/gicp\n"
      "  pwclo_odometry --method icp --scans my_scans/ --out results/icp --guess constant-velocity\n"
      "  pwclo_odometry --method pwclo --refine point-to-plane --dataset /data/kitti --sequence 07 --out results/pwclo_p2pl\n");
  app.add_option("--method", a.method_name, "icp | icp_plane | gicp | ndt | pwclo")->required();
  auto* ds = app.add_option("--dataset", a.dataset, "KITTI-layout dataset root (holds sequences/NN and poses/NN.txt)");
  app.add_option("--sequence", a.sequence, "sequence folder name under ROOT/sequences")->capture_default_str();
  auto* sc = app.add_option("--scans", a.scans_dir, "a folder of .bin / .pcd / .ply scans, sorted by name (no ground truth)");
  ds->excludes(sc);
  app.add_option("--out", a.out_dir, "output folder")->required();
  app.add_option("--guess", a.guess_name, "initial guess of each pair: identity | constant-velocity")
      ->capture_default_str()->check(CLI::IsMember({"identity", "constant-velocity"}));
  app.add_option("--first", a.first, "first frame")->capture_default_str();
  app.add_option("--frames", a.frames, "number of frames (0: to the end; pwclo_eval needs the whole sequence)")->capture_default_str();
  app.add_option("--voxel", a.base.voxel_m, "PCL methods: voxel size in metres")->capture_default_str();
  app.add_option("--max-correspondence", a.base.max_correspondence_m, "ICP / ICP plane / GICP: maximum correspondence distance in metres")->capture_default_str();
  app.add_option("--max-iterations", a.base.max_iterations, "ICP / ICP plane / GICP: maximum iterations")->capture_default_str();
  app.add_option("--max-range", a.base.max_range_m, "PCL methods: drop points farther than this (0: keep all)")->capture_default_str();
  app.add_option("--ndt-resolution", a.base.ndt_resolution_m, "NDT: voxel resolution in metres")->capture_default_str();
  app.add_option("--model", a.net.model_path, "pwclo: model file (default: the shipped model)");
  app.add_option("--device", a.net.device, "pwclo: cpu | cuda | cuda:N")->capture_default_str();
  app.add_option("--threads", a.net.threads, "pwclo: libtorch threads (0: all cores)")->capture_default_str();
  app.add_option("--iterations", a.net_iterations, "pwclo: network runs per pair on the re-warped source")->capture_default_str();
  app.add_option("--seed", a.net.seed, "pwclo: point-sampling seed")->capture_default_str();
  app.add_option("--refine", a.refine_name,
                 "pwclo: geometric refinement after the network: none (the network alone) | point-to-plane | gicp")
      ->capture_default_str()->check(CLI::IsMember({"none", "point-to-plane", "gicp"}));
  app.add_option("--refine-iterations", a.refine.max_iterations, "pwclo --refine: ICP / GICP iterations at most")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--refine-voxel", a.refine.voxel_m, "pwclo --refine: voxel size of both clouds in metres")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--refine-max-correspondence", a.refine.max_correspondence_m,
                 "pwclo --refine: maximum correspondence distance in metres")
      ->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--sensor-height", a.sensor_height_m,
                 "pwclo: the sensor's height above the road in metres; drops what lies less than 0.55 m above the "
                 "road (PWCLORegistration::setSensorHeight; 0: the default cut at z < -1.18 m, KITTI's 1.73 m mount)")
      ->capture_default_str()->check(CLI::Range(0.0, 10.0));
  app.add_flag("--quiet", a.quiet, "no progress lines");
}

}  // namespace pwclo_tools
