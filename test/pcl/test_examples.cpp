// The examples build and run: on two scans of a generated sequence with a small model.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/nn/pose_estimator.h"
#include "test_util.h"

namespace fs = std::filesystem;

namespace {
const std::string kTools = PWCLO_TOOLS_DIR;

class Examples : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new pwclo_test::TempDir;
    const std::string cmd = kTools + "/pwclo_synth --out " + dir_->file("synth") + " --frames 4 --seed 3 --quiet";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    model_ = dir_->file("small.pwclo");
    pwclo::PoseEstimator::randomInit(pwclo::nn::ModelConfig::reduced(512)).save(model_);
    setenv("PWCLO_MODEL", model_.c_str(), 1);
  }
  static void TearDownTestSuite() {
    unsetenv("PWCLO_MODEL");
    delete dir_;
  }
  static std::string scan(int i) { return pwclo::kittiScanPath(dir_->file("synth"), "00", std::size_t(i)); }
  static int run(const std::string& args) {
    return std::system((kTools + "/examples/" + args + " > /dev/null").c_str());
  }

  static pwclo_test::TempDir* dir_;
  static std::string model_;
};
pwclo_test::TempDir* Examples::dir_ = nullptr;
std::string Examples::model_;
}  // namespace

TEST_F(Examples, DropInIcpUsesTheDefaultModel) {
  EXPECT_EQ(run("drop_in_icp " + scan(1) + " " + scan(0)), 0);
}

TEST_F(Examples, OdometryWritesKittiAndTumPoses) {
  ASSERT_EQ(run("odometry " + dir_->file("synth/sequences/00/velodyne") + " " + dir_->file("odo")), 0);
  EXPECT_EQ(pwclo::readPosesKitti(dir_->file("odo.txt")).size(), 4u);
  EXPECT_EQ(pwclo::readPosesTum(dir_->file("odo.tum")).size(), 4u);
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
