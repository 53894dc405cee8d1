// A downstream user's program through the installed package: PWCLORegistration with the installed
// model recovers the known motion between two scans of a generated sequence (test_registration_model's
// tolerances: 0.10 m, 0.5 deg). Usage: downstream MODEL_FILE DATASET_ROOT (a pwclo_synth sequence 00)
#include <pcl_pwclo/dataset/kitti.h>
#include <pcl_pwclo/io/scan_io.h>
#include <pcl_pwclo/registration.h>
#include <pcl_pwclo/util/geometry.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: downstream MODEL_FILE DATASET_ROOT" << std::endl;
    return 2;
  }
  try {
    const pcl_pwclo::KittiSequence seq(argv[2], "00");
    pcl_pwclo::PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
    reg.setModelPath(argv[1]);
    reg.setInputSource(pcl_pwclo::toCloudXYZ(seq.scan(1)));  // scan j
    reg.setInputTarget(pcl_pwclo::toCloudXYZ(seq.scan(0)));  // scan j-1
    pcl::PointCloud<pcl::PointXYZ> aligned;
    reg.align(aligned);
    const pcl_pwclo::SE3 truth = seq.relativeLidar(1);
    const pcl_pwclo::SE3 E = pcl_pwclo::inverse(truth) * reg.getFinalTransformation().cast<double>();
    const double t_err = E.topRightCorner<3, 1>().norm();
    const double r_err = std::acos(std::clamp(0.5 * (E.topLeftCorner<3, 3>().trace() - 1.0), -1.0, 1.0)) * 180.0 / M_PI;
    std::cout << reg.getClassName() << ": the known motion of " << truth.topRightCorner<3, 1>().norm()
              << " m recovered to " << t_err * 1000.0 << " mm, " << r_err << " deg" << std::endl;
    return reg.hasConverged() && t_err < 0.10 && r_err < 0.5 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "downstream: " << e.what() << std::endl;
    return 1;
  }
}
