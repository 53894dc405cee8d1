// The devkit mode (--devkit-precision) against an independent re-implementation of the KITTI
// devkit's evaluate_odometry.cpp (test/data/metrics/make_devkit_golden.py, float32 emulated exactly),
// digit for digit, on real ground truths with a float-composed drift whose rotations are not
// orthonormal; and the devkit's 4x4 Matrix arithmetic on cases worked by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/metrics/devkit.h"
#include "pcl_pwclo/metrics/evaluation.h"
#include "pcl_pwclo/metrics/input.h"
#include "pcl_pwclo/metrics/kitti_metric.h"
#include "test_util.h"

using namespace pcl_pwclo;

namespace {

std::string metricsData(const std::string& name) {
  return pcl_pwclo::test_util::dataDir() + "/../test/data/metrics/" + name;
}

// One setting of a .devkit.txt golden: the records, the per-length means and saveStats' means.
struct GoldenRecord {
  std::size_t first = 0, last = 0;
  float length = 0, t_err = 0, r_err = 0, speed = 0;
};
struct GoldenMean {
  float length = 0;  // 0 for the pooled stats
  std::size_t records = 0;
  float t_err = 0, r_err = 0;
};
struct GoldenSetting {
  std::vector<double> lengths;
  std::size_t step = 0;
  std::vector<GoldenRecord> records;
  std::vector<GoldenMean> per_length;
  GoldenMean stats;
};

// "%.9g" names one float exactly; strtof gives it back.
float parseFloat(const std::string& s) {
  return std::strtof(s.c_str(), nullptr);
}

std::vector<GoldenSetting> readGolden(const std::string& path) {
  std::ifstream in(path);
  if (!in) ADD_FAILURE() << path << " is missing (make_devkit_golden.py writes it)";
  std::vector<GoldenSetting> settings;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string kind, a, b, c, d, e, f;
    s >> kind;
    if (kind == "setting") {
      settings.emplace_back();
      s >> a >> settings.back().step;
      settings.back().lengths = parseLengthList(a);
    } else if (kind == "record") {
      s >> a >> b >> c >> d >> e >> f;
      settings.back().records.push_back(
          {std::stoul(a), std::stoul(b), parseFloat(c), parseFloat(d), parseFloat(e), parseFloat(f)});
    } else if (kind == "length") {
      s >> a >> b >> c >> d;
      settings.back().per_length.push_back({parseFloat(a), std::stoul(b), parseFloat(c), parseFloat(d)});
    } else if (kind == "stats") {
      s >> b >> c >> d;
      settings.back().stats = {0.0f, std::stoul(b), parseFloat(c), parseFloat(d)};
    }
  }
  return settings;
}

// ErrorMean holds % and deg/100 m; the devkit's means are float fractions and rad/m. Converted back
// in double, the float value is recovered exactly (the conversion errs by ~1e-16 relative).
float fractionOf(const ErrorMean& m) {
  return static_cast<float>(m.t_rel_pct / 100.0);
}
float radPerMOf(const ErrorMean& m) {
  return static_cast<float>(m.r_rel_deg_per_100m / 100.0 / (180.0 / M_PI));
}

std::vector<SE3> groundTruth(const std::string& seq) {
  return readPosesKitti(pcl_pwclo::test_util::dataDir() + "/kitti_gt_poses/" + seq + ".txt");
}

// Compares the devkit mode with one golden file, record by record, exactly.
void expectEqualsGolden(const std::string& seq, const std::string& name) {
  const auto gt = groundTruth(seq);
  const auto result = readPosesKitti(metricsData(name + ".txt"));  // as given, no check or change
  const auto settings = readGolden(metricsData(name + ".devkit.txt"));
  ASSERT_EQ(settings.size(), 2u);
  for (const GoldenSetting& g : settings) {
    MetricOptions o;
    o.lengths_m = g.lengths;
    o.step_frames = g.step;
    o.precision = MetricPrecision::kDevkitFloat32;
    const auto records = segmentErrors(gt, result, o);
    ASSERT_EQ(records.size(), g.records.size()) << name << " step " << g.step;
    std::size_t zero_rotation = 0;
    for (std::size_t i = 0; i < records.size(); ++i) {
      const SegmentRecord& r = records[i];
      const GoldenRecord& e = g.records[i];
      SCOPED_TRACE(name + " record " + std::to_string(i) + " first " + std::to_string(e.first) + " L " +
                   std::to_string(e.length));
      EXPECT_EQ(r.first_frame, e.first);
      EXPECT_EQ(r.last_frame, e.last);
      EXPECT_EQ(r.length_m, e.length);
      // each a float value, equal to the reference's float
      EXPECT_EQ(r.t_err_per_m, static_cast<double>(e.t_err));
      EXPECT_EQ(r.r_err_rad_per_m, static_cast<double>(e.r_err));
      EXPECT_EQ(r.speed_mps, static_cast<double>(e.speed));
      zero_rotation += e.r_err == 0.0f;
    }
    // the quantisation the devkit has: some segments' rotation error is exactly 0
    if (g.step == 10) EXPECT_GT(zero_rotation, 0u) << name;
    for (const GoldenMean& e : g.per_length) {
      const ErrorMean m = meanOfLength(records, e.length, o.precision);
      EXPECT_EQ(m.records, e.records) << name << " L " << e.length;
      EXPECT_EQ(fractionOf(m), e.t_err) << name << " L " << e.length;
      EXPECT_EQ(radPerMOf(m), e.r_err) << name << " L " << e.length;
    }
    const ErrorMean pooled = meanOfRecords(records, o.precision);
    EXPECT_EQ(pooled.records, g.stats.records);
    EXPECT_EQ(fractionOf(pooled), g.stats.t_err) << name;
    EXPECT_EQ(radPerMOf(pooled), g.stats.r_err) << name;
  }
}

}  // namespace

// ---- the devkit's Matrix arithmetic ----------------------------------------------------------

TEST(MetricsDevkitMatrix, InverseOfAScaledPermutationIsExact) {
  // Full pivoting takes 8, then 4, 2, 1 wherever they stand; every step is exact in binary.
  SE3 M = SE3::Zero();
  M(0, 2) = 8.0;
  M(1, 0) = -4.0;
  M(2, 1) = 2.0;
  M(3, 3) = 1.0;
  SE3 expected = SE3::Zero();
  expected(2, 0) = 0.125;
  expected(0, 1) = -0.25;
  expected(1, 2) = 0.5;
  expected(3, 3) = 1.0;
  EXPECT_EQ(devkitInverse(M), expected);
}

TEST(MetricsDevkitMatrix, InverseOfAPoseWithAnExactRotation) {
  // [R t] with R a 90 degree turn about y and |t| < 1 of binary fractions: every pivot is +-1
  // (ties go to the last in row-major order) and every step exact, so the inverse is [R^T, -R^T t]
  // to the last bit.
  SE3 M = SE3::Identity();
  M.topLeftCorner<3, 3>() << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  M.topRightCorner<3, 1>() << 0.5, -0.25, 0.75;
  EXPECT_EQ(devkitInverse(M), inverse(M));
}

TEST(MetricsDevkitMatrix, InverseIsTheGeneralInverseNotTheTranspose) {
  // A rotation scaled by 1 + 1e-5 (a pose 1e-5 off orthonormal): the rigid inverse [R^T -R^T t]
  // is off by that much, the general one is an inverse to rounding.
  SE3 M = makeSE3(quatFromAxisAngle(Vec3(0.2, 1.0, -0.1).normalized(), 0.7), Vec3(40.0, -2.0, 310.0));
  M.topLeftCorner<3, 3>() *= 1.0 + 1e-5;
  const SE3 general = devkitInverse(M);
  EXPECT_LT((devkitProduct(general, M) - SE3::Identity()).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_GT((devkitProduct(inverse(M), M) - SE3::Identity()).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((general - M.inverse()).cwiseAbs().maxCoeff(), 1e-12);  // Eigen's cofactor inverse
}

TEST(MetricsDevkitMatrix, SingularMatrixIsAClearError) {
  SE3 M = SE3::Identity();
  M(1, 1) = 0.0;
  EXPECT_PWCLO_ERROR(devkitInverse(M), "singular pose matrix");
}

TEST(MetricsDevkitMatrix, ProductSumsOverKInOrder) {
  SE3 A, B;
  A << 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 0, 0, 0, 1;
  B << 2, 0, 1, 0, 0, 1, 0, 3, 1, 0, 2, 0, 0, 0, 0, 1;
  SE3 expected;  // by hand
  expected << 5, 2, 7, 10, 17, 6, 19, 26, 29, 10, 31, 42, 0, 0, 0, 1;
  EXPECT_EQ(devkitProduct(A, B), expected);
  // Rounding in order: (1e16 + 1) - 1e16 sums k = 0, 1, 2 as ((0 + 1e16) + 1) + (-1e16) = 0.
  SE3 C = SE3::Zero(), D = SE3::Zero();
  C(0, 0) = 1e16;
  C(0, 1) = 1.0;
  C(0, 2) = -1e16;
  D(0, 0) = D(1, 0) = D(2, 0) = 1.0;
  EXPECT_EQ(devkitProduct(C, D)(0, 0), 0.0);
}

// ---- digit for digit against the independent devkit re-implementation ------------------------

TEST(MetricsDevkitGolden, Sequence04FloatWalkRecordByRecord) {
  expectEqualsGolden("04", "04_float_walk_seed42");
}

TEST(MetricsDevkitGolden, Sequence03FloatWalkRecordByRecord) {
  expectEqualsGolden("03", "03_float_walk_seed7");
}

TEST(MetricsDevkitGolden, TheTestTrajectoriesAreNotOrthonormal) {
  // What the goldens are for: rotations that composed estimates leave off orthonormal, by more
  // than the 1e-5 up to which the double mode uses them as they are.
  for (const char* name : {"04_float_walk_seed42.txt", "03_float_walk_seed7.txt"}) {
    double worst = 0.0;
    for (const SE3& P : readPosesKitti(metricsData(name)))
      worst = std::max(worst, orthonormalityError(Mat3(P.topLeftCorner<3, 3>())));
    EXPECT_GT(worst, 2e-5) << name;
    EXPECT_LT(worst, 1e-3) << name;
  }
}

TEST(MetricsDevkitGolden, EvaluateFoldersTakesThePosesAsGivenInDevkitPrecision) {
  pcl_pwclo::test_util::TempDir tmp;
  std::filesystem::create_directories(tmp.file("m"));
  std::filesystem::copy_file(metricsData("04_float_walk_seed42.txt"), tmp.file("m/04.txt"));
  const std::string gt = pcl_pwclo::test_util::dataDir() + "/kitti_gt_poses";
  const GoldenSetting g = readGolden(metricsData("04_float_walk_seed42.devkit.txt")).front();
  MetricOptions o;
  o.precision = MetricPrecision::kDevkitFloat32;
  pcl_pwclo::test_util::WarningCapture warnings;
  const Evaluation ev = evaluateFolders(gt, {tmp.file("m")}, {"04"}, o);
  const ErrorMean& pooled = ev.methods.front().pooled;
  EXPECT_EQ(fractionOf(pooled), g.stats.t_err);
  EXPECT_EQ(radPerMOf(pooled), g.stats.r_err);
  ASSERT_EQ(warnings.messages.size(), 1u);
  EXPECT_NE(warnings.messages[0].find("173 of 271 rotations were not orthonormal"), std::string::npos)
      << warnings.messages[0];
  EXPECT_NE(warnings.messages[0].find("used as given, as the devkit does"), std::string::npos);
}

TEST(MetricsDevkitGolden, OrthonormalisedPosesWouldNotGiveTheDevkitsNumbers) {
  // Why the devkit mode must not orthonormalise: on the float walk of 04 the nearest rotations
  // move r_err of most records by float steps (the issue measured r_rel 12 % high that way).
  const auto gt = groundTruth("04");
  const auto as_given = readPosesKitti(metricsData("04_float_walk_seed42.txt"));
  pcl_pwclo::test_util::WarningCapture warnings;
  const auto corrected = readPosesForEvaluation(metricsData("04_float_walk_seed42.txt"));
  ASSERT_EQ(warnings.messages.size(), 1u);
  EXPECT_NE(warnings.messages[0].find("replaced by the nearest rotation"), std::string::npos);
  MetricOptions o;
  o.precision = MetricPrecision::kDevkitFloat32;
  const auto a = segmentErrors(gt, as_given, o);
  const auto c = segmentErrors(gt, corrected, o);
  ASSERT_EQ(a.size(), c.size());
  std::size_t moved = 0;
  for (std::size_t i = 0; i < a.size(); ++i) moved += a[i].r_err_rad_per_m != c[i].r_err_rad_per_m;
  EXPECT_GT(moved, a.size() / 2);
  const GoldenSetting g = readGolden(metricsData("04_float_walk_seed42.devkit.txt")).front();
  EXPECT_NE(radPerMOf(meanOfRecords(c, o.precision)), g.stats.r_err);
}
