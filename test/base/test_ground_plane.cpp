// The road-plane fit and the level ground cut (PreprocessOptions::level_ground_cut; docs/network.md,
// "Level ground cut"), against planes and points built with known slopes.
#include <gtest/gtest.h>

#include <cmath>

#include "pcl_pwclo/dataset/ground_plane.h"
#include "pcl_pwclo/dataset/preprocess.h"
#include "pcl_pwclo/util/random.h"

using namespace pcl_pwclo;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// A road z = a x + b y + c sampled on a disc of `radius` metres (`road` points), with `objects`
/// points of walls and cars 0.8-4 m above it and `curbs` points 0.2-0.4 m above it (outliers of
/// the fit).
Scan roadScan(double a, double b, double c, int road, int objects, int curbs, std::uint64_t seed,
              double radius = 25.0) {
  Rng rng(seed);
  Scan s(road + objects + curbs, 4);
  auto put = [&](Eigen::Index i, double lo, double hi) {
    const double r = radius * std::sqrt(rng.uniform()), phi = rng.uniform(0.0, 2.0 * 3.14159265358979323846);
    const double x = r * std::cos(phi), y = r * std::sin(phi);
    s.row(i) << float(x), float(y), float(a * x + b * y + c + rng.uniform(lo, hi)), 0.5f;
  };
  Eigen::Index i = 0;
  for (int k = 0; k < road; ++k) put(i++, 0.0, 0.0);
  for (int k = 0; k < objects; ++k) put(i++, 0.8, 4.0);
  for (int k = 0; k < curbs; ++k) put(i++, 0.2, 0.4);
  return s;
}
}  // namespace

// A road tilted by 1 deg of pitch and 0.5 deg of roll under a sensor 1.73 m up: the fit recovers the
// slopes and the height to float precision, the curbs and objects left out by the inlier band.
TEST(GroundPlane, RecoversTheSlopesOfATiltedRoadThroughCurbsAndObjects) {
  const double a = std::tan(1.0 * kDeg), b = std::tan(-0.5 * kDeg), c = -1.73;
  const Scan scan = roadScan(a, b, c, 20000, 8000, 1500, 7);
  const GroundPlane p = fitGroundPlane(scan, PreprocessOptions{});
  ASSERT_TRUE(p.fitted);
  EXPECT_NEAR(p.slope_x, a, 2e-6);
  EXPECT_NEAR(p.slope_y, b, 2e-6);
  EXPECT_NEAR(p.height, c, 2e-5);
  // Only the road is within the band at the end (a curb point lies 0.2 m or more above it); the
  // road points below the cut plane: those with a x + b y + c < -1.18, i.e. all within 25 m here.
  EXPECT_EQ(p.inliers, 20000u);
}

// The level cut keeps what lies 0.55 m or more above the tilted road; the paper's cut (level in
// the sensor frame) keeps and drops by the sensor's z, whatever the road does.
TEST(GroundPlane, LevelCutFollowsTheRoadThePapersCutTheSensor) {
  const double a = std::tan(2.0 * kDeg), c = -1.73;
  Scan scan = roadScan(a, 0.0, c, 5000, 0, 0, 3);
  const Eigen::Index road = scan.rows();
  scan.conservativeResize(road + 2, 4);
  // Two points 0.60 m above the road: 20 m ahead, where the road is 0.70 m higher (z = -0.43), and
  // 20 m behind, where it is 0.70 m lower (z = -1.83, under the paper's cut at -1.18).
  scan.row(road) << 20.0f, 0.0f, float(20.0 * a + c + 0.60), 0.5f;
  scan.row(road + 1) << -20.0f, 0.0f, float(-20.0 * a + c + 0.60), 0.5f;
  PreprocessOptions o;
  const auto paper = validPointIndices(scan, o);
  o.level_ground_cut = true;
  const auto level = validPointIndices(scan, o);
  // Level: exactly the two points 0.60 m above the road (0.55 m is the clearance).
  ASSERT_EQ(level.size(), 2u);
  EXPECT_EQ(level[0], std::uint32_t(road));
  EXPECT_EQ(level[1], std::uint32_t(road + 1));
  // Paper's cut: the point behind is under z = -1.18 and dropped, and the road ahead beyond
  // (1.73 - 1.18) / tan(2 deg) = 15.7 m is kept as if it were scenery.
  std::size_t road_kept = 0;
  bool behind_kept = false;
  for (const auto i : paper) {
    if (i < std::uint32_t(road)) ++road_kept;
    if (i == std::uint32_t(road + 1)) behind_kept = true;
  }
  EXPECT_FALSE(behind_kept);
  EXPECT_GT(road_kept, 500u);
}

// Too steep (15 deg, on a 2.5 m disc so that all of it lies in the fit's band under the cut) or
// too few low points: no fit, and the level cut is the paper's.
TEST(GroundPlane, RefusesSteepOrSparseGroundAndFallsBackToThePapersCut) {
  const Scan steep = roadScan(std::tan(15.0 * kDeg), 0.0, -1.93, 5000, 0, 0, 5, 2.5);
  const GroundPlane p = fitGroundPlane(steep, PreprocessOptions{});
  EXPECT_FALSE(p.fitted);
  EXPECT_EQ(p.slope_x, 0.0);
  EXPECT_EQ(p.slope_y, 0.0);
  PreprocessOptions o;
  const auto paper = validPointIndices(steep, o);
  o.level_ground_cut = true;
  EXPECT_EQ(validPointIndices(steep, o), paper);

  const Scan sparse = roadScan(0.01, 0.0, -1.73, int(kGroundMinInliers) - 1, 3000, 0, 9);
  EXPECT_FALSE(fitGroundPlane(sparse, PreprocessOptions{}).fitted);
}

// alignToGround takes pitch, roll and height from the roads and keeps the rest: an estimate that is
// off by 0.3 deg of tilt, 0.2 deg of yaw and 0.1 m of height comes out with the source's road
// exactly on the target's, the yaw error and the translation along the road kept; without a
// fitted plane, unchanged.
TEST(GroundPlane, AlignToGroundCorrectsTiltAndHeightOnlyAndNeedsBothPlanes) {
  GroundPlane source;
  source.slope_x = std::tan(0.8 * kDeg);
  source.slope_y = std::tan(-0.6 * kDeg);
  source.height = -1.73;
  source.fitted = true;
  const Mat3 R_true = Eigen::AngleAxisd(3.0 * kDeg, Vec3::UnitZ()).toRotationMatrix() *
                      Eigen::AngleAxisd(0.4 * kDeg, Vec3::UnitY()).toRotationMatrix();
  const Vec3 n_target = R_true * source.normal();
  GroundPlane target;
  target.slope_x = -n_target.x() / n_target.z();
  target.slope_y = -n_target.y() / n_target.z();
  const Vec3 t_true(1.2, -0.1, 0.05);
  // The source's road mapped by the true motion: n_t . q = d_s + n_t . t_true for its points q.
  target.height = (source.height * source.normal().z() + n_target.dot(t_true)) / n_target.z();
  target.fitted = true;
  ASSERT_LT((target.normal() - n_target).norm(), 1e-12);

  const Vec3 t = t_true + Vec3(0.02, 0.03, 0.1);
  const Mat3 R_err = Eigen::AngleAxisd(0.2 * kDeg, n_target).toRotationMatrix() *
                     Eigen::AngleAxisd(0.3 * kDeg, Vec3(1.0, 1.0, 0.0).normalized()).toRotationMatrix();
  const SE3 estimate = makeSE3(Mat3(R_err * R_true), t);
  const SE3 out = alignToGround(estimate, source, target);
  EXPECT_LT((out.topLeftCorner<3, 3>() * source.normal() - n_target).norm(), 1e-12);
  // Height: the translation's error along the normal is gone, the one along the road kept.
  const Vec3 t_error = Vec3(out.topRightCorner<3, 1>()) - t_true;
  EXPECT_NEAR(t_error.dot(n_target), 0.0, 1e-12);
  const Vec3 along = (t - t_true) - (t - t_true).dot(n_target) * n_target;
  EXPECT_LT((t_error - along).norm(), 1e-12);
  // Every source road point lands on the target road.
  const Vec3 p(10.0, -4.0, source.slope_x * 10.0 + source.slope_y * -4.0 + source.height);
  const Vec3 q = out.topLeftCorner<3, 3>() * p + out.topRightCorner<3, 1>();
  EXPECT_NEAR(q.z(), target.slope_x * q.x() + target.slope_y * q.y() + target.height, 1e-12);
  // What is left is a rotation about the road normal: the yaw error, to second order in the tilt.
  const Vec3 left = rotationVector(out.topLeftCorner<3, 3>() * R_true.transpose());
  EXPECT_NEAR(left.dot(n_target) / kDeg, 0.2, 1e-3);
  EXPECT_LT(left.cross(n_target).norm() / kDeg, 1e-9);
  EXPECT_LT(orthonormalityError(out.topLeftCorner<3, 3>()), 1e-12);

  GroundPlane unfitted = target;
  unfitted.fitted = false;
  EXPECT_EQ(alignToGround(estimate, source, unfitted), estimate);
  EXPECT_EQ(alignToGround(estimate, unfitted, target), estimate);
}
