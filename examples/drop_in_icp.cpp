// An ordinary PCL ICP program in which one line changes to use PWCLO-Net.
//   drop_in_icp SOURCE TARGET     (.pcd, .ply or KITTI .bin scans of one LiDAR, consecutive)
// Prints the transform that maps SOURCE into TARGET's frame.
#include <pcl/registration/icp.h>

#include <iostream>

#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/registration.h"

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: drop_in_icp SOURCE TARGET\n";
    return 2;
  }
  try {
    Cloud::Ptr source = pcl_pwclo::loadCloudXYZ(argv[1]),
               target = pcl_pwclo::loadCloudXYZ(argv[2]);  // or pcl::io::loadPCDFile

    // pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> reg;     // before
    pcl_pwclo::PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;  // after: the one changed line

    reg.setInputSource(source);
    reg.setInputTarget(target);
    Cloud aligned;
    reg.align(aligned);
    std::cout << "converged: " << reg.hasConverged() << "\n" << reg.getFinalTransformation() << std::endl;
    return reg.hasConverged() ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "drop_in_icp: " << e.what() << std::endl;
    return 1;
  }
}
