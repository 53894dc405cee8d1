// Scan-to-scan odometry over a folder of scans with swap reuse (each scan encoded once), writing
// the trajectory in KITTI format (sensor frame) and TUM format.
//   odometry SCAN_FOLDER OUT_PREFIX [MODEL]     -> OUT_PREFIX.txt, OUT_PREFIX.tum
#include <iostream>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/registration.h"

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: odometry SCAN_FOLDER OUT_PREFIX [MODEL]\n";
    return 2;
  }
  try {
    const auto folder = pcl_pwclo::makeScanFolder(argv[1]);
    pcl_pwclo::PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
    if (argc > 3) reg.setModelPath(argv[3]);
    // Recommended for a ground vehicle: pitch, roll and height from the road planes (no road: the
    // network's, with a PCL_WARN).
    reg.setGroundAlignment(true);
    std::vector<pcl_pwclo::SE3> poses{pcl_pwclo::SE3::Identity()};
    std::vector<double> times{0.0};
    for (std::size_t j = 0; j < folder->size(); ++j) {
      Cloud::Ptr cloud = pcl_pwclo::toCloudXYZ(folder->scan(j));
      if (j == 0) {
        reg.setInputTarget(cloud);
        continue;
      }
      reg.setInputSource(cloud);
      Cloud aligned;
      // No guess: unlike ICP, the network needs none, and it is not trained on pre-warped pairs (a
      // constant-velocity guess makes the shipped model diverge at highway speed; docs/benchmarks.md).
      reg.align(aligned);
      const Eigen::Matrix4f T = reg.getFinalTransformation();
      poses.push_back(poses.back() * T.cast<double>());  // P_j = P_{j-1} T
      times.push_back(0.1 * double(j));
      reg.swapSourceAndTarget();  // scan j (already encoded) is the next target
    }
    pcl_pwclo::writePosesKitti(std::string(argv[2]) + ".txt", poses);
    pcl_pwclo::writePosesTum(std::string(argv[2]) + ".tum", poses, times);
    std::cout << poses.size() << " poses, " << reg.getEncodeCount() << " clouds encoded -> " << argv[2]
              << ".txt/.tum\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "odometry: " << e.what() << std::endl;
    return 1;
  }
}
