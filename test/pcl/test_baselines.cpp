// PCL baselines as odometry methods: known transforms recovered, the runner's trajectory and outputs.
#include <gtest/gtest.h>

#include <cmath>

#include "pcl_pwclo/core/file_io.h"
#include "pcl_pwclo/core/preprocess.h"
#include "pcl_pwclo/core/random.h"
#include "pcl_pwclo/odometry/odometry_runner.h"
#include "pcl_pwclo/odometry/pcl_baselines.h"
#include "test_util.h"

using namespace pwclo;
using namespace pcl_pwclo;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Points on a static "street": ground, two facades with recesses, and a few boxes, in the world frame.
Points streetWorld(std::uint64_t seed, int n = 120000) {
  Rng rng(seed);
  Points p(n, 3);
  for (int i = 0; i < n; ++i) {
    const int kind = int(rng.below(10));
    double x = rng.uniform(-40, 60), y, z;
    if (kind < 3) {  // ground with a gentle slope
      y = rng.uniform(-12, 12);
      z = -1.73 + 0.01 * x + 0.02 * std::sin(0.3 * y);
    } else if (kind < 8) {  // facades with a recess every 10 m
      const bool left = kind < 5;
      const double depth = (int(std::floor(x / 10.0)) % 2 == 0) ? 0.0 : 1.5;
      y = left ? 10.0 + depth : -9.0 - depth;
      z = rng.uniform(-1.7, 8.0);
    } else {  // boxes (parked cars, kiosks) every 15 m
      const double cx = 15.0 * std::floor(x / 15.0) + 7.0, cy = (kind == 8 ? 5.0 : -4.0);
      const int face = int(rng.below(3));
      x = face == 0 ? cx + rng.uniform(-2, 2) : cx + (face == 1 ? -2.0 : 2.0);
      y = face == 0 ? cy + 0.9 : cy + rng.uniform(-0.9, 0.9);
      z = rng.uniform(-1.7, -0.2);
    }
    p.row(i) << float(x), float(y), float(z);
  }
  return p;
}

Scan toScan(const Points& p) {
  Scan s(p.rows(), 4);
  s.leftCols<3>() = p;
  s.col(3).setConstant(0.5f);
  return s;
}

// The scan seen from sensor pose P (world from sensor): points in the sensor frame.
Scan observe(const Points& world, const SE3& P) {
  Points local = world;
  transformPoints(local, inverse(P));
  return toScan(local);
}

SE3 motion(double fwd_m, double yaw_deg) {
  return makeSE3(quatFromAxisAngle(Vec3::UnitZ(), yaw_deg * kDeg), Vec3(fwd_m, 0.05 * fwd_m, 0.0));
}
}  // namespace

class BaselineTest : public ::testing::TestWithParam<std::string> {};

TEST_P(BaselineTest, RecoversAKnownRelativeMotion) {
  const Points world = streetWorld(1);
  const SE3 T = motion(0.8, 1.5);  // maps scan 1 into scan 0
  auto method = makeBaseline(GetParam());
  FrameTiming timing;
  bool converged = false;
  EXPECT_EQ(method->next(observe(world, SE3::Identity()), SE3::Identity(), timing, converged), SE3::Identity());
  const SE3 guess = motion(0.6, 1.0);  // within the 1 m correspondence distance
  const SE3 est = method->next(observe(world, T), guess, timing, converged);
  const SE3 err = inverse(T) * est;
  const double t_err = err.topRightCorner<3, 1>().norm();
  EXPECT_LT(t_err, 0.05) << GetParam() << "\n" << est;
  EXPECT_LT(rotationAngle(err) / kDeg, 0.1) << GetParam();
  EXPECT_GT(timing.register_ms, 0.0);
}

INSTANTIATE_TEST_SUITE_P(AllMethods, BaselineTest, ::testing::Values("icp", "icp_plane", "gicp", "ndt"));

TEST(Baselines, UnknownNameAndEmptyScan) {
  EXPECT_PWCLO_ERROR(makeBaseline("icp_magic"), "choose one of icp, icp_plane, gicp, ndt");
  auto m = makeBaseline("icp");
  FrameTiming t;
  bool c;
  EXPECT_PWCLO_ERROR(m->next(Scan(0, 4), SE3::Identity(), t, c), "only 0 points");
  Scan nan(100, 4);
  nan.setConstant(NAN);
  EXPECT_PWCLO_ERROR(m->next(nan, SE3::Identity(), t, c), "only 0 points");
}

TEST(OdometryRunner, TrajectoryOfAConstantMotionWithConstantVelocityGuess) {
  const Points world = streetWorld(2);
  const SE3 T = motion(1.0, 1.0);
  std::vector<Scan> scans;
  std::vector<SE3> gt{SE3::Identity()};
  for (int j = 0; j < 5; ++j) {
    if (j) gt.push_back(gt.back() * T);
    scans.push_back(observe(world, gt.back()));
  }
  auto method = makeBaseline("gicp");
  // Constant velocity: pair 1 starts at identity (1 m away: GICP at 1 m correspondence distance
  // still finds it on this structured scene), later pairs at the previous result.
  const auto r = runOdometry(*method, scans, GuessPolicy::ConstantVelocity, false);
  ASSERT_EQ(r.poses.size(), 5u);
  EXPECT_EQ(r.poses[0], SE3::Identity());
  for (int j = 1; j < 5; ++j) {
    const double drift = (r.poses[j].topRightCorner<3, 1>() - gt[j].topRightCorner<3, 1>()).norm();
    EXPECT_LT(drift, 0.05 * j) << "frame " << j;
    EXPECT_NEAR((r.poses[j - 1] * r.relatives[j] - r.poses[j]).norm(), 0.0, 1e-9);
  }
  pwclo_test::TempDir dir;
  writeTimingsCsv(dir.file("t.csv"), r);
  const std::string csv = pwclo::readFileBytes(dir.file("t.csv"));
  EXPECT_EQ(csv.rfind("frame,preprocess_ms,register_ms,total_ms,converged\n", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 6);
}

TEST(OdometryRunner, TimingSummarySkipsFrameZero) {
  std::vector<FrameTiming> t(1);  // frame 0 is not a pair
  t[0].register_ms = 1000;
  for (int i = 1; i <= 100; ++i) {
    FrameTiming f;
    f.register_ms = i;
    t.push_back(f);
  }
  const auto s = summarizeTimings(t);  // the percentiles themselves: test_metrics_timing (Latency)
  EXPECT_EQ(s.pairs, 100u);
  EXPECT_DOUBLE_EQ(s.max_ms, 100);  // not frame 0's 1000 ms
  EXPECT_DOUBLE_EQ(s.median_ms, 50.5);
  EXPECT_PWCLO_ERROR(parseGuessPolicy("zero"), "identity or constant-velocity");
}
