// The examples build and run: on two scans of a generated sequence with a small model, and with
// the shipped model the poses they print or write are the generated truth's.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/nn/pose_estimator.h"
#include "pcl_pwclo/util/file_io.h"
#include "pcl_pwclo/util/model_path.h"
#include "pose_error.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace {
const std::string kTools = PWCLO_TOOLS_DIR;

class Examples : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new pcl_pwclo::test_util::TempDir;
    const std::string cmd = kTools + "/pwclo_synth --out " + dir_->file("synth") + " --frames 4 --seed 3 --quiet";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    shipped_ = pcl_pwclo::defaultModelPath();  // before PWCLO_MODEL names the small one
    model_ = dir_->file("small.pwclo");
    pcl_pwclo::PoseEstimator::randomInit(pcl_pwclo::nn::ModelConfig::reduced(512)).save(model_);
    setenv("PWCLO_MODEL", model_.c_str(), 1);
  }
  static void TearDownTestSuite() {
    unsetenv("PWCLO_MODEL");
    delete dir_;
  }
  static std::string scan(int i) { return pcl_pwclo::kittiScanPath(dir_->file("synth"), "00", std::size_t(i)); }
  static int run(const std::string& args) {
    return std::system((kTools + "/examples/" + args + " > /dev/null").c_str());
  }
  /// Runs an example with the shipped model as the default (PWCLO_MODEL) and returns its stdout.
  static std::string runShipped(const std::string& args) {
    const std::string out = dir_->file("stdout.txt");
    const std::string cmd = "PWCLO_MODEL='" + shipped_ + "' " + kTools + "/examples/" + args + " > " + out;
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return pcl_pwclo::readFileBytes(out);
  }
  static pcl_pwclo::SE3 truth(int j) {
    return pcl_pwclo::KittiSequence(dir_->file("synth"), "00").relativeLidar(std::size_t(j));
  }

  static pcl_pwclo::test_util::TempDir* dir_;
  static std::string model_, shipped_;
};
pcl_pwclo::test_util::TempDir* Examples::dir_ = nullptr;
std::string Examples::model_, Examples::shipped_;

/// The 4x4 matrix printed (Eigen's operator<<) after the first occurrence of `after` in `text`.
pcl_pwclo::SE3 matrixAfter(const std::string& text, const std::string& after) {
  const std::size_t at = text.find(after);
  EXPECT_NE(at, std::string::npos) << "no '" << after << "' in\n" << text;
  std::istringstream in(text.substr(at == std::string::npos ? text.size() : at + after.size()));
  pcl_pwclo::SE3 T = pcl_pwclo::SE3::Zero();
  for (int i = 0; i < 16; ++i) in >> T(i / 4, i % 4);
  EXPECT_FALSE(in.fail()) << "no 4x4 matrix after '" << after << "' in\n" << text;
  return T;
}

// The printed poses against the truth (pairs of 1.07 m and 0.16 deg). Measured: drop_in_icp (the
// network and the default refinement) 0.001 m / 0.024-0.027 deg; refine_with_gicp on pair 2, the
// network 0.016 m / 0.084 deg and GICP 0.0021 m / 0.000 deg; odometry (ground alignment, the
// default refinement) drifts 0.001 m and 0.03 deg a pair (pose 3: 0.0018-0.0026 m / 0.09 deg). The
// tolerances are about 2x (at least 1 cm where the refinement, still being tuned, decides): a
// print of the identity (1.07 m off) or of the inverse (2.15 m, measured with that defect put in)
// fails them.
constexpr double kRefinedTolM = 0.01, kRefinedTolDeg = 0.06;   // drop_in_icp, GICP
constexpr double kNetworkTolM = 0.035, kNetworkTolDeg = 0.17;  // the network alone
constexpr double kDriftTolM = 0.002, kDriftTolDeg = 0.06;      // odometry, a pair

/// Each pose j of `poses` against the generated truth, within the per-pair drift tolerance times j.
void expectTrueTrajectory(const std::vector<pcl_pwclo::SE3>& poses, const std::string& synth, const std::string& what) {
  const pcl_pwclo::KittiSequence seq(synth, "00");
  for (std::size_t j = 1; j < poses.size(); ++j) {
    const pcl_pwclo::test_util::PoseError e = pcl_pwclo::test_util::poseError(poses[j], seq.poseLidar(j));
    pcl_pwclo::test_util::report(what + ", pose " + std::to_string(j), e);
    EXPECT_LT(e.t_m, kDriftTolM * double(j)) << what << " " << j;
    EXPECT_LT(e.r_deg, kDriftTolDeg * double(j)) << what << " " << j;
  }
}
}  // namespace

TEST_F(Examples, DropInIcpUsesTheDefaultModel) {
  EXPECT_EQ(run("drop_in_icp " + scan(1) + " " + scan(0)), 0);
}

TEST_F(Examples, DropInIcpPrintsTheTrueMotionWithTheShippedModel) {
  const std::string out = runShipped("drop_in_icp " + scan(1) + " " + scan(0));
  EXPECT_EQ(out.rfind("converged: 1\n", 0), 0u) << out;
  const pcl_pwclo::test_util::PoseError e =
      pcl_pwclo::test_util::poseError(matrixAfter(out, "converged: 1\n"), truth(1));
  pcl_pwclo::test_util::report("drop_in_icp, pair 1", e);
  EXPECT_LT(e.t_m, kRefinedTolM) << out;
  EXPECT_LT(e.r_deg, kRefinedTolDeg) << out;
}

TEST_F(Examples, RefineWithGicpPrintsTheTrueMotionWithTheShippedModel) {
  const std::string out = runShipped("refine_with_gicp " + scan(2) + " " + scan(1) + " " + shipped_);
  const pcl_pwclo::test_util::PoseError net =
      pcl_pwclo::test_util::poseError(matrixAfter(out, "PWCLO-Net:\n"), truth(2));
  const pcl_pwclo::test_util::PoseError gicp =
      pcl_pwclo::test_util::poseError(matrixAfter(out, "(converged 1):\n"), truth(2));
  pcl_pwclo::test_util::report("refine_with_gicp, pair 2, network", net);
  pcl_pwclo::test_util::report("refine_with_gicp, pair 2, GICP", gicp);
  EXPECT_LT(net.t_m, kNetworkTolM) << out;
  EXPECT_LT(net.r_deg, kNetworkTolDeg) << out;
  EXPECT_LT(gicp.t_m, kRefinedTolM) << out;
  EXPECT_LT(gicp.r_deg, kRefinedTolDeg) << out;
}

TEST_F(Examples, OdometryWritesTheTrueTrajectoryWithTheShippedModel) {
  const std::string out = runShipped("odometry " + dir_->file("synth/sequences/00/velodyne") + " " +
                                     dir_->file("odo_shipped") + " " + shipped_);
  EXPECT_NE(out.find("4 poses, 4 clouds encoded"), std::string::npos) << out;
  const auto poses = pcl_pwclo::readPosesKitti(dir_->file("odo_shipped.txt"));
  const auto tum = pcl_pwclo::readPosesTum(dir_->file("odo_shipped.tum"));
  ASSERT_EQ(poses.size(), 4u);
  ASSERT_EQ(tum.size(), 4u);
  expectTrueTrajectory(poses, dir_->file("synth"), "odometry");
}

// The map mode's example over the same four scans: every pose within the scan-to-scan example's
// per-pair drift tolerance times j (measured below; the map holds the first scans' points).
TEST_F(Examples, LocalMapOdometryWritesTheTrueTrajectoryWithTheShippedModel) {
  const std::string out = runShipped("local_map_odometry " + dir_->file("synth/sequences/00/velodyne") + " " +
                                     dir_->file("map_shipped") + " " + shipped_);
  EXPECT_NE(out.find("4 poses, "), std::string::npos) << out;
  const auto poses = pcl_pwclo::readPosesKitti(dir_->file("map_shipped.txt"));
  ASSERT_EQ(poses.size(), 4u);
  expectTrueTrajectory(poses, dir_->file("synth"), "local_map_odometry");
}

TEST_F(Examples, OdometryWritesKittiAndTumPoses) {
  ASSERT_EQ(run("odometry " + dir_->file("synth/sequences/00/velodyne") + " " + dir_->file("odo")), 0);
  EXPECT_EQ(pcl_pwclo::readPosesKitti(dir_->file("odo.txt")).size(), 4u);
  EXPECT_EQ(pcl_pwclo::readPosesTum(dir_->file("odo.tum")).size(), 4u);
}

TEST_F(Examples, RefineWithGicp) {
  EXPECT_EQ(run("refine_with_gicp " + scan(1) + " " + scan(0) + " " + model_), 0);
}

TEST_F(Examples, ShowMaskWritesAPcdWithWeights) {
  ASSERT_EQ(run("show_mask " + scan(1) + " " + scan(0) + " " + dir_->file("mask") + " " + model_), 0);
  EXPECT_GT(fs::file_size(dir_->file("mask.pcd")), 100u);
}

TEST_F(Examples, BadInputIsAnErrorNotACrash) {
  EXPECT_NE(run("drop_in_icp /nonexistent.bin " + scan(0) + " 2>/dev/null"), 0);
  EXPECT_EQ(run("drop_in_icp 2>/dev/null") >> 8, 2);
}
