// The KITTI metric on hand-computed cases: identity, scale error, constant yaw error, invariance
// to a fixed left transform, the segment search, and the averages.
#include <gtest/gtest.h>

#include <cmath>

#include "pcl_pwclo/metrics/kitti_metric.h"
#include "pcl_pwclo/metrics/trajectory.h"
#include "test_util.h"

using namespace pcl_pwclo;

namespace {

// A straight path along the camera's z axis (forward), `spacing_m` per frame, identity rotations.
std::vector<SE3> straightPath(std::size_t frames, double spacing_m) {
  std::vector<SE3> poses;
  for (std::size_t i = 0; i < frames; ++i) {
    SE3 T = SE3::Identity();
    T(2, 3) = spacing_m * static_cast<double>(i);
    poses.push_back(T);
  }
  return poses;
}

SE3 yaw(double angle_rad) {  // rotation about the camera's y axis (down): a turn of the car
  return makeSE3(quatFromAxisAngle(Vec3::UnitY(), angle_rad), Vec3::Zero());
}

// A curvy path with rotations and height changes, to exercise every matrix entry.
std::vector<SE3> curvyPath(std::size_t frames) {
  std::vector<SE3> poses{SE3::Identity()};
  for (std::size_t i = 1; i < frames; ++i) {
    const double a = 0.02 * std::sin(0.01 * static_cast<double>(i));
    SE3 step = makeSE3(quatFromAxisAngle(Vec3(0.1, 1.0, 0.05).normalized(), a), Vec3(0.05, 0.01, 1.2));
    poses.push_back(poses.back() * step);
  }
  return poses;
}

}  // namespace

TEST(Metrics, IdenticalResultGivesExactlyZero) {
  const auto gt = curvyPath(1500);
  const auto records = segmentErrors(gt, gt);
  ASSERT_FALSE(records.empty());
  for (const auto& r : records) {
    EXPECT_EQ(r.t_err_per_m, 0.0);
    EXPECT_EQ(r.r_err_rad_per_m, 0.0);
  }
  const ErrorMean m = meanOfRecords(records);
  EXPECT_EQ(m.t_rel_pct, 0.0);
  EXPECT_EQ(m.r_rel_deg_per_100m, 0.0);
  EXPECT_EQ(absoluteTrajectoryError(gt, gt), 0.0);
}

TEST(Metrics, OnePercentScaleErrorOnAStraightKilometreGivesOnePercent) {
  // 1 km at 5 cm per frame; the result travels 1 % further in every step.
  const auto gt = straightPath(20001, 0.05);
  const auto result = straightPath(20001, 0.05 * 1.01);
  const auto records = segmentErrors(gt, result);
  ASSERT_FALSE(records.empty());
  const ErrorMean m = meanOfRecords(records);
  // The devkit divides by the nominal L, while the segment runs to the first frame strictly beyond
  // d[f] + L (here at most 5 cm further): 1 % x (travelled / L) exactly, 1.000 % to 3 decimals.
  double expected = 0.0;
  for (const auto& r : records) {
    const double travelled = gt[r.last_frame](2, 3) - gt[r.first_frame](2, 3);
    EXPECT_GT(travelled, r.length_m);
    EXPECT_LE(travelled, r.length_m + 0.05 + 1e-9);
    expected += 1.0 * travelled / r.length_m;
  }
  expected /= static_cast<double>(records.size());
  EXPECT_NEAR(m.t_rel_pct, expected, 1e-9);
  EXPECT_NEAR(m.t_rel_pct, 1.000, 0.0005);
  EXPECT_EQ(m.r_rel_deg_per_100m, 0.0);
}

TEST(Metrics, ConstantYawErrorPerFrameGivesTheClosedFormRotationError) {
  // Ground truth: 1 m per frame straight ahead. Result: the same steps, each with an extra yaw of
  // delta. Segment (f, L) ends at f + L + 1 (the first frame strictly beyond d[f] + L), so its
  // rotation error is delta (L + 1), divided by the nominal L.
  const double delta = 1e-3;
  const std::size_t n = 1200;
  const auto gt = straightPath(n, 1.0);
  std::vector<SE3> result{SE3::Identity()};
  for (std::size_t i = 1; i < n; ++i) result.push_back(result.back() * relative(gt[i - 1], gt[i]) * yaw(delta));

  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t f = 0; f < n; f += 10) {
    for (double L : kittiSegmentLengths()) {
      if (f + static_cast<std::size_t>(L) + 1 > n - 1) continue;
      sum += delta * (L + 1.0) / L;
      ++count;
    }
  }
  const auto records = segmentErrors(gt, result);
  ASSERT_EQ(records.size(), count);
  const ErrorMean m = meanOfRecords(records);
  EXPECT_NEAR(m.r_rel_deg_per_100m, sum / static_cast<double>(count) * 180.0 / M_PI * 100.0, 1e-9);
  for (const auto& r : records) {
    EXPECT_EQ(r.last_frame, r.first_frame + static_cast<std::size_t>(r.length_m) + 1);
    EXPECT_NEAR(r.r_err_rad_per_m, delta * (r.length_m + 1.0) / r.length_m, 1e-12);
  }
}

TEST(Metrics, LeftMultiplyingTheResultChangesNothing) {
  const auto gt = curvyPath(1200);
  std::vector<SE3> result{SE3::Identity()};
  for (std::size_t i = 1; i < gt.size(); ++i) {
    result.push_back(result.back() * relative(gt[i - 1], gt[i]) * yaw(2e-4 * std::cos(0.1 * i)) *
                     makeSE3(Mat3(Mat3::Identity()), Vec3(0.003, -0.001, 0.004)));
  }
  const SE3 M = makeSE3(quatFromAxisAngle(Vec3(1, 2, 3).normalized(), 0.7), Vec3(120.0, -40.0, 7.5));
  std::vector<SE3> moved;
  for (const auto& P : result) moved.push_back(M * P);

  const auto a = segmentErrors(gt, result), b = segmentErrors(gt, moved);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].last_frame, b[k].last_frame);
    EXPECT_NEAR(a[k].t_err_per_m, b[k].t_err_per_m, 1e-12);
    EXPECT_NEAR(a[k].r_err_rad_per_m, b[k].r_err_rad_per_m, 1e-12);
  }
  EXPECT_GT(meanOfRecords(a).t_rel_pct, 0.1);  // the case is not trivially zero
  // ATE aligns rigidly, so it is invariant too.
  EXPECT_NEAR(absoluteTrajectoryError(gt, result), absoluteTrajectoryError(gt, moved), 1e-9);
}

TEST(Metrics, SegmentEndIsTheFirstFrameStrictlyBeyondTheLength) {
  // d = 0, 50, 100, 150, ...: a 100 m segment from frame 0 ends at frame 3 (d = 150 > 100), not 2.
  const auto gt = straightPath(10, 50.0);
  MetricOptions o;
  o.lengths_m = {100.0};
  o.step_frames = 1;
  const auto records = segmentErrors(gt, gt, o);
  ASSERT_EQ(records.size(), 7u);  // f = 0..6 (f = 6 ends at 9)
  EXPECT_EQ(records[0].first_frame, 0u);
  EXPECT_EQ(records[0].last_frame, 3u);
  EXPECT_DOUBLE_EQ(records[0].speed_mps, 100.0 / (0.1 * 4));
}

TEST(Metrics, DistancesAreCumulativeGroundTruthPathLengths) {
  const auto gt = straightPath(5, 2.5);
  const auto d = trajectoryDistances(gt);
  ASSERT_EQ(d.size(), 5u);
  EXPECT_EQ(d[0], 0.0);
  EXPECT_DOUBLE_EQ(d[4], 10.0);
}

TEST(Metrics, PerLengthMeansNeedThreeRecords) {
  std::vector<SegmentRecord> r(3);
  for (auto& x : r) {
    x.length_m = 100.0;
    x.t_err_per_m = 0.01;
    x.r_err_rad_per_m = 1e-4;
  }
  EXPECT_TRUE(meanOfLength(r, 100.0).hasValue());
  EXPECT_NEAR(meanOfLength(r, 100.0).t_rel_pct, 1.0, 1e-12);
  r.pop_back();
  EXPECT_FALSE(meanOfLength(r, 100.0).hasValue());
  EXPECT_TRUE(std::isnan(meanOfLength(r, 100.0).t_rel_pct));
}

TEST(Metrics, MeanOfSequencesAndPooledDiffer) {
  // Sequence A: 1 record of 1 %; sequence B: 3 records of 3 %.
  auto rec = [](double t) {
    SegmentRecord r;
    r.length_m = 100.0;
    r.t_err_per_m = t;
    return r;
  };
  const std::vector<SegmentRecord> a{rec(0.01)}, b{rec(0.03), rec(0.03), rec(0.03)};
  const ErrorMean ma = meanOfRecords(a), mb = meanOfRecords(b);
  const ErrorMean mean = meanOfSequences({ma, mb});
  EXPECT_NEAR(mean.t_rel_pct, 2.0, 1e-12);  // (1 + 3) / 2
  EXPECT_EQ(mean.sequences, 2u);
  std::vector<SegmentRecord> all = a;
  all.insert(all.end(), b.begin(), b.end());
  EXPECT_NEAR(meanOfRecords(all).t_rel_pct, 2.5, 1e-12);  // (1 + 9) / 4
}

TEST(Metrics, SequenceWithoutRecordsHasNoValueAndIsLeftOutOfTheMean) {
  const auto short_gt = straightPath(50, 1.0);  // 49 m: no 100 m segment
  const ErrorMean none = meanOfRecords(segmentErrors(short_gt, short_gt));
  EXPECT_FALSE(none.hasValue());
  EXPECT_TRUE(std::isnan(none.t_rel_pct));
  ErrorMean one;
  one.t_rel_pct = 2.0;
  one.r_rel_deg_per_100m = 0.5;
  one.records = 10;
  one.sequences = 1;
  const ErrorMean mean = meanOfSequences({none, one});
  EXPECT_EQ(mean.sequences, 1u);
  EXPECT_DOUBLE_EQ(mean.t_rel_pct, 2.0);  // not (0 + 2) / 2
  EXPECT_FALSE(meanOfSequences({none}).hasValue());
}

TEST(Metrics, OptionsSayWhenTheyAreNotKittis) {
  MetricOptions o;
  EXPECT_TRUE(o.isKittiStandard());
  EXPECT_EQ(o.describeLengths().find("NOT"), std::string::npos);
  o.lengths_m = {10, 20, 30};
  EXPECT_FALSE(o.isKittiStandard());
  EXPECT_NE(o.describeLengths().find("NOT the KITTI"), std::string::npos);
  EXPECT_NE(o.describeLengths().find("10,20,30 m"), std::string::npos);
  o.lengths_m = {10, 0};
  EXPECT_PWCLO_ERROR(o.validate(), "positive");
  o.lengths_m = {};
  EXPECT_PWCLO_ERROR(o.validate(), "none given");
  o = MetricOptions{};
  o.step_frames = 0;
  EXPECT_PWCLO_ERROR(o.validate(), "step");
}

TEST(Metrics, DifferentFrameCountsAreAnError) {
  const auto gt = straightPath(30, 1.0), result = straightPath(29, 1.0);
  EXPECT_PWCLO_ERROR(segmentErrors(gt, result), "29 poses but the ground truth 30");
  EXPECT_PWCLO_ERROR(absoluteTrajectoryError(gt, result), "29 poses but the ground truth 30");
}

TEST(Metrics, UnitConversions) {
  EXPECT_DOUBLE_EQ(toPercent(0.0123), 1.23);
  EXPECT_NEAR(toDegPer100m(1e-4), 0.572957795, 1e-9);  // rad/m x 180/pi x 100
}

TEST(MetricsTrajectory, AteUndoesARigidMotionButNotAScale) {
  const auto gt = curvyPath(300);
  const SE3 M = makeSE3(quatFromAxisAngle(Vec3::UnitY(), 1.1), Vec3(5.0, 1.0, -3.0));
  std::vector<SE3> moved, scaled;
  for (const auto& P : gt) {
    moved.push_back(M * P);
    SE3 S = P;
    S.topRightCorner<3, 1>() *= 1.01;
    scaled.push_back(S);
  }
  EXPECT_LT(absoluteTrajectoryError(gt, moved), 1e-9);
  EXPECT_GT(absoluteTrajectoryError(gt, scaled), 0.1);  // no scale correction
}

// A result that adds a yaw of +0.01 rad and a roll of -0.002 rad to every pair of a turning path:
// each pair's signed error vector is exactly those (estimate against ground truth), on the
// right axes, whatever the ground truth's own turn.
TEST(MetricsTrajectory, FrameErrorsCarryTheSignedRotationErrorAboutEachAxis) {
  std::vector<SE3> gt{SE3::Identity()};
  const Mat3 turn = Eigen::AngleAxisd(0.03, Vec3::UnitY()).toRotationMatrix();
  for (int i = 1; i < 15; ++i) gt.push_back(gt.back() * makeSE3(turn, Vec3(0, 0, 1.0)));
  const Mat3 err =
      (Eigen::AngleAxisd(0.01, Vec3::UnitY()) * Eigen::AngleAxisd(-0.002, Vec3::UnitZ())).toRotationMatrix();
  const SE3 offset = makeSE3(err, Vec3::Zero());
  std::vector<SE3> result{SE3::Identity()};
  for (std::size_t i = 1; i < gt.size(); ++i) result.push_back(result.back() * relative(gt[i - 1], gt[i]) * offset);
  const auto frames = frameErrors(gt, result);
  EXPECT_EQ(frames[0].relative_r_axis_deg, Vec3::Zero());
  // The rotation vector of Ry(0.01) Rz(-0.002) (nearly (0, 0.01, -0.002) rad: they almost commute).
  const Eigen::AngleAxisd expected(offset.topLeftCorner<3, 3>());
  const Vec3 expected_deg = expected.axis() * expected.angle() * 180.0 / M_PI;
  EXPECT_NEAR(expected_deg.y(), 0.5730, 1e-3);   // 0.01 rad
  EXPECT_NEAR(expected_deg.z(), -0.1146, 1e-3);  // -0.002 rad
  for (std::size_t i = 1; i < frames.size(); ++i) {
    EXPECT_NEAR((frames[i].relative_r_axis_deg - expected_deg).norm(), 0.0, 1e-9) << "pair " << i;
    EXPECT_NEAR(frames[i].relative_r_axis_deg.norm(), frames[i].relative_r_deg, 1e-9);
  }
}

// A result that follows 40 % of each pair's true pitch (about x) plus a constant 0.01 deg: the
// tracking slope is 0.4 whatever the offset, and undefined (NaN) on axes that never turn.
TEST(MetricsTrajectory, RotationTrackingSlopeIsTheFractionOfTheTrueRotationFollowed) {
  std::vector<SE3> gt{SE3::Identity()}, result{SE3::Identity()};
  for (int i = 1; i < 40; ++i) {
    const double a_deg = 0.3 * std::sin(0.7 * i) + 0.05 * std::cos(2.1 * i);
    const double e_deg = 0.4 * a_deg + 0.01;
    gt.push_back(gt.back() *
                 makeSE3(Eigen::AngleAxisd(a_deg * M_PI / 180.0, Vec3::UnitX()).toRotationMatrix(), Vec3(0, 0, 1.0)));
    result.push_back(result.back() * makeSE3(Eigen::AngleAxisd(e_deg * M_PI / 180.0, Vec3::UnitX()).toRotationMatrix(),
                                             Vec3(0, 0, 1.0)));
  }
  const auto frames = frameErrors(gt, result);
  EXPECT_NEAR(frames[5].true_r_axis_deg.x(), 0.3 * std::sin(3.5) + 0.05 * std::cos(10.5), 1e-9);
  const Vec3 k = rotationTrackingSlope(frames);
  EXPECT_NEAR(k.x(), 0.4, 1e-9);
  EXPECT_TRUE(std::isnan(k.y()));
  EXPECT_TRUE(std::isnan(k.z()));
  EXPECT_NEAR(rotationTrackingSlope(frameErrors(gt, gt)).x(), 1.0, 1e-12);
  EXPECT_TRUE(std::isnan(rotationTrackingSlope({frames[0], frames[1]}).x()));  // too few pairs
}

TEST(MetricsTrajectory, FrameErrorsAreTheOneFrameRelativeErrors) {
  const auto gt = straightPath(20, 1.0);
  std::vector<SE3> result{SE3::Identity()};
  for (std::size_t i = 1; i < gt.size(); ++i) result.push_back(result.back() * relative(gt[i - 1], gt[i]) * yaw(0.01));
  const auto frames = frameErrors(gt, result);
  ASSERT_EQ(frames.size(), 20u);
  EXPECT_EQ(frames[0].relative_r_deg, 0.0);
  EXPECT_DOUBLE_EQ(frames[5].distance_m, 5.0);
  for (std::size_t i = 1; i < frames.size(); ++i) EXPECT_NEAR(frames[i].relative_r_deg, 0.01 * 180.0 / M_PI, 1e-9);
}
