// Odometry against a local map over a folder of scans: PWCLO-Net's estimate as the prediction,
// this project's mask-weighted GICP against the map of the last scans (no guess needed), writing
// the trajectory in KITTI format (sensor frame).
//   local_map_odometry SCAN_FOLDER OUT_PREFIX [MODEL]     -> OUT_PREFIX.txt
#include <iostream>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/local_map_odometry.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: local_map_odometry SCAN_FOLDER OUT_PREFIX [MODEL]\n";
    return 2;
  }
  try {
    const auto folder = pcl_pwclo::makeScanFolder(argv[1]);
    pcl_pwclo::LocalMapOdometry odometry;
    if (argc > 3) odometry.network().setModelPath(argv[3]);
    std::vector<pcl_pwclo::SE3> poses;
    for (std::size_t j = 0; j < folder->size(); ++j) {
      const Eigen::Matrix4f pose = odometry.registerScan(pcl_pwclo::toCloudXYZ(folder->scan(j)));
      poses.push_back(pose.cast<double>());
    }
    pcl_pwclo::writePosesKitti(std::string(argv[2]) + ".txt", poses);
    std::cout << poses.size() << " poses, " << odometry.getMapSize() << " map points -> " << argv[2] << ".txt\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "local_map_odometry: " << e.what() << std::endl;
    return 1;
  }
}
