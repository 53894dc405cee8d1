// pwclo_eval: the KITTI odometry metric of result trajectories against the ground truth; the
// table of PWCLO-Net's Table 1, CSV, JSON and plots. The metric is in pcl_pwclo/metrics/kitti_metric.h.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "pcl_pwclo/metrics/evaluation.h"
#include "pcl_pwclo/metrics/plot.h"
#include "pcl_pwclo/metrics/report.h"
#include "pcl_pwclo/util/error.h"
#include "tools/tool_main.h"

namespace {

constexpr const char* kDescription =
    "pwclo_eval - the KITTI odometry metric (t_rel, r_rel) of result trajectories.\n\n"
    "Computes the metric exactly as the benchmark's devkit (evaluate_odometry.cpp): for every\n"
    "start frame (every --step frames) and segment length L (--lengths), the error of the\n"
    "motion to the first frame whose ground-truth path distance exceeds L, divided by L.\n"
    "Prints, per method, t_rel [%] and r_rel [deg/100 m] for each sequence, the mean of the\n"
    "sequences (the paper's mean column) and the pooled mean over all records (the devkit's\n"
    "stats.txt / the leaderboard), then ATE [m] after a rigid Umeyama alignment (no scale),\n"
    "and, where a folder holds pwclo_odometry's NN_timings.csv / NN_summary.txt, the time per\n"
    "frame pair over all its pairs (median, p90, p99, max), peak memory, threads and guess.\n\n"
    "Input: --gt-dir is a KITTI dataset root holding poses/NN.txt, or a folder holding NN.txt\n"
    "directly (e.g. data/kitti_gt_poses). Each --result-dir holds NN.txt, one KITTI pose file\n"
    "per sequence (12 numbers a line, camera frame, one line per ground-truth frame), and is\n"
    "one method, named after the folder. Poses whose rotation is off by more than 1e-5 are\n"
    "orthonormalised with a warning (with --devkit-precision: used as given, as the devkit\n"
    "does, with a warning); by more than 1e-2, the file is rejected.\n\n"
    "Output (--out, default eval_results): table.txt, table.md (one Markdown row per method:\n"
    "t_rel / r_rel per sequence, the mean, the time per pair), metrics.csv, metrics.json,\n"
    "records.csv (every record), pairs.csv (every frame pair's errors), timings.csv (with\n"
    "timings) and plots/ (gnuplot: traj_NN.png top-down x-z trajectories, length_NN.png and\n"
    "length_all.png errors vs segment length, frames_NN.png errors along the trajectory,\n"
    "time_NN.png time per frame pair;\n"
    "the .gp scripts and data stay next to them: cd plots && gnuplot NAME.gp redraws\n"
    "a figure). Without gnuplot the tables are still written.\n"
    "Every file is written atomically: a failed run leaves no half-written file.\n\n"
    "Examples:\n"
    "  pwclo_eval --gt-dir /data/kitti/dataset --result-dir results/pwclo --sequences 07,08,09,10\n"
    "  pwclo_eval --gt-dir data/kitti_gt_poses --result-dir runs/pwclo --result-dir runs/icp \\\n"
    "             --sequences 00-10 --out eval_00_10\n"
    "  pwclo_eval --gt-dir synth/ --result-dir runs/synth --lengths 10,20,30,40,50,60,70,80\n"
    "  pwclo_eval --gt-dir data/kitti_gt_poses --result-dir runs/pwclo --devkit-precision\n"
    "  pwclo_eval --gt-dir synth/ --result-dir runs/icp_stride2 --gt-stride 2   # pwclo_odometry --stride 2\n";

struct EvalArgs {
  std::string gt_dir, sequences_text, lengths_text, out_dir = "eval_results";
  std::vector<std::string> result_dirs;
  std::size_t step = 10, gt_stride = 1;
  bool devkit = false, no_plots = false;
};

void addOptions(CLI::App& app, EvalArgs& a) {
  app.add_option("--gt-dir", a.gt_dir, "ground truth: a KITTI root (ROOT/poses/NN.txt) or a folder of NN.txt")
      ->required();
  app.add_option("--result-dir", a.result_dirs, "a folder of NN.txt result files; repeat for several methods")
      ->required();
  app.add_option("--sequences", a.sequences_text,
                 "sequences to evaluate, e.g. 07,08,09,10 or 00-10 (default: every NN.txt of the first "
                 "--result-dir)");
  app.add_option("--lengths", a.lengths_text,
                 "segment lengths in metres (default 100,200,300,400,500,600,700,800, the benchmark's; "
                 "other lengths are flagged in every output)");
  app.add_option("--step", a.step, "start-frame step in frames (default 10, the benchmark's)")
      ->check(CLI::PositiveNumber);
  app.add_option("--gt-stride", a.gt_stride,
                 "compare against every N-th ground-truth pose from frame 0: for results of pwclo_odometry "
                 "--stride N (a lower frame rate); --step then counts the poses kept")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_flag("--devkit-precision", a.devkit,
               "compute every record exactly as the official devkit's evaluate_odometry.cpp: the "
               "poses as given (no orthonormalisation), its general 4x4 inverse (Gauss-Jordan, full "
               "pivoting) and product order in double, then float32 errors, distances and sums (its "
               "stats.txt digits); default: double precision");
  app.add_option("--out", a.out_dir, "output folder (default eval_results)");
  app.add_flag("--no-plots", a.no_plots, "write the tables only");
}

int evaluate(const EvalArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  pcl_pwclo::MetricOptions options;
  if (!a.lengths_text.empty()) options.lengths_m = pcl_pwclo::parseLengthList(a.lengths_text);
  options.step_frames = a.step;
  options.gt_stride = a.gt_stride;
  options.precision = a.devkit ? pcl_pwclo::MetricPrecision::kDevkitFloat32 : pcl_pwclo::MetricPrecision::kDouble;
  const std::vector<std::string> sequences =
      a.sequences_text.empty() ? std::vector<std::string>{} : pcl_pwclo::parseSequenceList(a.sequences_text);

  const pcl_pwclo::Evaluation ev = pcl_pwclo::evaluateFolders(a.gt_dir, a.result_dirs, sequences, options);
  const double eval_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::cout << pcl_pwclo::formatTable(ev);
  pcl_pwclo::writeReports(a.out_dir, ev);
  std::size_t pngs = 0;
  if (!a.no_plots) pngs = pcl_pwclo::writePlots(a.out_dir, ev).size();

  std::size_t frames = 0;
  for (const auto& m : ev.methods)
    for (const auto& s : m.sequences) frames += s.frames;
  std::printf("\nevaluated %zu method(s) x %zu sequence(s), %zu poses, in %.3f s (reading and metric)\n",
              ev.methods.size(), ev.sequences.size(), frames, eval_s);
  std::printf("wrote %s/{table.txt,table.md,metrics.csv,metrics.json,records.csv,pairs.csv}%s\n", a.out_dir.c_str(),
              a.no_plots ? "" : (" and " + std::to_string(pngs) + " plot(s) in " + a.out_dir + "/plots").c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{kDescription};
  EvalArgs args;
  addOptions(app, args);
  CLI11_PARSE(app, argc, argv);
  return pcl_pwclo::tools::runTool("pwclo_eval", [&]() -> int { return evaluate(args); });
}
