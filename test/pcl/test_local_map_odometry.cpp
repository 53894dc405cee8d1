// LocalMapOdometry with the shipped model on generated urban scans: a known trajectory recovered
// in a static world, what the embedding mask marks as moving kept out of the map, and bad options.
#include <gtest/gtest.h>

#include "pcl_pwclo/dataset/labels.h"
#include "pcl_pwclo/geometric/kd_tree.h"
#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/local_map_odometry.h"
#include "pcl_pwclo/util/error.h"
#include "synth_world.h"
#include "test_util.h"

using namespace pcl_pwclo;

namespace {

struct Drive {
  std::vector<pcl_pwclo::synth::ScanOutput> scans;
  std::vector<pcl_pwclo::SE3> poses;  // the sensor's, in the first scan's frame
};

Drive drive(std::size_t frames, bool moving, std::uint64_t seed) {
  auto o = pcl_pwclo::test_util::worldOptions("urban", frames, seed);
  o.moving_objects = moving;
  const pcl_pwclo::synth::World world(o);
  Drive d;
  const auto lidar = world.lidarPoses();
  for (std::size_t j = 0; j < frames; ++j) {
    d.scans.push_back(world.scan(j));
    d.poses.push_back(pcl_pwclo::inverse(lidar[0]) * lidar[j]);
  }
  return d;
}

double translationError(const Eigen::Matrix4f& a, const pcl_pwclo::SE3& b) {
  return (a.cast<double>().topRightCorner<3, 1>() - b.topRightCorner<3, 1>()).norm();
}

}  // namespace

// 12 frames of a static urban world (about 11 m): the last pose within a few centimetres.
TEST(LocalMapOdometry, RecoversAKnownTrajectoryInAStaticWorld) {
  const Drive d = drive(12, false, 81);
  LocalMapOdometry odometry;
  EXPECT_TRUE(odometry.registerScan(toCloudXYZ(d.scans[0].scan)).isIdentity());
  double worst = 0.0;
  for (std::size_t j = 1; j < d.scans.size(); ++j) {
    const Eigen::Matrix4f pose = odometry.registerScan(toCloudXYZ(d.scans[j].scan));
    EXPECT_TRUE(odometry.hasConverged()) << j;
    worst = std::max(worst, translationError(pose, d.poses[j]));
  }
  std::printf("[ measured ] worst pose error over 11 frames: %.4f m\n", worst);
  EXPECT_LT(worst, 0.05);
  EXPECT_EQ(odometry.getCoarseDistance(), 1.0) << "off by default: the coarse pass's distance";
  EXPECT_EQ(odometry.getMap()->size(), odometry.getMapSize());
  EXPECT_GT(odometry.getMapSize(), 1000u);
  odometry.reset();
  EXPECT_EQ(odometry.getMapSize(), 0u);
  EXPECT_TRUE(odometry.registerScan(toCloudXYZ(d.scans[3].scan)).isIdentity()) << "a new sequence";
}

// Moving cars and cyclists: with the insertion weight 0.5 the map holds fewer points near them
// than with every point inserted (weight 0).
TEST(LocalMapOdometry, TheMaskKeepsMovingObjectsOutOfTheMap) {
  const Drive d = drive(8, true, 82);
  auto movingNearMap = [&](float insert_weight) {
    LocalMapOdometry odometry;
    odometry.setInsertWeight(insert_weight);
    for (const auto& s : d.scans) odometry.registerScan(toCloudXYZ(s.scan));
    // The moving points of every scan, placed by the true poses.
    std::vector<Eigen::Vector3f> moving;
    for (std::size_t j = 0; j < d.scans.size(); ++j) {
      for (Eigen::Index i = 0; i < d.scans[j].scan.rows(); ++i) {
        if (!pcl_pwclo::isMovingLabel(d.scans[j].labels[std::size_t(i)])) continue;
        moving.push_back((d.poses[j] * d.scans[j].scan.row(i).head<3>().transpose().cast<double>().homogeneous())
                             .head<3>()
                             .cast<float>());
      }
    }
    pcl_pwclo::Points pts(Eigen::Index(moving.size()), 3);
    for (std::size_t k = 0; k < moving.size(); ++k) pts.row(Eigen::Index(k)) = moving[k].transpose();
    const pcl_pwclo::geometric::KdTree tree(std::move(pts));
    std::size_t near = 0;
    for (const auto& p : *odometry.getMap()) {
      float d2 = 0.f;
      near += tree.nearest(p.data, 0.2f, d2) >= 0 ? 1 : 0;
    }
    return near;
  };
  const std::size_t all = movingNearMap(0.0f), gated = movingNearMap(0.5f);
  std::printf("[ measured ] map points on moving objects: %zu inserting all, %zu gated at 0.5\n", all, gated);
  EXPECT_GT(all, 50u);
  EXPECT_LT(double(gated), 0.6 * double(all)) << "measured 0.26";
}

TEST(LocalMapOdometry, BadOptions) {
  LocalMapOdometry odometry;
  EXPECT_PWCLO_ERROR(odometry.setInsertWeight(1.5f), "insertion weight must be in [0, 1], got 1.5");
  RefinementOptions r;
  r.method = Refinement::kPclGICP;
  EXPECT_PWCLO_ERROR(odometry.setRefinementOptions(r), "not pcl-gicp");
  pcl_pwclo::geometric::LocalMapOptions m;
  m.radius_m = -1;
  EXPECT_PWCLO_ERROR(odometry.setMapOptions(m), "radius must be > 0 m");
  EXPECT_PWCLO_ERROR(odometry.registerScan(LocalMapOdometry::Cloud::Ptr(new LocalMapOdometry::Cloud)),
                     "the scan is empty");
  // The adaptive threshold's floor follows the refinement's coarse pass; off, it is that pass.
  RefinementOptions wide;
  wide.coarse_max_correspondence_m = 1.5;
  odometry.setRefinementOptions(wide);
  EXPECT_EQ(odometry.getCoarseDistance(), 1.5);
  EXPECT_FALSE(odometry.getAdaptiveThreshold());
}

// The adaptive threshold on: at 10 Hz the corrections move a point 50 m out by decimetres (a few
// tenths of a degree), so the first pass stays near the coarse pass's 1 m (measured 1.22 m), and
// the poses stay as good.
TEST(LocalMapOdometry, TheAdaptiveThresholdFollowsTheCorrections) {
  const Drive d = drive(12, false, 81);
  LocalMapOdometry odometry;
  odometry.setAdaptiveThreshold(true);
  double worst = 0.0;
  for (std::size_t j = 0; j < d.scans.size(); ++j)
    worst = std::max(worst, translationError(odometry.registerScan(toCloudXYZ(d.scans[j].scan)), d.poses[j]));
  std::printf("[ measured ] worst pose error %.4f m, first pass %.2f m\n", worst, odometry.getCoarseDistance());
  EXPECT_LT(worst, 0.05);
  EXPECT_GT(odometry.getCoarseDistance(), 1.0);
  EXPECT_LT(odometry.getCoarseDistance(), 1.5);
  odometry.reset();
  EXPECT_EQ(odometry.getCoarseDistance(), 1.0) << "reset() forgets the corrections";
}
