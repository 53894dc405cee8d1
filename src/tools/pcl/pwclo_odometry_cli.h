// The command line of pwclo_odometry (its options, checks and defaults), apart from main() so
// that the fuzz target fuzz/fuzz_cli_odometry.cpp parses an argv exactly as the tool does.
#pragma once

#include <CLI/CLI.hpp>

#include <cstddef>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "pcl_pwclo/geometric/local_map.h"
#include "pcl_pwclo/odometry/local_map_method.h"
#include "pcl_pwclo/odometry/pcl_baselines.h"
#include "pcl_pwclo/refinement.h"
#include "pcl_pwclo/registration_core.h"

namespace pcl_pwclo::tools {

/// What the command line sets.
struct OdometryArgs {
  std::string method_name, dataset, sequence = "00", scans_dir, out_dir, guess_name;  ///< guess: empty = defaultGuess()
  std::size_t first = 0, frames = 0, stride = 1;
  bool quiet = false;
  std::string baseline_params = "tuned";  ///< PCL methods: the parameter set (parseBaselineParams)
  /// PCL methods: the options given explicitly (--voxel, ...), applied over the parameter set.
  std::vector<std::function<void(pcl_pwclo::BaselineOptions&)>> base_overrides;
  pcl_pwclo::RegistrationOptions net;
  int net_iterations = 1;
  std::string refine_name;  ///< pwclo: the refinement after the network (parseRefinement; empty: the default)
  pcl_pwclo::RefinementOptions refine;
  double sensor_height_m = 0.0;              ///< pwclo: > 0 sets the ground removal for this mount height
  bool map = false;                          ///< pwclo: against a local map (LocalMapOdometry) instead of scan to scan
  pcl_pwclo::LocalMapSettings map_settings;  ///< pwclo --map: the map, insertion weight, deskew, threshold
};

/// The guess policy when --guess is not given: constant velocity for PCL's methods, whose
/// convergence basin it widens, and for PWCLO-Net with a refinement, where it is the refinement's
/// second start beside the network's estimate (the network registers the raw pair); the identity
/// for the network alone, whose training pairs are never pre-warped (from constant velocity the
/// shipped model diverges at highway speed, docs/benchmarks.md).
inline std::string defaultGuess(const std::string& method, pcl_pwclo::Refinement refine) {
  return method == "pwclo" && refine == pcl_pwclo::Refinement::kNone ? "identity" : "constant-velocity";
}

/// Adds a PCL-method option that, when given, sets `field` of the parameter set (over --baseline-params).
template <typename T>
void addBaselineOverride(CLI::App& app, OdometryArgs& a, const std::string& name, T pcl_pwclo::BaselineOptions::*field,
                         const std::string& help) {
  const T shared = pcl_pwclo::BaselineOptions{}.*field;
  app.add_option_function<T>(
         name,
         [&a, field](const T& v) {
           a.base_overrides.push_back([field, v](pcl_pwclo::BaselineOptions& o) { o.*field = v; });
         },
         help + " (default: the --baseline-params set's; shared " + CLI::detail::to_string(shared) + ")")
      ->check(CLI::NonNegativeNumber);
}

/// The parameter set of PCL method `method` that the command line asks for: --baseline-params,
/// then every explicit option over it. Throws pcl_pwclo::Error for a bad --baseline-params value.
inline pcl_pwclo::BaselineOptions baselineOptionsFor(const OdometryArgs& a, const std::string& method) {
  pcl_pwclo::BaselineOptions o = pcl_pwclo::baselineOptions(method, pcl_pwclo::parseBaselineParams(a.baseline_params));
  for (const auto& set : a.base_overrides) set(o);
  return o;
}

/// Every --method: "pwclo" (PWCLO-Net), then PCL's baselines (pcl_pwclo::baselineNames()).
inline std::vector<std::string> methodNames() {
  std::vector<std::string> names{"pwclo"};
  for (const std::string& n : pcl_pwclo::baselineNames()) names.push_back(n);
  return names;
}

/// --help's description: what the tool writes, the methods, examples.
inline void addOdometryDescription(CLI::App& app) {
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
      "gicp, ndt: PCL 1.13's, single-threaded, with --baseline-params tuned (default: one parameter set\n"
      "per method, selected on validation sequences by scripts/tune-baselines.sh, docs/benchmarks.md)\n"
      "or shared (one set for all four: voxel 0.25 m, maximum correspondence distance 1.0 m, 50\n"
      "iterations, epsilon 1e-6; NDT resolution 1.0 m, step 0.1 m, 35 iterations, epsilon 1e-4);\n"
      "--voxel, --max-correspondence, ... override single values of either set. pwclo: PWCLO-Net through "
      "PWCLORegistration with swap reuse\n"
      "(each scan encoded once), the shipped model unless --model is given, followed by this project's\n"
      "mask-weighted GICP (--refine gicp, the default; vgicp, faster, and point-to-plane the other\n"
      "residuals; none: the network alone) on voxel-downsampled clouds, each source point weighted by\n"
      "the network's embedding mask (moving points pull less), from the network's estimate and from the\n"
      "guess, the better fit kept. pwclo --map: each scan against a local map of the last scans instead\n"
      "(LocalMapOdometry; the network's estimate and constant velocity as the starts).\n\n"
      "Examples:\n"
      "  pwclo_odometry --method gicp --dataset /data/kitti --sequence 07 --out results/gicp\n"
      "  pwclo_odometry --method icp --scans my_scans/ --out results/icp --guess constant-velocity\n"
      "  pwclo_odometry --method ndt --baseline-params shared --ndt-resolution 2 --dataset /data/kitti --sequence 07 "
      "--out results/ndt\n"
      "  pwclo_odometry --method pwclo --stride 2 --dataset /data/kitti --sequence 07 --out results/pwclo_5hz\n"
      "  pwclo_odometry --method pwclo --refine point-to-plane --dataset /data/kitti --sequence 07 --out "
      "results/pwclo_p2pl\n");
}

/// The method and the data: --method, --dataset / --scans, --out, --guess, the frames.
inline void addInputOptions(CLI::App& app, OdometryArgs& a) {
  // The method names come from one place (pcl_pwclo::baselineNames() and "pwclo"); the scripts ask
  // `pwclo_odometry --list-methods` for them.
  std::string names;
  for (const std::string& n : methodNames()) names += (names.empty() ? "" : " | ") + n;
  app.add_flag_callback(
      "--list-methods",
      [] {
        for (const std::string& n : methodNames()) std::printf("%s\n", n.c_str());
        throw CLI::Success();
      },
      "print the method names, one per line (pwclo first, then PCL's), and exit");
  app.add_option("--method", a.method_name, names)->required();
  auto* ds = app.add_option("--dataset", a.dataset, "KITTI-layout dataset root (holds sequences/NN and poses/NN.txt)");
  app.add_option("--sequence", a.sequence, "sequence folder name under ROOT/sequences")->capture_default_str();
  auto* sc =
      app.add_option("--scans", a.scans_dir, "a folder of .bin / .pcd / .ply scans, sorted by name (no ground truth)");
  ds->excludes(sc);
  app.add_option("--out", a.out_dir, "output folder")->required();
  app.add_option("--guess", a.guess_name,
                 "initial guess of each pair: identity | constant-velocity (default: constant-velocity; for "
                 "pwclo the refinement's second start beside the network's estimate, the network seeing the raw "
                 "pair; identity for pwclo --refine none, whose network is not trained on pre-warped pairs and "
                 "diverges from constant velocity at highway speed)")
      ->check(CLI::IsMember({"identity", "constant-velocity"}));
  app.add_option("--first", a.first, "first frame")->capture_default_str();
  app.add_option("--frames", a.frames, "number of frames (0: to the end; pwclo_eval needs the whole sequence)")
      ->capture_default_str();
  app.add_option("--stride", a.stride,
                 "use every N-th scan from --first (a lower frame rate: 2 = 5 Hz for a 10 Hz sensor); the poses "
                 "written are those of the scans used, so evaluate with pwclo_eval --gt-stride N")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t(1), std::size_t(1000000)));
}

/// PCL methods: the parameter set and the single values over it.
inline void addBaselineOptions(CLI::App& app, OdometryArgs& a) {
  app.add_option(
         "--baseline-params", a.baseline_params,
         "PCL methods: tuned (one parameter set per method, tuned on validation data) | shared (one set for all)")
      ->capture_default_str();
  using BO = pcl_pwclo::BaselineOptions;
  addBaselineOverride(app, a, "--voxel", &BO::voxel_m, "PCL methods: voxel size in metres");
  addBaselineOverride(app, a, "--max-correspondence", &BO::max_correspondence_m,
                      "ICP / ICP plane / GICP: maximum correspondence distance in metres");
  addBaselineOverride(app, a, "--max-iterations", &BO::max_iterations, "ICP / ICP plane / GICP: maximum iterations");
  addBaselineOverride(app, a, "--epsilon", &BO::transformation_epsilon,
                      "ICP / ICP plane / GICP: transformation epsilon (convergence)");
  addBaselineOverride(app, a, "--max-range", &BO::max_range_m,
                      "PCL methods: drop points farther than this (0: keep all)");
  addBaselineOverride(app, a, "--ndt-resolution", &BO::ndt_resolution_m, "NDT: voxel resolution in metres");
  addBaselineOverride(app, a, "--ndt-step", &BO::ndt_step_m, "NDT: line-search step in metres");
  addBaselineOverride(app, a, "--ndt-iterations", &BO::ndt_max_iterations, "NDT: maximum iterations");
  addBaselineOverride(app, a, "--ndt-epsilon", &BO::ndt_epsilon, "NDT: transformation epsilon (convergence)");
}

/// pwclo: the network (model, device, threads, iterations, seed, ground options).
inline void addNetworkOptions(CLI::App& app, OdometryArgs& a) {
  app.add_option("--model", a.net.model_path, "pwclo: model file (default: the shipped model)");
  app.add_option("--device", a.net.device, "pwclo: cpu | cuda | cuda:N")->capture_default_str();
  app.add_option("--threads", a.net.threads, "pwclo: libtorch threads (0: all cores)")->capture_default_str();
  app.add_option("--iterations", a.net_iterations, "pwclo: network runs per pair on the re-warped source")
      ->capture_default_str();
  app.add_option("--seed", a.net.seed, "pwclo: point-sampling seed")->capture_default_str();
  app.add_flag("--level-ground-cut", a.net.preprocess.level_ground_cut,
               "pwclo: cut the ground parallel to the road plane fitted to each scan, not level in the sensor frame "
               "(not in the paper; PWCLORegistration::setLevelGroundCut; docs/network.md, \"Level ground cut\")");
  app.add_flag("--ground-alignment", a.net.ground_alignment,
               "pwclo: take pitch, roll and height from the road planes fitted to the two scans, the network's yaw "
               "and translation along the road kept (not in the paper; PWCLORegistration::setGroundAlignment; "
               "docs/network.md, \"Pitch, roll and height from the road\")");
  auto* mirror = app.add_flag(
      "--mirror-average", a.net.mirror_average,
      "pwclo: also register the pair mirrored across the sensor's x-z plane (y -> -y) and take the midpoint "
      "of the two estimates (not in the paper; twice the network's time; measured with the N = 4096 "
      "fine-tune: better on validation, worse in r_rel on most held-out sequences: not recommended; "
      "docs/network.md, \"Mirror averaging\")");
  app.add_flag_callback(
         "--mirror-average-rotation",
         [&a] {
           a.net.mirror_average = true;
           a.net.mirror_part = pcl_pwclo::MirrorPart::kRotation;
         },
         "pwclo: mirror averaging of the rotation only, the translation the direct run's (not in the paper; "
         "twice the network's time; PWCLORegistration::setMirrorAveraging(true, MirrorPart::kRotation); "
         "docs/model-card.md, \"Mirror-averaged rotation\")")
      ->excludes(mirror);
  app.add_option("--mount-yaw", a.net.mount_yaw_deg,
                 "pwclo: the sensor's x axis turned this many degrees about z (counter-clockwise from above) from the "
                 "direction of travel: 90 = x to the left, 180 = backwards (pwclo_synth --mount-yaw's convention); the "
                 "network sees the scans turned into the travel frame (PWCLORegistration::setMountYaw; docs/design.md, "
                 "\"Sensors mounted sideways or backwards\")")
      ->capture_default_str()
      ->check(CLI::Range(-360.0, 360.0));
  app.add_option("--sensor-height", a.sensor_height_m,
                 "pwclo: the sensor's height above the road in metres; drops what lies less than 0.55 m above the "
                 "road (PWCLORegistration::setSensorHeight; 0: the default cut at z < -1.18 m, KITTI's 1.73 m mount)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10.0));
}

/// pwclo: the geometric refinement after the network (--refine and its settings).
inline void addRefinementOptions(CLI::App& app, OdometryArgs& a) {
  app.add_option(
         "--refine", a.refine_name,
         "pwclo: geometric refinement after the network: gicp (default) | vgicp (faster) | point-to-plane | none "
         "(the network alone) | pcl-gicp (PCL's GICP, mask-scaled covariances: for comparison)")
      ->check(CLI::IsMember({"none", "point-to-plane", "gicp", "vgicp", "pcl-gicp"}));
  app.add_option("--refine-iterations", a.refine.max_iterations,
                 "pwclo --refine: Gauss-Newton iterations at most, per pass")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--refine-voxel", a.refine.voxel_m, "pwclo --refine: voxel size of both clouds in metres")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--refine-max-correspondence", a.refine.max_correspondence_m,
                 "pwclo --refine: the precise pass's pairing distance in metres (vgicp: voxels of twice it)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--refine-coarse-correspondence", a.refine.coarse_max_correspondence_m,
                 "pwclo --refine: coarse to fine: first a pass with pairs up to this distance in metres, then the "
                 "one with --refine-max-correspondence (0: one pass)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--refine-neighbours", a.refine.neighbours,
                 "pwclo --refine: neighbours of each point's normal (point-to-plane) or covariance (GICP)")
      ->capture_default_str()
      ->check(CLI::Range(3, 1000));
  app.add_option("--refine-covariance-cell", a.refine.covariance_cell_m,
                 "pwclo --refine: one covariance per cell of this edge in metres, from the neighbours of the "
                 "cell's centroid, shared by its points (0: each point's own neighbours)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--refine-stride", a.refine.precise_stride,
                 "pwclo --refine: the precise pass uses every n-th source point")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--refine-reuse", a.refine.reuse_motion_m,
                 "pwclo --refine: keep the pairs after an iteration that moves a point 20 m out by less than this "
                 "in metres (0: search every iteration)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option_function<std::string>(
         "--refine-kernel",
         [&a](const std::string& k) {  // checked below: "none" or "geman-mcclure" (robustKernelName)
           a.refine.kernel = k == "none" ? pcl_pwclo::geometric::RobustKernel::kNone
                                         : pcl_pwclo::geometric::RobustKernel::kGemanMcClure;
         },
         "pwclo --refine: robust kernel: geman-mcclure (default, adaptive scale) | none")
      ->check(CLI::IsMember({"none", "geman-mcclure"}));
  app.add_option("--refine-degeneracy", a.refine.degeneracy_ratio,
                 "pwclo --refine: keep the update out of directions whose curvature is below this fraction of the "
                 "largest (0: off; the start stands there)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.999));
  app.add_option_function<std::string>(
         "--refine-starts",
         [&a](const std::string& s) {  // checked below (pcl_pwclo::startsName)
           using S = pcl_pwclo::RefinementOptions::Starts;
           a.refine.starts = s == "network" ? S::kNetwork : s == "guess" ? S::kOthers : S::kAll;
         },
         "pwclo --refine: the starts refined: all (default: the network's estimate, the guess and, where they "
         "disagree, the network's estimate from the guess-warped source; the best kept) | network | guess")
      ->check(CLI::IsMember({"all", "network", "guess"}));
  app.add_flag_callback(
      "--no-guess-warped-start", [&a] { a.net.guess_warped_start = false; },
      "pwclo: no third start where the network's estimate and the guess disagree by more than 0.5 m or 2 deg "
      "(the default runs the network again on the source warped by the guess: PWCLORegistration::"
      "setGuessWarpedStart; docs/design.md, \"The guess-warped start\")");
  app.add_option("--refine-threads", a.refine.threads, "pwclo --refine: threads of the residual sums")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
}

/// pwclo --map: odometry against a local map and the map's settings.
inline void addMapOptions(CLI::App& app, OdometryArgs& a) {
  app.add_flag("--map", a.map,
               "pwclo: register each scan against a local map of the last scans (the network's estimate and "
               "constant velocity as the starts, the refinement against the map; --guess is not used)");
  app.add_option("--map-voxel", a.map_settings.map.voxel_m, "pwclo --map: the map's voxel edge in metres")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--map-points-per-voxel", a.map_settings.map.points_per_voxel,
                 "pwclo --map: at most this many points a voxel")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--map-radius", a.map_settings.map.radius_m,
                 "pwclo --map: voxels farther from the sensor are dropped (m)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--map-insert-weight", a.map_settings.insert_weight,
                 "pwclo --map: points with a lower embedding-mask weight stay out of the map (0..1)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_flag("--map-deskew", a.map_settings.deskew,
               "pwclo --map: deskew each scan with the last motion before its registration against the map, for "
               "uncompensated sweeps of a spinning sensor (LocalMapOdometry::setDeskew; e.g. pwclo_synth "
               "--rolling-shutter-raw)");
  app.add_flag("--map-adaptive-threshold", a.map_settings.adaptive_threshold,
               "pwclo --map: widen the first pass against the map to 3 sigma of the recent corrections, at most 4 m "
               "(after KISS-ICP; LocalMapOdometry::setAdaptiveThreshold; off by default: measured the same at 10 Hz "
               "and worse on keyframes, docs/geometric-registration.md, \"The local map\")");
}

/// Describes the tool in `app` and binds every option to a field of `a`.
inline void setupOdometryCli(CLI::App& app, OdometryArgs& a) {
  addOdometryDescription(app);
  addInputOptions(app, a);
  addBaselineOptions(app, a);
  addNetworkOptions(app, a);
  addRefinementOptions(app, a);
  addMapOptions(app, a);
  app.add_flag("--quiet", a.quiet, "no progress lines");
}

}  // namespace pcl_pwclo::tools
