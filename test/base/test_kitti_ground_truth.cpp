// The real KITTI ground truth (data/kitti_gt_poses): counts, path lengths, relative poses.
#include <gtest/gtest.h>

#include <cstdio>

#include "pcl_pwclo/dataset/kitti.h"
#include "test_util.h"

using namespace pcl_pwclo;

namespace {
std::string gtPath(int seq) {
  char name[16];
  std::snprintf(name, sizeof name, "%02d.txt", seq);
  return pcl_pwclo::test_util::dataDir() + "/kitti_gt_poses/" + name;
}
}  // namespace

TEST(KittiGroundTruth, LoadsAll23201Poses) {
  const std::size_t expected[11] = {4541, 1101, 4661, 801, 271, 2761, 1101, 1101, 4071, 1591, 1201};
  std::size_t total = 0;
  for (int s = 0; s <= 10; ++s) {
    const auto poses = readPosesKitti(gtPath(s));
    EXPECT_EQ(poses.size(), expected[s]) << "sequence " << s;
    total += poses.size();
  }
  EXPECT_EQ(total, 23201u);
}

TEST(KittiGroundTruth, PathLengths) {
  EXPECT_NEAR(pathLength(readPosesKitti(gtPath(0))), 3724.2, 0.1);
  EXPECT_NEAR(pathLength(readPosesKitti(gtPath(4))), 393.6, 0.1);
  EXPECT_NEAR(pathLength(readPosesKitti(gtPath(10))), 919.5, 0.1);
}

TEST(KittiGroundTruth, RelativePosesRecomposeTheTrajectory) {
  const SE3 Tr = kittiSequence00Calibration().Tr;
  for (int s : {0, 4, 7, 10}) {
    const auto poses = readPosesKitti(gtPath(s));
    // In the LiDAR frame, as the network sees it: P_j = P_{j-1} * T_j with T_j = P_{j-1}^-1 P_j.
    std::vector<SE3> lidar;
    for (const auto& P : poses) lidar.push_back(cameraToLidar(P, Tr));
    SE3 acc = lidar[0];
    double worst = 0.0;
    for (std::size_t j = 1; j < lidar.size(); ++j) {
      acc = acc * relative(lidar[j - 1], lidar[j]);
      worst = std::max(worst, (lidarToCamera(acc, Tr) - poses[j]).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 1e-9) << "sequence " << s;
  }
}
