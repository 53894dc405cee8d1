// Ego motion: preset speeds, turn rates and stops like KITTI's; following a real KITTI
// trajectory; the sensor 1.73 m above the road.
#include <gtest/gtest.h>

#include <cmath>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/dataset/preprocess.h"
#include "synth/world.h"
#include "synth_world.h"
#include "test_util.h"

namespace synth = pcl_pwclo::synth;
using pcl_pwclo::SE3;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

double yawOf(const SE3& T) {
  return std::atan2(T(1, 0), T(0, 0));
}

struct MotionStats {
  double mean_step = 0.0, max_step = 0.0, max_yaw_deg = 0.0;
  std::size_t standing = 0;
};

MotionStats stats(const std::vector<SE3>& poses) {
  MotionStats s;
  for (std::size_t i = 1; i < poses.size(); ++i) {
    const SE3 rel = poses[i - 1].inverse() * poses[i];
    const double step = rel.block<3, 1>(0, 3).norm();
    s.mean_step += step / static_cast<double>(poses.size() - 1);
    s.max_step = std::max(s.max_step, step);
    s.max_yaw_deg = std::max(s.max_yaw_deg, std::abs(yawOf(rel)) / kDeg);
    if (step < 0.01) ++s.standing;
  }
  return s;
}

}  // namespace

TEST(SynthMotion, PresetSpeedsTurnsAndStopsAreKittiLike) {
  struct Case {
    std::string preset;
    double lo, hi;  // mean metres per frame
  };
  for (const Case& c :
       {Case{"urban", 0.45, 1.1}, Case{"country", 1.0, 1.5}, Case{"highway", 2.0, 3.0}, Case{"parking", 0.1, 0.3}}) {
    const synth::World world(pcl_pwclo::test_util::worldOptions(c.preset, 1500, 3));
    const MotionStats s = stats(world.lidarPoses());
    EXPECT_GE(s.mean_step, c.lo) << c.preset;
    EXPECT_LE(s.mean_step, c.hi) << c.preset;
    EXPECT_LE(s.max_yaw_deg, 4.5) << c.preset;
    const double max_step = c.preset == "highway"   ? 3.1
                            : c.preset == "country" ? 1.6
                            : c.preset == "parking" ? 0.35
                                                    : 1.15;
    EXPECT_LE(s.max_step, max_step) << c.preset;
    if (c.preset == "urban" || c.preset == "parking") {
      EXPECT_GE(s.max_yaw_deg, 1.5);  // corners
      EXPECT_GE(s.standing, 10u);     // a stop of a second or more
    }
  }
}

TEST(SynthMotion, TheSensorStays173MetresAboveTheRoad) {
  const synth::World world(pcl_pwclo::test_util::worldOptions("urban", 200, 4));
  for (std::size_t i = 0; i < world.frames(); ++i) {
    const SE3& T = world.ego().frame(i);
    EXPECT_NEAR(T(2, 3) - world.ground().height(T(0, 3), T(1, 3)), 1.73, 1e-9);
    // Level within the road's slope and the body motion.
    EXPECT_LT(std::acos(std::min(1.0, T(2, 2))), 3.0 * kDeg);
  }
}

TEST(SynthMotion, FollowsAKittiTrajectoryHorizontallyAndInHeading) {
  const std::string file = pcl_pwclo::test_util::dataDir() + "/kitti_gt_poses/07.txt";
  synth::WorldOptions o = pcl_pwclo::test_util::worldOptions("urban", 300, 1);
  o.trajectory_file = file;
  o.trajectory_start = 100;
  const synth::World world(o);
  ASSERT_EQ(world.frames(), 300u);
  const std::vector<SE3> expected = synth::readTrajectoryLidar(file, 100, 300);
  const std::vector<SE3> got = world.lidarPoses();
  // The given poses, converted with Tr, relative to the first kept one.
  const auto cam = pcl_pwclo::readPosesKitti(file);
  const SE3 Tr = pcl_pwclo::kittiSequence00Calibration().Tr;
  EXPECT_TRUE(expected[7].isApprox(
      pcl_pwclo::relative(pcl_pwclo::cameraToLidar(cam[100], Tr), pcl_pwclo::cameraToLidar(cam[107], Tr)), 1e-6));
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    // The world's horizontal plane is the first kept LiDAR frame's x-y plane; heights, pitch and
    // roll follow the synthetic road, the path and the heading are the file's.
    const SE3& g = world.ego().frame(i);
    EXPECT_NEAR(g(0, 3), expected[i](0, 3), 1e-9) << i;
    EXPECT_NEAR(g(1, 3), expected[i](1, 3), 1e-9) << i;
    EXPECT_NEAR(std::remainder(yawOf(g) - yawOf(expected[i]), 2.0 * 3.14159265358979323846), 0.0, 1e-9) << i;
  }
}

TEST(SynthMotion, AFullLengthKittiTrajectoryWorks) {
  synth::WorldOptions o = pcl_pwclo::test_util::worldOptions("urban", 0, 1);
  o.trajectory_file = pcl_pwclo::test_util::dataDir() + "/kitti_gt_poses/00.txt";
  const synth::World world(o);
  ASSERT_EQ(world.frames(), 4541u);
  for (std::size_t i : {2000u, 4540u}) {
    const synth::ScanOutput out = world.scan(i);
    EXPECT_GE(out.scan.rows(), 90000) << i;
    EXPECT_GE(pcl_pwclo::validPointIndices(out.scan, {}).size(), 15000u) << i;
  }
}
