// Writes a KITTI-layout sequence of a static world seen from given sensor poses (tests only).
#pragma once

#include <string>
#include <vector>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/dataset/preprocess.h"

namespace pcl_pwclo::test_util {

/// ROOT/sequences/SEQ/velodyne/*.bin (the world points in each sensor frame), calib.txt (KITTI 00's)
/// and, when `with_gt`, ROOT/poses/SEQ.txt (camera frame).
inline void writeWorldDataset(const std::string& root, const std::string& seq, const pcl_pwclo::Points& world,
                              const std::vector<pcl_pwclo::SE3>& lidar_poses, bool with_gt = true) {
  const pcl_pwclo::Calibration calib = pcl_pwclo::kittiSequence00Calibration();
  std::vector<pcl_pwclo::SE3> cam;
  for (std::size_t j = 0; j < lidar_poses.size(); ++j) {
    pcl_pwclo::Points local = world;
    pcl_pwclo::transformPoints(local, pcl_pwclo::inverse(lidar_poses[j]));
    pcl_pwclo::Scan s(local.rows(), 4);
    s.leftCols<3>() = local;
    s.col(3).setConstant(0.5f);
    pcl_pwclo::writeVelodyneBin(pcl_pwclo::kittiScanPath(root, seq, j), s);
    cam.push_back(pcl_pwclo::lidarToCamera(lidar_poses[j], calib.Tr));
  }
  pcl_pwclo::writeCalibration(root + "/sequences/" + seq + "/calib.txt", calib);
  if (with_gt) pcl_pwclo::writePosesKitti(root + "/poses/" + seq + ".txt", cam);
}

}  // namespace pcl_pwclo::test_util
