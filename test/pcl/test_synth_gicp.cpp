// A geometry check of the generator with PCL: GICP between consecutive scans of a static
// synthetic street recovers the ground-truth relative motion (poses <-> scans <-> frames agree),
// and on noise-free scans of hilly country it recovers each pair's pitch and roll to a few
// thousandths of a degree: the scans and poses/NN.txt agree in pitch and roll too (issue 16, item 5).
#include <gtest/gtest.h>

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "synth/world.h"
#include "synth_world.h"
#include "test_util.h"

namespace synth = pcl_pwclo::synth;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

/// The scan's points within 50 m, on a voxel grid.
Cloud::Ptr downsampled(const pcl_pwclo::Scan& scan, float voxel_m = 0.25f) {
  Cloud::Ptr cloud(new Cloud);
  for (Eigen::Index i = 0; i < scan.rows(); ++i) {
    if (std::hypot(scan(i, 0), scan(i, 1)) < 50.0f) cloud->push_back(pcl::PointXYZ(scan(i, 0), scan(i, 1), scan(i, 2)));
  }
  Cloud::Ptr out(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(voxel_m, voxel_m, voxel_m);
  grid.filter(*out);
  return out;
}

constexpr double kDeg = 180.0 / 3.14159265358979323846;

/// A rotation as a rotation vector in degrees (sensor frame: x roll, y pitch, z yaw).
Eigen::Vector3d rotationVectorDeg(const pcl_pwclo::SE3& T) {
  return Eigen::Vector3d(pcl_pwclo::rotationVector(T.topLeftCorner<3, 3>()) * kDeg);
}

/// GICP of scan j onto scan j-1 (0.1 m voxels, run to convergence) from the true translation
/// `gt` and no rotation: the rotation it finds, as a rotation vector in degrees.
Eigen::Vector3d rotationFoundByGicp(const pcl_pwclo::synth::World& world, std::size_t j, const pcl_pwclo::SE3& gt) {
  pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
  gicp.setInputSource(downsampled(world.scan(j).scan, 0.1f));
  gicp.setInputTarget(downsampled(world.scan(j - 1).scan, 0.1f));
  gicp.setMaxCorrespondenceDistance(0.5);
  gicp.setMaximumIterations(100);
  gicp.setTransformationEpsilon(1e-10);
  Eigen::Matrix4f guess = Eigen::Matrix4f::Identity();
  guess.topRightCorner<3, 1>() = gt.topRightCorner<3, 1>().cast<float>();
  Cloud aligned;
  gicp.align(aligned, guess);
  EXPECT_TRUE(gicp.hasConverged()) << "pair " << j;
  return rotationVectorDeg(gicp.getFinalTransformation().cast<double>());
}

/// A world without moving objects.
synth::WorldOptions staticWorld(const std::string& preset, std::size_t frames, std::uint64_t seed) {
  synth::WorldOptions o = pcl_pwclo::test_util::worldOptions(preset, frames, seed);
  o.moving_objects = false;
  return o;
}

}  // namespace

TEST(SynthGicp, ConsecutiveStaticScansRegisterToTheGroundTruth) {
  const synth::World world(staticWorld("urban", 8, 12));
  const std::vector<pcl_pwclo::SE3> poses = world.lidarPoses();
  for (std::size_t j : {2u, 5u, 7u}) {
    const pcl_pwclo::SE3 gt = pcl_pwclo::relative(poses[j - 1], poses[j]);  // maps scan j into scan j-1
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
    const pcl_pwclo::SE3 T = gicp.getFinalTransformation().cast<double>();
    const pcl_pwclo::SE3 err = pcl_pwclo::inverse(gt) * T;
    std::printf("frame %zu: motion %.3f m, GICP error %.4f m, %.4f deg\n", j, gt.block<3, 1>(0, 3).norm(),
                err.block<3, 1>(0, 3).norm(), pcl_pwclo::rotationAngle(err) * 180.0 / 3.14159265358979323846);
    EXPECT_LT((err.block<3, 1>(0, 3).norm()), 0.03) << "frame " << j;
    EXPECT_LT(pcl_pwclo::rotationAngle(err) * 180.0 / 3.14159265358979323846, 0.1) << "frame " << j;
  }
}

TEST(SynthGicp, NoiseFreeScansGiveBackThePitchAndRollOfTheGroundTruth) {
  // Country roads roll and pitch with the terrain (up to ~0.2 deg between frames here). No noise,
  // no drop-outs, no elevation jitter, no moving objects: what is left between the scans and the
  // written poses is geometry. GICP starts from the true translation and NO rotation, so pitch
  // and roll are its own findings.
  synth::WorldOptions o = staticWorld("country", 30, 501);
  o.sensor.jitter_deg = 0.0;
  o.sensor.range_noise_m = 0.0;
  o.sensor.dropout = 0.0;
  const synth::World world(o);
  const std::vector<pcl_pwclo::SE3> poses = world.lidarPoses();
  // The four pairs that pitch and roll the most.
  std::vector<std::pair<double, std::size_t>> by_tilt;
  for (std::size_t j = 1; j < poses.size(); ++j) {
    const Eigen::Vector3d r = rotationVectorDeg(pcl_pwclo::relative(poses[j - 1], poses[j]));
    by_tilt.emplace_back(std::hypot(r.x(), r.y()), j);
  }
  std::sort(by_tilt.rbegin(), by_tilt.rend());
  for (std::size_t k = 0; k < 4; ++k) {
    const std::size_t j = by_tilt[k].second;
    const pcl_pwclo::SE3 gt = pcl_pwclo::relative(poses[j - 1], poses[j]);
    const Eigen::Vector3d truth = rotationVectorDeg(gt);
    const Eigen::Vector3d err = rotationFoundByGicp(world, j, gt) - truth;
    std::printf(
        "[ measured ] pair %2zu: true roll %+.4f pitch %+.4f deg, GICP error roll %+.5f pitch %+.5f yaw %+.5f deg\n", j,
        truth.x(), truth.y(), err.x(), err.y(), err.z());
    // Measured (2026-12-16): roll and pitch errors 0.0001-0.0075 deg on these four pairs (pitch
    // 0.19-0.23 deg). Over all 29 pairs (pwclo_odometry --method gicp --voxel 0.1
    // --max-correspondence 0.5 --max-iterations 100), medians 0.005 / 0.004 deg and a slope of the
    // error against the truth of -0.04 to -0.05, the same with 0.05 m voxels and with the default
    // noise: the data agree; the -0.6 once seen came from the registrations, not the ground truth.
    EXPECT_LT(std::abs(err.x()), 0.03) << "roll, pair " << j;
    EXPECT_LT(std::abs(err.y()), 0.03) << "pitch, pair " << j;
    // Most of each tilt is recovered, not a fraction of it.
    if (std::abs(truth.x()) > 0.08) EXPECT_LT(std::abs(err.x()), 0.25 * std::abs(truth.x())) << "roll, pair " << j;
    if (std::abs(truth.y()) > 0.08) EXPECT_LT(std::abs(err.y()), 0.25 * std::abs(truth.y())) << "pitch, pair " << j;
  }
}

TEST(SynthGicp, VibrationIsRenderedIntoTheScans) {
  // pwclo_synth --vibration: each frame's pitch and roll get an independent N(0, sigma) offset,
  // and the scan is cast from that pose. The poses' one-pair pitch and roll then spread by about
  // sqrt(2) sigma, and GICP between the noise-free scans (from the true translation, no rotation)
  // finds those tilts: scans and poses agree.
  synth::WorldOptions o = staticWorld("urban", 10, 77);
  o.vibration_deg = 0.5;
  o.sensor.jitter_deg = 0.0;
  o.sensor.range_noise_m = 0.0;
  o.sensor.dropout = 0.0;
  const synth::World world(o);
  const std::vector<pcl_pwclo::SE3> poses = world.lidarPoses();
  double sum2 = 0.0;
  for (std::size_t j = 1; j < poses.size(); ++j) {
    const Eigen::Vector3d r = rotationVectorDeg(pcl_pwclo::relative(poses[j - 1], poses[j]));
    sum2 += r.x() * r.x() + r.y() * r.y();
  }
  const double spread = std::sqrt(sum2 / (2.0 * double(poses.size() - 1)));  // expected ~0.71
  std::printf("[ measured ] one-pair pitch / roll spread %.3f deg (sigma 0.5: sqrt(2) x 0.5 = 0.71)\n", spread);
  EXPECT_GT(spread, 0.4);
  EXPECT_LT(spread, 1.1);
  for (std::size_t j : {3u, 6u, 9u}) {
    const pcl_pwclo::SE3 gt = pcl_pwclo::relative(poses[j - 1], poses[j]);
    const Eigen::Vector3d truth = rotationVectorDeg(gt);
    const Eigen::Vector3d err = rotationFoundByGicp(world, j, gt) - truth;
    std::printf("[ measured ] pair %zu: true roll %+.3f pitch %+.3f deg, GICP error roll %+.4f pitch %+.4f deg\n", j,
                truth.x(), truth.y(), err.x(), err.y());
    EXPECT_LT(std::abs(err.x()), 0.03) << "roll, pair " << j;
    EXPECT_LT(std::abs(err.y()), 0.03) << "pitch, pair " << j;
  }
}
