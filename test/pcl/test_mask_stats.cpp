// pwclo_mask_stats on a generated sequence: every sampled point of every pair is found in its scan
// and counted once, and the normalised weights average to exactly 1 (the mask is a softmax over
// points), which ties the tool's per-class means to the network's output.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pcl_pwclo/nn/pose_estimator.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace {
const std::string kTools = PWCLO_TOOLS_DIR;

std::vector<std::vector<std::string>> readCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}
}  // namespace

TEST(MaskStats, CountsEverySampledPointOnceAndWeightsAverageToOne) {
  pcl_pwclo::test_util::TempDir dir;
  const std::string synth = kTools + "/pwclo_synth --out " + dir.file("synth") + " --frames 3 --seed 5 --quiet";
  ASSERT_EQ(std::system(synth.c_str()), 0) << synth;
  const auto config = pcl_pwclo::nn::ModelConfig::reduced(512);
  const std::string model = dir.file("small.pwclo");
  pcl_pwclo::PoseEstimator::randomInit(config).save(model);
  const std::string cmd = kTools + "/pwclo_mask_stats --dataset " + dir.file("synth") + " --sequences 00 --model " +
                          model + " --threads 1 --quiet --out " + dir.file("mask.csv") + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto rows = readCsv(dir.file("mask.csv"));
  ASSERT_EQ(rows.size(), 3u);  // header, 00, all
  ASSERT_EQ(rows[1].size(), 10u);
  EXPECT_EQ(rows[1][0], "00");
  EXPECT_EQ(rows[1][1], "2");  // pairs (0,1), (1,2)
  const double moving = std::stod(rows[1][2]), fixed = std::stod(rows[1][3]), ground = std::stod(rows[1][4]);
  EXPECT_EQ(std::stod(rows[1][9]), 0.0);  // unmatched: every sampled point is a row of its scan
  const double per_pair = double(config.levels[0].npoint);
  EXPECT_EQ(moving + fixed + ground, 2 * per_pair);
  // sum of w * n over the classes / points = 1 (softmax over the points of each pair)
  auto mean = [&](int col) { return rows[1][col] == "nan" || rows[1][col] == "-nan" ? 0.0 : std::stod(rows[1][col]); };
  const double total = moving * mean(5) + fixed * mean(6) + ground * mean(7);
  EXPECT_NEAR(total / (moving + fixed + ground), 1.0, 1e-4);
  EXPECT_EQ(rows[2][0], "all");
  EXPECT_EQ(rows[2][2], rows[1][2]);
}

TEST(MaskStats, ASequenceWithoutLabelsNamesTheFile) {
  pcl_pwclo::test_util::TempDir dir;
  const std::string synth = kTools + "/pwclo_synth --out " + dir.file("synth") + " --frames 2 --seed 5 --quiet";
  ASSERT_EQ(std::system(synth.c_str()), 0) << synth;
  fs::remove_all(dir.file("synth/sequences/00/labels"));
  const auto config = pcl_pwclo::nn::ModelConfig::reduced(512);
  pcl_pwclo::PoseEstimator::randomInit(config).save(dir.file("small.pwclo"));
  const std::string cmd = kTools + "/pwclo_mask_stats --dataset " + dir.file("synth") + " --model " +
                          dir.file("small.pwclo") + " --sequences 00 --quiet > /dev/null 2> " + dir.file("err.txt");
  EXPECT_NE(std::system(cmd.c_str()), 0);
  std::ifstream in(dir.file("err.txt"));
  const std::string err((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(err.find("000000.label"), std::string::npos) << err;
}
