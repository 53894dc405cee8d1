// A geometry check of the generator with PCL: GICP between consecutive scans of a static
// synthetic street recovers the ground-truth relative motion (poses <-> scans <-> frames agree).
#include <gtest/gtest.h>

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>

#include <cmath>
#include <cstdio>

#include "pcl_pwclo/core/synth/world.h"
#include "test_util.h"

namespace synth = pwclo::synth;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

/// The scan's points within 50 m, on a 0.25 m voxel grid.
Cloud::Ptr downsampled(const pwclo::Scan& scan) {
  Cloud::Ptr cloud(new Cloud);
  for (Eigen::Index i = 0; i < scan.rows(); ++i) {
    if (std::hypot(scan(i, 0), scan(i, 1)) < 50.0f) cloud->push_back(pcl::PointXYZ(scan(i, 0), scan(i, 1), scan(i, 2)));
  }
  Cloud::Ptr out(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(0.25f, 0.25f, 0.25f);
  grid.filter(*out);
  return out;
}

}  // namespace

TEST(SynthGicp, ConsecutiveStaticScansRegisterToTheGroundTruth) {
  synth::WorldOptions o;
  o.preset = "urban";
  o.frames = 8;
  o.seed = 12;
  o.moving_objects = false;
  const synth::World world(o);
  const std::vector<pwclo::SE3> poses = world.lidarPoses();
  for (std::size_t j : {2u, 5u, 7u}) {
    const pwclo::SE3 gt = pwclo::relative(poses[j - 1], poses[j]);  // maps scan j into scan j-1
    ASSERT_GT((gt.block<3, 1>(0, 3).norm()), 0.3) << "the car must move for the check to mean something";
    pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
    gicp.setInputSource(downsampled(world.scan(j).scan));
    gicp.setInputTarget(downsampled(world.scan(j - 1).scan));
    gicp.setMaxCorrespondenceDistance(2.0);
    gicp.setMaximumIterations(60);
    gicp.setTransformationEpsilon(1e-9);
    Cloud aligned;
    gicp.align(aligned);  // from the identity: ~1 m of motion per frame
    ASSERT_TRUE(gicp.hasConverged());
    const pwclo::SE3 T = gicp.getFinalTransformation().cast<double>();
    const pwclo::SE3 err = pwclo::inverse(gt) * T;
    std::printf("frame %zu: motion %.3f m, GICP error %.4f m, %.4f deg\n", j, gt.block<3, 1>(0, 3).norm(),
                err.block<3, 1>(0, 3).norm(), pwclo::rotationAngle(err) * 180.0 / 3.14159265358979323846);
    EXPECT_LT((err.block<3, 1>(0, 3).norm()), 0.03) << "frame " << j;
    EXPECT_LT(pwclo::rotationAngle(err) * 180.0 / 3.14159265358979323846, 0.1) << "frame " << j;
  }
}
