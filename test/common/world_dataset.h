// Writes a KITTI-layout sequence of a static world seen from given sensor poses (tests only).
#pragma once

#include <string>
#include <vector>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/dataset/preprocess.h"

namespace pwclo_test {

/// ROOT/sequences/SEQ/velodyne/*.bin (the world points in each sensor frame), calib.txt (KITTI 00's)
/// and, when `with_gt`, ROOT/poses/SEQ.txt (camera frame).
inline void writeWorldDataset(const std::string& root, const std::string& seq, const pwclo::Points& world,
                              const std::vector<pwclo::SE3>& lidar_poses, bool with_gt = true) {
  const pwclo::Calibration calib = pwclo::kittiSequence00Calibration();
  std::vector<pwclo::SE3> cam;
  for (std::size_t j = 0; j < lidar_poses.size(); ++j) {
    pwclo::Points local = world;
    pwclo::transformPoints(local, pwclo::inverse(lidar_poses[j]));
    pwclo::Scan s(local.rows(), 4);
    s.leftCols<3>() = local;
    s.col(3).setConstant(0.5f);
    pwclo::writeVelodyneBin(pwclo::kittiScanPath(root, seq, j), s);
    cam.push_back(pwclo::lidarToCamera(lidar_poses[j], calib.Tr));
  }
  pwclo::writeCalibration(root + "/sequences/" + seq + "/calib.txt", calib);
  if (with_gt) pwclo::writePosesKitti(root + "/poses/" + seq + ".txt", cam);
}

}  // namespace pwclo_test
