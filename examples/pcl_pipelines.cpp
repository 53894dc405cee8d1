// PWCLORegistration inside PCL's own pipeline classes, which take any pcl::Registration::Ptr:
//   - pcl::registration::IncrementalRegistration: scan-to-scan odometry in two lines
//     (setRegistration once, registerCloud per scan; getAbsoluteTransform is the pose);
//   - pcl::registration::MetaRegistration: each scan registered against the growing map of the
//     scans before it (the map is in the first scan's frame: keep such runs short, the network
//     crops |x|, |y| < 30 m around the map's origin).
//   pcl_pipelines SCAN_FOLDER OUT_PREFIX [FRAMES] [MODEL]
//     -> OUT_PREFIX_incremental.txt, OUT_PREFIX_meta.txt (KITTI format, sensor frame)
#include <pcl/registration/incremental_registration.h>
#include <pcl/registration/meta_registration.h>

#include <iostream>
#include <string>
#include <vector>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/registration.h"

using Point = pcl::PointXYZ;
using Cloud = pcl::PointCloud<Point>;
using PWCLO = pcl_pwclo::PWCLORegistration<Point, Point>;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: pcl_pipelines SCAN_FOLDER OUT_PREFIX [FRAMES] [MODEL]\n";
    return 2;
  }
  try {
    const auto folder = pcl_pwclo::makeScanFolder(argv[1]);
    const std::size_t frames = argc > 3 ? std::min<std::size_t>(std::stoul(argv[3]), folder->size()) : folder->size();
    auto make = [&] {
      auto reg = pcl::make_shared<PWCLO>();
      if (argc > 4) reg->setModelPath(argv[4]);
      return reg;
    };
    // Scan-to-scan odometry: the two lines are setRegistration and registerCloud.
    pcl::registration::IncrementalRegistration<Point> incremental;
    incremental.setRegistration(make());
    // Scan-to-map.
    pcl::registration::MetaRegistration<Point> meta;
    meta.setRegistration(make());
    std::vector<pcl_pwclo::SE3> poses_incremental, poses_meta;
    for (std::size_t j = 0; j < frames; ++j) {
      const Cloud::Ptr cloud = pcl_pwclo::toCloudXYZ(folder->scan(j));
      if (!incremental.registerCloud(cloud)) throw std::runtime_error("scan " + std::to_string(j) + ": not registered");
      if (!meta.registerCloud(cloud))
        throw std::runtime_error("scan " + std::to_string(j) + ": not registered to the map");
      poses_incremental.push_back(incremental.getAbsoluteTransform().cast<double>());
      poses_meta.push_back(meta.getAbsoluteTransform().cast<double>());
    }
    pcl_pwclo::writePosesKitti(std::string(argv[2]) + "_incremental.txt", poses_incremental);
    pcl_pwclo::writePosesKitti(std::string(argv[2]) + "_meta.txt", poses_meta);
    std::cout << frames << " scans: " << argv[2] << "_incremental.txt (IncrementalRegistration), " << argv[2]
              << "_meta.txt (MetaRegistration, map of " << meta.getMetaCloud()->size() << " points)\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "pcl_pipelines: " << e.what() << std::endl;
    return 1;
  }
}
