// The KITTI metric on the real ground truth (data/kitti_gt_poses): record counts per length, a
// golden perturbed trajectory whose metric was computed independently, the devkit's float32 mode.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/metrics/input.h"
#include "pcl_pwclo/metrics/kitti_metric.h"
#include "test_util.h"

using namespace pcl_pwclo;

namespace {

std::vector<SE3> groundTruth(const std::string& seq) {
  return readPosesKitti(pcl_pwclo::test_util::dataDir() + "/kitti_gt_poses/" + seq + ".txt");
}

std::map<double, std::size_t> countsPerLength(const std::vector<SegmentRecord>& records) {
  std::map<double, std::size_t> counts;
  for (const auto& r : records) ++counts[r.length_m];
  return counts;
}

// test/data/metrics/04_perturbed_seed42.txt: analysis/reference/kitti_ref.py's perturbation (seed 42)
// of the real sequence 04, re-orthonormalised; the numbers below are kitti_ref.py's records() on it
// with a general 4x4 inverse as the devkit's (pure-Python double precision). make_golden.py next to
// the file recreates both and says why each step is there.
const char* kGolden04 = "/metrics/04_perturbed_seed42.txt";

std::string goldenPath() {
  return pcl_pwclo::test_util::dataDir() + "/../test/data" + kGolden04;
}

}  // namespace

TEST(MetricsKitti, RecordsPerLengthOnSequence04) {
  const auto gt = groundTruth("04");  // 393.6 m: only the 100, 200 and 300 m segments exist
  const auto counts = countsPerLength(segmentErrors(gt, gt));
  const std::map<double, std::size_t> expected{{100, 21}, {200, 15}, {300, 7}};
  EXPECT_EQ(counts, expected);
}

TEST(MetricsKitti, RecordsPerLengthOnSequence07) {
  const auto gt = groundTruth("07");  // 694.7 m: up to 600 m
  const auto counts = countsPerLength(segmentErrors(gt, gt));
  const std::map<double, std::size_t> expected{{100, 89}, {200, 79}, {300, 58}, {400, 44}, {500, 30}, {600, 17}};
  EXPECT_EQ(counts, expected);
}

TEST(MetricsKitti, GoldenPerturbedSequence04MatchesTheIndependentReference) {
  const auto gt = groundTruth("04");
  const auto result = readPosesForEvaluation(goldenPath());
  ASSERT_EQ(result.size(), gt.size());
  const auto records = segmentErrors(gt, result);
  const ErrorMean m = meanOfRecords(records);
  // make_golden.py: records 43, t 0.012247183182854851 (fraction), r 6.521753897369495e-05 (rad/m)
  EXPECT_EQ(records.size(), 43u);
  EXPECT_NEAR(m.t_rel_pct, 0.012247183182854851 * 100.0, 1e-10);
  EXPECT_NEAR(m.r_rel_deg_per_100m, 6.521753897369495e-05 * 180.0 / M_PI * 100.0, 1e-10);
}

TEST(MetricsKitti, GoldenPerturbedSequence04WithShortSegments) {
  const auto gt = groundTruth("04");
  const auto result = readPosesForEvaluation(goldenPath());
  MetricOptions o;
  o.lengths_m = {10, 20, 30, 40, 50, 60, 70, 80};
  o.step_frames = 5;
  const auto records = segmentErrors(gt, result, o);
  const ErrorMean m = meanOfRecords(records);
  // make_golden.py, lengths 10..80 step 5: 392 records, t 0.010598668038527359, r 8.069978329108599e-05
  EXPECT_EQ(records.size(), 392u);
  EXPECT_EQ(countsPerLength(records).at(10), 53u);
  EXPECT_EQ(countsPerLength(records).at(80), 45u);
  EXPECT_NEAR(m.t_rel_pct, 0.010598668038527359 * 100.0, 1e-10);
  EXPECT_NEAR(m.r_rel_deg_per_100m, 8.069978329108599e-05 * 180.0 / M_PI * 100.0, 1e-10);
}

// ---- devkit precision ------------------------------------------------------------------------

TEST(MetricsDevkitPrecision, SmallRotationsQuantiseAsFloat32Predicts) {
  // A 100 m segment whose result turns by theta. In float32 the devkit's diagonal entries cos(theta)
  // lie on a grid of 2^-24 below 1, so 0.5 (trace - 1) is 1 - k 2^-24 and the angle acos of it:
  // exactly 0 while 1 - cos(theta) is under half a grid step (theta < ~2.4e-4 rad), and otherwise
  // within ~2 grid steps of d, i.e. |dtheta| <= 2 * 2^-23 / sin(theta).
  const SE3 start = SE3::Identity();
  SE3 end = SE3::Identity();
  end(2, 3) = 100.0;
  const double grid = std::ldexp(1.0, -24);
  for (double theta : {1e-5, 1e-4, 2e-4, 5e-4, 1e-3, 3e-3, 1e-2, 0.1, 0.5}) {
    const SE3 turned = end * makeSE3(quatFromAxisAngle(Vec3::UnitY(), theta), Vec3::Zero());
    const SegmentError d = segmentError(start, end, start, turned, MetricPrecision::kDouble);
    const SegmentError f = segmentError(start, end, start, turned, MetricPrecision::kDevkitFloat32);
    EXPECT_NEAR(d.r_rad, theta, 1e-12 + 1e-9 * theta) << theta;
    if (1.0 - std::cos(theta) < 0.5 * grid) {
      EXPECT_EQ(f.r_rad, 0.0) << theta;
    } else {
      EXPECT_NEAR(f.r_rad, theta, 2.0 * 2.0 * grid / std::sin(theta) + 1e-7 * theta) << theta;
      // and it is the float32 acos of a grid point d = 1 - k 2^-24
      const double k = std::round((1.0 - std::cos(f.r_rad)) / grid);
      EXPECT_EQ(static_cast<float>(f.r_rad), std::acos(static_cast<float>(1.0 - k * grid))) << theta;
    }
  }
}

TEST(MetricsDevkitPrecision, TranslationsAreFloat32Rounded) {
  const SE3 start = SE3::Identity();
  SE3 gt_end = SE3::Identity(), res_end = SE3::Identity();
  gt_end(2, 3) = 100.0;
  res_end(2, 3) = 100.0 + 1.0 / 3.0;
  res_end(0, 3) = 0.1;
  const SegmentError d = segmentError(start, gt_end, start, res_end, MetricPrecision::kDouble);
  const SegmentError f = segmentError(start, gt_end, start, res_end, MetricPrecision::kDevkitFloat32);
  EXPECT_NEAR(d.t_m, std::hypot(0.1, 1.0 / 3.0), 1e-14);
  EXPECT_EQ(static_cast<double>(static_cast<float>(f.t_m)), f.t_m);  // a float32 value
  EXPECT_NEAR(f.t_m, d.t_m, 2.0 * std::ldexp(d.t_m, -23));           // within float32 rounding
}

TEST(MetricsDevkitPrecision, DistancesAccumulateInFloat32) {
  const auto gt = groundTruth("00");  // 3724 m in 4541 frames
  const auto d = trajectoryDistances(gt, MetricPrecision::kDouble);
  const auto f = trajectoryDistances(gt, MetricPrecision::kDevkitFloat32);
  ASSERT_EQ(d.size(), f.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    EXPECT_EQ(static_cast<double>(static_cast<float>(f[i])), f[i]);
    worst = std::max(worst, std::abs(f[i] - d[i]));
  }
  EXPECT_GT(worst, 0.0);  // float32 does round
  // each of the 4540 additions rounds by at most half a float32 ulp of the sum (<= 2^-12 m)
  EXPECT_LT(worst, 4540 * std::ldexp(1.0, -12));
}

TEST(MetricsDevkitPrecision, GoldenSequenceDiffersOnlyByFloat32Rounding) {
  // On the golden trajectory, float32 shifts r_rel by a fraction of a percent and t_rel by ~1e-7.
  const auto gt = groundTruth("04");
  const auto result = readPosesForEvaluation(goldenPath());
  MetricOptions o;
  const ErrorMean d = meanOfRecords(segmentErrors(gt, result, o), o.precision);
  o.precision = MetricPrecision::kDevkitFloat32;
  const auto records = segmentErrors(gt, result, o);
  const ErrorMean f = meanOfRecords(records, o.precision);
  EXPECT_EQ(f.records, d.records);
  EXPECT_NE(f.r_rel_deg_per_100m, d.r_rel_deg_per_100m);
  EXPECT_NEAR(f.r_rel_deg_per_100m / d.r_rel_deg_per_100m, 1.0, 0.02);
  EXPECT_NEAR(f.t_rel_pct / d.t_rel_pct, 1.0, 1e-5);
  for (const auto& r : records) {
    EXPECT_EQ(static_cast<double>(static_cast<float>(r.t_err_per_m)), r.t_err_per_m);
    EXPECT_EQ(static_cast<double>(static_cast<float>(r.r_err_rad_per_m)), r.r_err_rad_per_m);
  }
}

// ---- all of 00-10 (the time is printed, not asserted: speed belongs to benchmarks) -------------

TEST(MetricsKitti, RecordCountsOfAll00To10) {
  std::vector<std::vector<SE3>> gts;
  for (int s = 0; s <= 10; ++s) {
    char name[8];
    std::snprintf(name, sizeof name, "%02d", s);
    gts.push_back(groundTruth(name));
  }
  const auto start = std::chrono::steady_clock::now();
  std::size_t records = 0;
  for (const auto& gt : gts) records += segmentErrors(gt, gt).size();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(records, 14567u);  // 3283 676 3453 184 43 1806 570 317 2813 958 464
  RecordProperty("seconds", std::to_string(seconds));
  std::printf("segmentErrors over 00-10: %zu records in %.3f s\n", records, seconds);
}
