// The refinement against PCL's registrations on the same pairs, in one run, at one thread, as in
// scan-to-scan odometry (each new scan prepared once, the previous one reused):
//   ours vgicp / gicp / point-to-plane   MaskWeightedRefinement (geometric/weighted_alignment.h)
//                                         from a network-like start (the truth 0.12 m and 0.5 deg
//                                         off) and the constant-velocity guess, the better kept
//   pcl gicp / pcl point-to-plane        PCL 1.13's GICP and IterativeClosestPointWithNormals with
//                                         their tuned parameter sets (pwclo_odometry's baselines),
//                                         from the constant-velocity guess
//   network alone / network + default   PWCLORegistration with Refinement::kNone and with its
//                                         default (needs the model: $PWCLO_MODEL or the shipped one)
// Prints each method's time a pair (median, p90; the new scan's preparation included) and error a
// pair (median translation, rotation), and the ratios the accurate mode is judged by.
//   build/benchmarks/bench_refinement                       # a generated urban sequence, 20 pairs
//   build/benchmarks/bench_refinement --data ROOT --sequence 00 --pairs 50
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/odometry/pcl_baselines.h"
#include "pcl_pwclo/refinement.h"
#include "pcl_pwclo/registration.h"
#include "pcl_pwclo/util/model_path.h"
#include "synth/world.h"

namespace {

using Clock = std::chrono::steady_clock;
using pcl_pwclo::SE3;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

struct Row {
  std::string name;
  std::vector<double> ms, t_cm, r_deg, iterations;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
}

void record(Row& row, double ms, const SE3& estimate, const SE3& truth) {
  const SE3 e = pcl_pwclo::inverse(truth) * estimate;
  row.ms.push_back(ms);
  row.t_cm.push_back(100.0 * e.topRightCorner<3, 1>().norm());
  row.r_deg.push_back(pcl_pwclo::rotationAngle(e) * 180.0 / M_PI);
}

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// The network's error, roughly: 0.12 m and 0.5 deg (about 4x the shipped model's p95).
SE3 networkLikeStart(const SE3& truth) {
  return truth *
         pcl_pwclo::makeSE3(pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3(0.3, 0.2, 1.0).normalized(), 0.5 * M_PI / 180),
                            pcl_pwclo::Vec3(0.09, -0.07, 0.03));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_refinement - this project's refinement against PCL's GICP and point-to-plane, same pairs"};
  std::string data, sequence = "00", model;
  std::size_t pairs = 20, first = 0;
  std::string preset = "urban";
  app.add_option("--data", data, "KITTI-layout root (default: a generated sequence)");
  app.add_option("--sequence", sequence, "sequence under --data")->capture_default_str();
  app.add_option("--preset", preset, "the generated sequence's preset")->capture_default_str();
  app.add_option("--first", first, "first frame")->capture_default_str();
  app.add_option("--pairs", pairs, "pairs to register")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--model", model, "PWCLO-Net model (default: $PWCLO_MODEL or the shipped one; 'none' skips)");
  // Settings of this project's refinement (its rows and the default align's), to time other choices.
  pcl_pwclo::RefinementOptions defaults;
  app.add_option("--refine-neighbours", defaults.neighbours, "neighbours of each covariance / normal")
      ->capture_default_str()
      ->check(CLI::Range(3, 1000));
  app.add_option("--refine-covariance-cell", defaults.covariance_cell_m,
                 "one covariance per cell of this edge, shared by its points (m; 0: each point's own)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--refine-stride", defaults.precise_stride, "the precise pass uses every n-th source point")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--refine-reuse", defaults.reuse_motion_m,
                 "keep the pairs after an iteration that moves a point 20 m out by less than this (m)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);

  std::vector<pcl_pwclo::Scan> scans;
  std::vector<SE3> truth;  // truth[j]: scan j into scan j-1
  if (data.empty()) {
    pcl_pwclo::synth::WorldOptions o;
    o.preset = preset;
    o.frames = pairs + 1;
    o.seed = 9001;
    const pcl_pwclo::synth::World world(o);
    const auto poses = world.lidarPoses();
    for (std::size_t j = 0; j <= pairs; ++j) {
      scans.push_back(world.scan(j).scan);
      truth.push_back(j ? SE3(pcl_pwclo::inverse(poses[j - 1]) * poses[j]) : SE3(SE3::Identity()));
    }
  } else {
    const pcl_pwclo::KittiSequence seq(data, sequence);
    for (std::size_t j = first; j <= first + pairs && j < seq.size(); ++j) {
      scans.push_back(seq.scan(j));
      truth.push_back(j > first ? seq.relativeLidar(j) : SE3(SE3::Identity()));
    }
  }
  std::printf("bench_refinement: %zu pairs of %s, %zu points a scan (first), 1 thread\n", scans.size() - 1,
              data.empty() ? ("a generated " + preset + " sequence").c_str() : (data + " " + sequence).c_str(),
              std::size_t(scans[0].rows()));
  std::printf(
      "this project's refinement: %d neighbours, covariance cell %.2f m, precise stride %d, pairs kept below %.3f m "
      "of motion\n",
      defaults.neighbours, defaults.covariance_cell_m, defaults.precise_stride, defaults.reuse_motion_m);
  std::vector<Row> rows;

  for (pcl_pwclo::Refinement m :
       {pcl_pwclo::Refinement::kVoxelGICP, pcl_pwclo::Refinement::kGICP, pcl_pwclo::Refinement::kPointToPlane}) {
    Row row{"ours " + pcl_pwclo::refinementName(m), {}, {}, {}};
    pcl_pwclo::RefinementOptions o = defaults;
    o.method = m;
    pcl_pwclo::MaskWeightedRefinement ref;
    ref.setOptions(o);
    ref.setTarget(pcl_pwclo::toCloudXYZ(scans[0]));
    for (std::size_t j = 1; j < scans.size(); ++j) {
      const Cloud::Ptr cloud = pcl_pwclo::toCloudXYZ(scans[j]);
      const auto t0 = Clock::now();
      ref.setSource(cloud);
      const auto r = ref.refine(networkLikeStart(truth[j]).cast<float>(), {}, {truth[j - 1].cast<float>()});
      record(row, msSince(t0), r.transform.cast<double>(), truth[j]);
      row.iterations.push_back(r.iterations);
      ref.swap();
    }
    rows.push_back(row);
  }
  for (const char* name : {"gicp", "icp_plane"}) {
    Row row{std::string("pcl ") + (std::string(name) == "gicp" ? "gicp" : "point-to-plane"), {}, {}, {}};
    auto method = pcl_pwclo::makeBaseline(name, pcl_pwclo::baselineOptions(name, pcl_pwclo::BaselineParams::kTuned));
    pcl_pwclo::FrameTiming timing;
    bool converged = false;
    method->next(scans[0], SE3::Identity(), timing, converged);
    for (std::size_t j = 1; j < scans.size(); ++j) {
      const SE3 T = method->next(scans[j], truth[j - 1], timing, converged);
      record(row, timing.total_ms(), T, truth[j]);
    }
    rows.push_back(row);
  }
  const std::string model_path = !model.empty() ? model : pcl_pwclo::defaultModelPath();
  if (model != "none") {
    for (bool refine : {false, true}) {
      Row row{refine ? "network + default refinement" : "network alone", {}, {}, {}};
      pcl_pwclo::PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
      reg.setModelPath(model_path);
      reg.setNumThreads(1);
      reg.setRefinementOptions(defaults);
      if (!refine) reg.setRefinement(pcl_pwclo::Refinement::kNone);
      reg.setInputTarget(pcl_pwclo::toCloudXYZ(scans[0]));
      for (std::size_t j = 1; j < scans.size(); ++j) {
        const Cloud::Ptr cloud = pcl_pwclo::toCloudXYZ(scans[j]);
        Cloud out;
        const auto t0 = Clock::now();
        reg.setInputSource(cloud);
        reg.align(out, refine ? Eigen::Matrix4f(truth[j - 1].cast<float>()) : Eigen::Matrix4f::Identity());
        record(row, msSince(t0), reg.getFinalTransformation().cast<double>(), truth[j]);
        reg.swapSourceAndTarget();
      }
      rows.push_back(row);
    }
  }
  std::printf("\n%-30s %10s %10s %12s %12s %11s\n", "method", "ms median", "ms p90", "t cm median", "r deg median",
              "iterations");
  for (const Row& r : rows) {
    std::printf("%-30s %10.1f %10.1f %12.2f %12.3f %11s\n", r.name.c_str(), quantile(r.ms, 0.5), quantile(r.ms, 0.9),
                quantile(r.t_cm, 0.5), quantile(r.r_deg, 0.5),
                r.iterations.empty() ? "" : std::to_string(int(quantile(r.iterations, 0.5))).c_str());
  }
  auto median = [&](const std::string& name) {
    for (const Row& r : rows)
      if (r.name == name) return quantile(r.ms, 0.5);
    return 0.0;
  };
  std::printf("\nours gicp (the default) / pcl gicp, median time: %.3f\n", median("ours gicp") / median("pcl gicp"));
  std::printf("ours vgicp / pcl gicp, median time: %.3f\n", median("ours vgicp") / median("pcl gicp"));
  if (median("network alone") > 0) {
    std::printf("network + default refinement / network alone, median time: %.3f\n",
                median("network + default refinement") / median("network alone"));
  }
  return 0;
}
