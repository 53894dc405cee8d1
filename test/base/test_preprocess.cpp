// Preprocessing (crop, ground removal, sampling) and training augmentation
// (docs/spec/network-spec.md §3.3-§3.4).
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "pcl_pwclo/dataset/preprocess.h"
#include "test_util.h"

using namespace pcl_pwclo;

namespace {
// A scan with points everywhere in [-60, 60]^2 x [-2.5, 3]: some in the crop, some ground, some NaN.
Scan mixedScan(Eigen::Index n, std::uint64_t seed) {
  Rng rng(seed);
  Scan s(n, 4);
  for (Eigen::Index i = 0; i < n; ++i) {
    s.row(i) << float(rng.uniform(-60, 60)), float(rng.uniform(-60, 60)), float(rng.uniform(-2.5, 3)),
        float(rng.uniform());
    if (i % 50 == 0) s(i, 1) = NAN;
    if (i % 77 == 0) s(i, 2) = INFINITY;
  }
  return s;
}
}  // namespace

TEST(Preprocess, KeepsOnlyPointsInsideTheCropAndAboveTheGround) {
  const Scan scan = mixedScan(60000, 1);
  PreprocessOptions o;
  Rng rng(3);
  const auto r = preprocess(scan, o, rng);
  ASSERT_EQ(r.points.rows(), 8192);
  EXPECT_FALSE(r.with_replacement);
  // Brute-force count of valid points.
  std::size_t expected_valid = 0;
  for (Eigen::Index i = 0; i < scan.rows(); ++i) {
    const auto p = scan.row(i);
    if (std::isfinite(p(0)) && std::isfinite(p(1)) && std::isfinite(p(2)) && std::abs(p(0)) < 30 &&
        std::abs(p(1)) < 30 && p(2) >= -1.18f)
      ++expected_valid;
  }
  EXPECT_EQ(r.valid_count, expected_valid);
  std::set<std::tuple<float, float, float>> unique;
  for (Eigen::Index i = 0; i < r.points.rows(); ++i) {
    const auto p = r.points.row(i);
    ASSERT_TRUE(std::isfinite(p(0)) && std::isfinite(p(1)) && std::isfinite(p(2)));
    ASSERT_LT(std::abs(p(0)), 30.0f);
    ASSERT_LT(std::abs(p(1)), 30.0f);
    ASSERT_GE(p(2), -1.18f);
    unique.insert({p(0), p(1), p(2)});
  }
  EXPECT_EQ(unique.size(), 8192u) << "sampling without replacement must not repeat points";
}

TEST(Preprocess, OptionsAreHonoured) {
  const Scan scan = mixedScan(20000, 2);
  PreprocessOptions o;
  o.crop_x_m = 10;
  o.crop_y_m = 5;
  o.remove_ground = false;
  o.num_points = 100;
  Rng rng(1);
  const auto r = preprocess(scan, o, rng);
  ASSERT_EQ(r.points.rows(), 100);
  bool below = false;
  for (Eigen::Index i = 0; i < r.points.rows(); ++i) {
    EXPECT_LT(std::abs(r.points(i, 0)), 10.0f);
    EXPECT_LT(std::abs(r.points(i, 1)), 5.0f);
    below |= r.points(i, 2) < -1.18f;
  }
  EXPECT_TRUE(below) << "with ground removal off, low points must be kept";
}

TEST(Preprocess, SameSeedSameResultOtherSeedOther) {
  const Scan scan = mixedScan(40000, 3);
  PreprocessOptions o;
  Rng a(10), b(10), c(11);
  const auto ra = preprocess(scan, o, a), rb = preprocess(scan, o, b), rc = preprocess(scan, o, c);
  EXPECT_TRUE((ra.points.array() == rb.points.array()).all());
  EXPECT_FALSE((ra.points.array() == rc.points.array()).all());
}

TEST(Preprocess, FewerPointsThanNSamplesWithReplacementAndWarns) {
  Scan scan(10, 4);
  for (int i = 0; i < 10; ++i) scan.row(i) << float(i), 1.0f, 0.0f, 0.5f;
  PreprocessOptions o;
  o.num_points = 64;
  pcl_pwclo::test_util::WarningCapture warnings;
  Rng rng(1);
  const auto r = preprocess(scan, o, rng, "frame 7");
  ASSERT_EQ(r.points.rows(), 64);
  EXPECT_TRUE(r.with_replacement);
  EXPECT_EQ(r.valid_count, 10u);
  ASSERT_EQ(warnings.messages.size(), 1u);
  EXPECT_NE(warnings.messages[0].find("frame 7: only 10 points"), std::string::npos) << warnings.messages[0];
  // Every valid point appears at least once.
  std::set<float> xs;
  for (Eigen::Index i = 0; i < r.points.rows(); ++i) xs.insert(r.points(i, 0));
  EXPECT_EQ(xs.size(), 10u);
}

TEST(Preprocess, EmptyOrAllNaNScanIsAClearError) {
  PreprocessOptions o;
  Rng rng(1);
  EXPECT_PWCLO_ERROR(preprocess(Scan(0, 4), o, rng, "empty.bin"), "empty.bin: no usable point");
  Scan nan(5, 4);
  nan.setConstant(NAN);
  EXPECT_PWCLO_ERROR(preprocess(nan, o, rng, "nan.bin"), "nan.bin: no usable point (5 points");
  o.num_points = 0;
  EXPECT_PWCLO_ERROR(preprocess(mixedScan(10, 1), o, rng), "num_points must be positive");
}

TEST(Augmentation, StaysWithinTheClipsInSensorAxes) {
  AugmentationOptions o;
  Rng rng(5);
  constexpr double kQuarterPi = 0.78539816339744830962;
  double max_yaw = 0, sum_yaw2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const SE3 T = sampleAugmentation(o, rng);
    const Vec3 t = T.topRightCorner<3, 1>();
    // Sensor x = camera z (forward, clip 1.0), sensor y = -camera x (clip 0.2), sensor z = -camera y (clip 0.15).
    ASSERT_LE(std::abs(t.x()), 1.0 + 1e-12);
    ASSERT_LE(std::abs(t.y()), 0.2 + 1e-12);
    ASSERT_LE(std::abs(t.z()), 0.15 + 1e-12);
    ASSERT_NEAR((T.topLeftCorner<3, 3>().determinant()), 1.0, 1e-12);
    // The heading change (about the sensor's vertical z) is the yaw draw.
    const double yaw = std::atan2(T(1, 0), T(0, 0));
    max_yaw = std::max(max_yaw, std::abs(yaw));
    sum_yaw2 += yaw * yaw;
  }
  EXPECT_LE(max_yaw, 0.1 * kQuarterPi + 0.03);  // clip +-4.5 deg (plus coupling of the small pitch/roll)
  EXPECT_NEAR(std::sqrt(sum_yaw2 / n), 0.05 * kQuarterPi, 0.004);  // sigma 2.25 deg (slightly clipped)
}

TEST(Augmentation, NewGroundTruthMapsAugmentedPC1OntoPC2) {
  Rng rng(9);
  Points pc1(200, 3);
  for (Eigen::Index i = 0; i < pc1.rows(); ++i)
    pc1.row(i) << float(rng.uniform(-20, 20)), float(rng.uniform(-20, 20)), float(rng.uniform(-1, 2));
  const SE3 T_gt = makeSE3(quatFromAxisAngle(Vec3(0.1, 0.2, 1.0), 0.05), Vec3(1.0, 0.1, 0.02));
  Points pc2 = pc1;
  transformPoints(pc2, T_gt);  // pc2 = T_gt pc1: PC1 warped into PC2's frame
  Points aug = pc1;
  const SE3 T_aug = sampleAugmentation(AugmentationOptions{}, rng);
  const SE3 T_new = augmentPair(aug, T_gt, T_aug);
  Points warped = aug;
  transformPoints(warped, T_new);
  EXPECT_LT((warped - pc2).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_GT((aug - pc1).cwiseAbs().maxCoeff(), 1e-3) << "augmentation must move PC1";
}
