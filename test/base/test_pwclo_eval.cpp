// pwclo_eval as a user runs it: help, tables and plots, without gnuplot, bad input leaving nothing.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "test_util.h"

namespace fs = std::filesystem;

namespace {

const std::string kTool = std::string(PWCLO_TOOLS_DIR) + "/pwclo_eval";
const std::string kGt = pcl_pwclo::test_util::dataDir() + "/kitti_gt_poses";
const std::string kMetricsData = pcl_pwclo::test_util::dataDir() + "/../test/data/metrics/";
const std::string kGolden04 = kMetricsData + "04_perturbed_seed42.txt";

struct ToolRun {
  int rc = -1;
  std::string output;  // stdout and stderr together
};

// Runs `pwclo_eval ARGS` through the shell (with an optional environment prefix).
ToolRun runTool(const pcl_pwclo::test_util::TempDir& tmp, const std::string& args, const std::string& env = "") {
  const std::string log = tmp.file("tool_output.txt");
  const std::string cmd = env + " '" + kTool + "' " + args + " > '" + log + "' 2>&1";
  ToolRun r;
  const int status = std::system(cmd.c_str());
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  return r;
}

std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// [lo, hi] of "set AXISrange [lo:hi]" in a gnuplot script (a failure, and {0, 0}, when absent).
std::pair<double, double> plotRange(const std::string& script, const std::string& axis) {
  const std::string key = "set " + axis + "range [";
  const auto at = script.find(key);
  double lo = 0, hi = 0;
  if (at == std::string::npos || std::sscanf(script.c_str() + at + key.size(), "%lf:%lf", &lo, &hi) != 2)
    ADD_FAILURE() << "no '" << key << "lo:hi]' in\n" << script;
  return {lo, hi};
}

// Two methods on sequences 04 and 07: "perturbed" (the golden 04, exact 07) and "exact".
void makeResults(const pcl_pwclo::test_util::TempDir& tmp) {
  fs::create_directories(tmp.file("perturbed"));
  fs::create_directories(tmp.file("exact"));
  fs::copy_file(kGolden04, tmp.file("perturbed/04.txt"));
  fs::copy_file(kGt + "/07.txt", tmp.file("perturbed/07.txt"));
  fs::copy_file(kGt + "/04.txt", tmp.file("exact/04.txt"));
  fs::copy_file(kGt + "/07.txt", tmp.file("exact/07.txt"));
}

class PwcloEval : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kTool)) FAIL() << kTool << " is missing: build the pwclo_eval target first";
  }
};

}  // namespace

TEST_F(PwcloEval, HelpIsComplete) {
  pcl_pwclo::test_util::TempDir tmp;
  const ToolRun r = runTool(tmp, "--help");
  EXPECT_EQ(r.rc, 0);
  for (const char* s : {"--gt-dir", "--result-dir", "--sequences", "--lengths", "--step", "--devkit-precision", "--out",
                        "poses/NN.txt", "data/kitti_gt_poses", "Examples", "deg/100 m", "gnuplot"}) {
    EXPECT_NE(r.output.find(s), std::string::npos) << s << "\n" << r.output;
  }
}

TEST_F(PwcloEval, TablesCsvJsonAndPlots) {
  pcl_pwclo::test_util::TempDir tmp;
  makeResults(tmp);
  const std::string out = tmp.file("out");
  const ToolRun r = runTool(tmp, "--gt-dir '" + kGt + "' --result-dir '" + tmp.file("perturbed") + "' --result-dir '" +
                                     tmp.file("exact") + "' --sequences 4,7 --out '" + out + "'");
  ASSERT_EQ(r.rc, 0) << r.output;
  for (const char* s : {"perturbed", "exact", "Mean of seqs", "Pooled", "t_rel", "deg/100 m", " 04 ", " 07 "}) {
    EXPECT_NE(r.output.find(s), std::string::npos) << s << "\n" << r.output;
  }
  for (const char* f : {"table.txt", "metrics.csv", "metrics.json", "records.csv"}) {
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  }
  EXPECT_NE(readAll(out + "/metrics.csv").find("perturbed,pooled,"), std::string::npos);
  EXPECT_NE(readAll(out + "/metrics.json").find("\"precision\": \"double\""), std::string::npos);
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  for (const char* f : {"traj_04.png", "traj_07.png", "length_04.png", "length_all.png", "frames_07.png"}) {
    const fs::path png = fs::path(out) / "plots" / f;
    ASSERT_TRUE(fs::exists(png)) << png;
    EXPECT_GT(fs::file_size(png), 1000u) << png;
  }
  for (const auto& entry : fs::recursive_directory_iterator(out)) {
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

TEST_F(PwcloEval, RelativeOutWritesThePlots) {
  // As scripts/main-job.sh runs it: --out relative to the working folder, two levels deep. (gnuplot
  // runs inside plots/, so every path it is given must be absolute.)
  if (std::system("gnuplot --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  pcl_pwclo::test_util::TempDir tmp;
  makeResults(tmp);
  const ToolRun r = runTool(tmp,
                            "--gt-dir '" + kGt +
                                "' --result-dir perturbed --result-dir exact --sequences 04 "
                                "--out work/eval",
                            "cd '" + tmp.path() + "' &&");
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_EQ(r.output.find("gnuplot failed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("and 4 plot(s) in work/eval/plots"), std::string::npos) << r.output;
  for (const char* f : {"traj_04.png", "length_04.png", "length_all.png", "frames_04.png"}) {
    const fs::path png = fs::path(tmp.file("work/eval/plots")) / f;
    ASSERT_TRUE(fs::exists(png)) << png;
    EXPECT_GT(fs::file_size(png), 1000u) << png;
  }
  for (const auto& entry : fs::recursive_directory_iterator(tmp.file("work"))) {
    EXPECT_NE(entry.path().extension(), ".log") << entry.path();
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
  }
}

TEST_F(PwcloEval, StraightShortRouteGetsASquareWindowAndLegendsOutside) {
  // A straight 43 m route (x = 0) and a result 3 cm to the side: the x axis is as wide as the
  // z axis (equal scale, at least 10 m), not a few centimetres with colliding tick labels.
  pcl_pwclo::test_util::TempDir tmp;
  std::string gt, res;
  for (int i = 0; i < 44; ++i) {
    const std::string z = std::to_string(i) + ".0";
    gt += "1 0 0 0 0 1 0 0 0 0 1 " + z + "\n";
    res += "1 0 0 " + std::to_string(0.03 * i / 43.0) + " 0 1 0 0 0 0 1 " + z + "\n";
  }
  pcl_pwclo::test_util::writeText(tmp.file("gt/00.txt"), gt);
  pcl_pwclo::test_util::writeText(tmp.file("m/00.txt"), res);
  const ToolRun r = runTool(tmp, "--gt-dir '" + tmp.file("gt") + "' --result-dir '" + tmp.file("m") +
                                     "' --lengths 10,20 --out '" + tmp.file("out") + "'");
  ASSERT_EQ(r.rc, 0) << r.output;
  const std::string script = readAll(tmp.file("out/plots/traj_00.gp"));
  const auto [x0, x1] = plotRange(script, "x");
  const auto [y0, y1] = plotRange(script, "y");
  EXPECT_NEAR(x1 - x0, 1.1 * 43.0, 1e-6);  // the larger extent + 10 %
  EXPECT_NEAR(y1 - y0, 1.1 * 43.0, 1e-6);
  EXPECT_NEAR(0.5 * (x0 + x1), 0.015, 1e-6);  // centred on the data
  EXPECT_NEAR(0.5 * (y0 + y1), 21.5, 1e-6);
  EXPECT_NE(script.find("set size ratio -1"), std::string::npos);
  for (const char* f : {"traj_00.gp", "length_00.gp", "length_all.gp", "frames_00.gp"}) {
    EXPECT_NE(readAll(tmp.file(std::string("out/plots/") + f)).find("set key outside"), std::string::npos) << f;
  }
  // The error-vs-length figures' two-line title gets its own room above the plots (it touched the
  // top tick labels at 1100x450 without a top margin).
  for (const char* f : {"length_00.gp", "length_all.gp"}) {
    const std::string gp = readAll(tmp.file(std::string("out/plots/") + f));
    EXPECT_NE(gp.find("set tmargin 3.5"), std::string::npos) << f;
    EXPECT_NE(gp.find("size 1100,540"), std::string::npos) << f;
  }
}

TEST_F(PwcloEval, TinyRouteGetsTheMinimumSpan) {
  // 3 m of travel: a 10 m window, not 3.3 m.
  pcl_pwclo::test_util::TempDir tmp;
  std::string gt;
  for (int i = 0; i < 31; ++i) gt += "1 0 0 0 0 1 0 0 0 0 1 " + std::to_string(0.1 * i) + "\n";
  pcl_pwclo::test_util::writeText(tmp.file("gt/00.txt"), gt);
  pcl_pwclo::test_util::writeText(tmp.file("m/00.txt"), gt);
  const ToolRun r = runTool(tmp, "--gt-dir '" + tmp.file("gt") + "' --result-dir '" + tmp.file("m") +
                                     "' --lengths 1,2 --out '" + tmp.file("out") + "'");
  ASSERT_EQ(r.rc, 0) << r.output;
  const std::string script = readAll(tmp.file("out/plots/traj_00.gp"));
  const auto [x0, x1] = plotRange(script, "x");
  EXPECT_DOUBLE_EQ(x1 - x0, 10.0);
}

TEST_F(PwcloEval, WithoutGnuplotWarnsAndStillWritesTheTables) {
  pcl_pwclo::test_util::TempDir tmp;
  makeResults(tmp);
  const std::string out = tmp.file("out");
  const ToolRun r = runTool(tmp, "--gt-dir '" + kGt + "' --result-dir '" + tmp.file("exact") + "' --out '" + out + "'",
                            "env PATH=/nonexistent");
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("gnuplot not found"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out + "/metrics.csv"));
  EXPECT_TRUE(fs::exists(out + "/plots/traj_04.gp"));  // the scripts, to run later
  EXPECT_FALSE(fs::exists(out + "/plots/traj_04.png"));
}

TEST_F(PwcloEval, DifferentRowCountNamesBothCountsAndWritesNothing) {
  pcl_pwclo::test_util::TempDir tmp;
  std::ifstream in(kGt + "/04.txt");
  std::ofstream cut(tmp.file("short_04.txt"));
  std::string line;
  for (int i = 0; i < 270 && std::getline(in, line); ++i) cut << line << "\n";
  cut.close();
  fs::create_directories(tmp.file("short"));
  fs::rename(tmp.file("short_04.txt"), tmp.file("short/04.txt"));
  const std::string out = tmp.file("out");
  const ToolRun r = runTool(tmp, "--gt-dir '" + kGt + "' --result-dir '" + tmp.file("short") + "' --out '" + out + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.output.find("270 poses, but the ground truth"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("has 271"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// --gt-stride N: results of pwclo_odometry --stride N (every N-th scan) against every N-th
// ground-truth pose; without it the row counts differ, and the error says what to pass.
TEST_F(PwcloEval, GtStrideComparesEveryNthPose) {
  pcl_pwclo::test_util::TempDir tmp;
  std::ifstream in(kGt + "/04.txt");
  fs::create_directories(tmp.file("half"));
  std::ofstream half(tmp.file("half/04.txt"));
  std::string line;
  std::size_t n = 0;
  for (std::size_t i = 0; std::getline(in, line); ++i)
    if (i % 2 == 0) half << line << "\n", ++n;
  half.close();
  EXPECT_EQ(n, 136u);  // 271 poses: 0, 2, ..., 270
  const std::string out = tmp.file("out");
  ToolRun r = runTool(tmp, "--gt-dir '" + kGt + "' --result-dir '" + tmp.file("half") +
                               "' --gt-stride 2 --lengths 100,200 --out '" + out + "' --no-plots");
  ASSERT_EQ(r.rc, 0) << r.output;
  const std::string csv = readAll(out + "/metrics.csv");
  const auto at = csv.find("half,04,");
  ASSERT_NE(at, std::string::npos) << csv;
  double t_rel = -1, r_rel = -1;
  ASSERT_EQ(std::sscanf(csv.c_str() + at + 8, "%lf,%lf", &t_rel, &r_rel), 2) << csv;
  EXPECT_LT(t_rel, 1e-9);  // the exact poses: no error
  EXPECT_LT(r_rel, 1e-9);
  r = runTool(tmp, "--gt-dir '" + kGt + "' --result-dir '" + tmp.file("half") + "' --out '" + tmp.file("out2") + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.output.find("136 poses, but the ground truth"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("pwclo_eval --gt-stride N"), std::string::npos) << r.output;
  r = runTool(tmp, "--gt-dir '" + kGt + "' --result-dir '" + tmp.file("half") + "' --gt-stride 0 --out '" +
                       tmp.file("out3") + "'");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.output.find("--gt-stride"), std::string::npos) << r.output;
}

TEST_F(PwcloEval, MissingSequenceAndBadPoseAreClearErrors) {
  pcl_pwclo::test_util::TempDir tmp;
  makeResults(tmp);
  ToolRun r = runTool(tmp, "--gt-dir '" + kGt + "' --result-dir '" + tmp.file("exact") + "' --sequences 07,08 --out '" +
                               tmp.file("out") + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.output.find("08.txt: missing"), std::string::npos) << r.output;
  pcl_pwclo::test_util::writeText(tmp.file("bad/04.txt"), "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 x 0 1 0 0 0 0 1 0\n");
  r = runTool(tmp, "--gt-dir '" + kGt + "' --result-dir '" + tmp.file("bad") + "' --out '" + tmp.file("out") + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.output.find("04.txt:2"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(tmp.file("out")));
}

TEST_F(PwcloEval, OtherLengthsAndDevkitPrecisionAreSaidSo) {
  pcl_pwclo::test_util::TempDir tmp;
  makeResults(tmp);
  const std::string out = tmp.file("out");
  const ToolRun r = runTool(tmp, "--gt-dir '" + kGt + "' --result-dir '" + tmp.file("perturbed") +
                                     "' --lengths 10,20,30 --step 5 --devkit-precision --no-plots --out '" + out + "'");
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("NOT the KITTI benchmark's"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("devkit-float32"), std::string::npos) << r.output;
  const std::string json = readAll(out + "/metrics.json");
  EXPECT_NE(json.find("\"precision\": \"devkit-float32\""), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(json)["segment_lengths_m"], nlohmann::json({10, 20, 30})) << json;
  EXPECT_NE(json.find("\"step_frames\": 5"), std::string::npos);
  EXPECT_FALSE(fs::exists(out + "/plots"));
}

TEST_F(PwcloEval, DevkitPrecisionGivesTheDevkitsNumbersForPosesOffOrthonormal) {
  // test/data/metrics/04_float_walk_seed42.devkit.txt: the devkit's stats.txt for the float walk,
  // from make_devkit_golden.py. The tool takes the poses as given and says so.
  pcl_pwclo::test_util::TempDir tmp;
  fs::create_directories(tmp.file("walk"));
  fs::copy_file(kMetricsData + "04_float_walk_seed42.txt", tmp.file("walk/04.txt"));
  const std::string out = tmp.file("out");
  const ToolRun r = runTool(tmp, "--gt-dir '" + kGt + "' --result-dir '" + tmp.file("walk") +
                                     "' --devkit-precision --no-plots --out '" + out + "'");
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("173 of 271 rotations were not orthonormal"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("used as given, as the devkit does"), std::string::npos) << r.output;
  std::istringstream golden(readAll(kMetricsData + "04_float_walk_seed42.devkit.txt"));
  std::string kind;
  std::size_t records = 0;
  float t_err = 0, r_err = 0;
  while (golden >> kind && kind != "stats") golden.ignore(1 << 20, '\n');
  ASSERT_TRUE(golden >> records >> t_err >> r_err);
  // metrics.csv: method,sequence,t_rel_pct,r_rel_deg_per_100m,records,...; 10 digits name the float
  const std::string csv = readAll(out + "/metrics.csv");
  const auto row = csv.find("walk,pooled,");
  ASSERT_NE(row, std::string::npos) << csv;
  double t_pct = 0, r_deg = 0;
  std::size_t n = 0;
  ASSERT_EQ(std::sscanf(csv.c_str() + row, "walk,pooled,%lf,%lf,%zu", &t_pct, &r_deg, &n), 3) << csv;
  EXPECT_EQ(n, records);
  EXPECT_EQ(static_cast<float>(t_pct / 100.0), t_err);
  EXPECT_EQ(static_cast<float>(r_deg / 100.0 / (180.0 / M_PI)), r_err);
}

TEST_F(PwcloEval, MissingRequiredOptionFails) {
  pcl_pwclo::test_util::TempDir tmp;
  const ToolRun r = runTool(tmp, "--gt-dir '" + kGt + "'");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.output.find("--result-dir"), std::string::npos) << r.output;
}
