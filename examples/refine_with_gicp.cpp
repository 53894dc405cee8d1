// The network's result as the initial guess of pcl::GeneralizedIterativeClosestPoint (the network
// alone, Refinement::kNone, then PCL's GICP by hand; PWCLORegistration's default already refines
// with this project's own GICP).
//   refine_with_gicp SOURCE TARGET [MODEL]
#include <pcl/filters/voxel_grid.h>
#include <pcl/registration/gicp.h>

#include <iostream>

#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/registration.h"

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: refine_with_gicp SOURCE TARGET [MODEL]\n";
    return 2;
  }
  try {
    Cloud::Ptr source = pcl_pwclo::loadCloudXYZ(argv[1]),
               target = pcl_pwclo::loadCloudXYZ(argv[2]);  // or pcl::io::loadPCDFile
    // 1. PWCLO-Net: a coarse, robust estimate.
    pcl_pwclo::PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> net;
    if (argc > 3) net.setModelPath(argv[3]);
    net.setRefinement(pcl_pwclo::Refinement::kNone);
    net.setInputSource(source);
    net.setInputTarget(target);
    Cloud tmp;
    net.align(tmp);
    // 2. GICP from there, on voxel-downsampled clouds.
    Cloud::Ptr src_ds(new Cloud), tgt_ds(new Cloud);
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setLeafSize(0.25f, 0.25f, 0.25f);
    grid.setInputCloud(source);
    grid.filter(*src_ds);
    grid.setInputCloud(target);
    grid.filter(*tgt_ds);
    pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
    gicp.setMaxCorrespondenceDistance(1.0);
    gicp.setInputSource(src_ds);
    gicp.setInputTarget(tgt_ds);
    gicp.align(tmp, net.getFinalTransformation());
    std::cout << "PWCLO-Net:\n"
              << net.getFinalTransformation() << "\nrefined by GICP (converged " << gicp.hasConverged() << "):\n"
              << gicp.getFinalTransformation() << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "refine_with_gicp: " << e.what() << std::endl;
    return 1;
  }
}
