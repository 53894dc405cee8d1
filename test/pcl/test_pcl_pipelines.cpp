// PWCLORegistration inside PCL's pipeline classes (pcl::registration::IncrementalRegistration and
// MetaRegistration), with the shipped model on a generated sequence: the incremental poses are
// pwclo_odometry's (identity guess: the same pairs, the same sampling seed per cloud), and both
// pipelines follow the ground truth. The example examples/pcl_pipelines.cpp runs too.
#include <gtest/gtest.h>

#include <pcl/registration/incremental_registration.h>
#include <pcl/registration/meta_registration.h>

#include <cstdlib>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/registration.h"
#include "pcl_pwclo/util/geometry.h"
#include "test_util.h"

using Point = pcl::PointXYZ;
using PWCLO = pcl_pwclo::PWCLORegistration<Point, Point>;

namespace {
const std::string kTools = PWCLO_TOOLS_DIR;
constexpr std::size_t kFrames = 6;

class PclPipelines : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new pcl_pwclo::test_util::TempDir;
    const std::string cmd = kTools + "/pwclo_synth --out " + dir_->file("synth") + " --frames " +
                            std::to_string(kFrames) + " --preset urban --seed 12 --quiet";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  static void TearDownTestSuite() { delete dir_; }
  static pcl::PointCloud<Point>::Ptr scan(std::size_t j) {
    return pcl_pwclo::loadCloudXYZ(pcl_pwclo::kittiScanPath(dir_->file("synth"), "00", j));
  }
  static pcl_pwclo::SE3 truth(std::size_t j) {
    const pcl_pwclo::KittiSequence seq(dir_->file("synth"), "00");
    return seq.poseLidar(j);
  }
  static pcl_pwclo::test_util::TempDir* dir_;
};
pcl_pwclo::test_util::TempDir* PclPipelines::dir_ = nullptr;

double translationError(const pcl_pwclo::SE3& a, const pcl_pwclo::SE3& b) {
  return (pcl_pwclo::inverse(a) * b).topRightCorner<3, 1>().norm();
}
}  // namespace

TEST_F(PclPipelines, IncrementalRegistrationIsPwcloOdometry) {
  pcl::registration::IncrementalRegistration<Point> incremental;
  auto reg = pcl::make_shared<PWCLO>();
  reg->setNumThreads(2);
  incremental.setRegistration(reg);
  std::vector<pcl_pwclo::SE3> poses;
  for (std::size_t j = 0; j < kFrames; ++j) {
    ASSERT_TRUE(incremental.registerCloud(scan(j))) << j;
    poses.push_back(incremental.getAbsoluteTransform().cast<double>());
  }
  const std::string cmd = kTools + "/pwclo_odometry --method pwclo --dataset " + dir_->file("synth") +
                          " --sequence 00 --guess identity --threads 2 --quiet --out " + dir_->file("odo");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto tool = pcl_pwclo::readPosesTum(dir_->file("odo/00.tum"));
  ASSERT_EQ(tool.size(), kFrames);
  for (std::size_t j = 0; j < kFrames; ++j) {
    EXPECT_LT((poses[j] - tool[j]).cwiseAbs().maxCoeff(), 1e-4) << "frame " << j;
    // The model's per-pair accuracy (test_registration_model's tolerance, 0.10 m a pair).
    EXPECT_LT(translationError(poses[j], pcl_pwclo::relative(truth(0), truth(j))), 0.10 * double(j) + 1e-9) << j;
  }
}

TEST_F(PclPipelines, MetaRegistrationFollowsTheGroundTruth) {
  pcl::registration::MetaRegistration<Point> meta;
  auto reg = pcl::make_shared<PWCLO>();
  reg->setNumThreads(2);
  meta.setRegistration(reg);
  std::size_t points = 0;
  for (std::size_t j = 0; j < kFrames; ++j) {
    const auto cloud = scan(j);
    points += cloud->size();
    ASSERT_TRUE(meta.registerCloud(cloud)) << j;
    const pcl_pwclo::SE3 pose = meta.getAbsoluteTransform().cast<double>();
    EXPECT_LT(translationError(pose, pcl_pwclo::relative(truth(0), truth(j))), 0.10 * double(j) + 1e-9) << j;
  }
  EXPECT_EQ(meta.getMetaCloud()->size(), points);  // every scan joined the map
}

TEST_F(PclPipelines, ExampleWritesBothTrajectories) {
  const std::string cmd = kTools + "/examples/pcl_pipelines " + dir_->file("synth/sequences/00/velodyne") + " " +
                          dir_->file("pipe") + " 4 > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_EQ(pcl_pwclo::readPosesKitti(dir_->file("pipe_incremental.txt")).size(), 4u);
  EXPECT_EQ(pcl_pwclo::readPosesKitti(dir_->file("pipe_meta.txt")).size(), 4u);
}
