// PCL baselines as odometry methods: known transforms recovered, the runner's trajectory and outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/dataset/preprocess.h"
#include "pcl_pwclo/odometry/odometry_runner.h"
#include "pcl_pwclo/odometry/pcl_baselines.h"
#include "pcl_pwclo/util/file_io.h"
#include "pcl_pwclo/util/random.h"
#include "test_util.h"

using namespace pcl_pwclo;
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
  pcl_pwclo::test_util::TempDir dir;
  writeTimingsCsv(dir.file("t.csv"), r);
  const std::string csv = pcl_pwclo::readFileBytes(dir.file("t.csv"));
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

// --baseline-params shared: exactly the one set every method ran with before the tuned sets
// (docs/benchmarks.md, "Shared parameters").
TEST(BaselineParams, SharedIsTheOneSetOfBefore) {
  for (const std::string& m : baselineNames()) {
    const BaselineOptions o = baselineOptions(m, BaselineParams::kShared);
    EXPECT_EQ(o.voxel_m, 0.25) << m;
    EXPECT_EQ(o.max_correspondence_m, 1.0) << m;
    EXPECT_EQ(o.max_range_m, 0.0) << m;
    EXPECT_EQ(o.max_iterations, 50) << m;
    EXPECT_EQ(o.transformation_epsilon, 1e-6) << m;
    EXPECT_EQ(o.normal_k, 20) << m;
    EXPECT_EQ(o.ndt_resolution_m, 1.0) << m;
    EXPECT_EQ(o.ndt_step_m, 0.1) << m;
    EXPECT_EQ(o.ndt_max_iterations, 35) << m;
    EXPECT_EQ(o.ndt_epsilon, 1e-4) << m;
  }
  EXPECT_PWCLO_ERROR(baselineOptions("pwclo", BaselineParams::kShared), "choose one of icp, icp_plane, gicp, ndt");
  EXPECT_PWCLO_ERROR(tunedBaselineOptions("icp_magic"), "unknown method 'icp_magic'");
}

// The tuned sets are the ones docs/benchmarks.md ("Tuned baselines") lists, selected by
// scripts/tune-baselines.sh; a change to either must change the other.
TEST(BaselineParams, TunedSetsAreTheDocumentedOnes) {
  struct Expected {
    std::string method;
    double voxel, max_correspondence, ndt_resolution, ndt_step;
  };
  for (const Expected& e : {Expected{"icp", 0.4, 3.0, 1.0, 0.1}, Expected{"icp_plane", 0.4, 1.0, 1.0, 0.1},
                            Expected{"gicp", 0.25, 2.0, 1.0, 0.1}, Expected{"ndt", 0.5, 1.0, 3.0, 0.3}}) {
    const BaselineOptions o = tunedBaselineOptions(e.method), via = baselineOptions(e.method, BaselineParams::kTuned);
    EXPECT_EQ(o.voxel_m, e.voxel) << e.method;
    EXPECT_EQ(o.max_correspondence_m, e.max_correspondence) << e.method;
    EXPECT_EQ(o.ndt_resolution_m, e.ndt_resolution) << e.method;
    EXPECT_EQ(o.ndt_step_m, e.ndt_step) << e.method;
    // Not in the short grid: the shared values.
    EXPECT_EQ(o.max_iterations, 50) << e.method;
    EXPECT_EQ(o.transformation_epsilon, 1e-6) << e.method;
    EXPECT_EQ(o.ndt_max_iterations, 35) << e.method;
    EXPECT_EQ(o.ndt_epsilon, 1e-4) << e.method;
    EXPECT_EQ(o.max_range_m, 0.0) << e.method;
    EXPECT_EQ(o.normal_k, 20) << e.method;
    EXPECT_EQ(via.voxel_m, o.voxel_m) << e.method;
    EXPECT_EQ(via.max_correspondence_m, o.max_correspondence_m) << e.method;
  }
}

TEST(BaselineParams, ParsingNamesTheValueAndTheChoices) {
  EXPECT_EQ(parseBaselineParams("shared"), BaselineParams::kShared);
  EXPECT_EQ(parseBaselineParams("tuned"), BaselineParams::kTuned);
  EXPECT_PWCLO_ERROR(parseBaselineParams("best"),
                     "--baseline-params 'best': choose shared (one set for every method) or tuned");
}

namespace {
struct ToolRun {
  int rc = 0;
  std::string summary, err;  ///< NN_summary.txt (empty when not written), stderr
  std::size_t poses = 0;     ///< lines of the KITTI pose file written
};

// Runs pwclo_odometry with `args` over `scans` scans of the street (0.5 m, 0.5 deg apart).
ToolRun runOdometryTool(const std::string& args, int scans = 3) {
  pcl_pwclo::test_util::TempDir dir;
  const Points world = streetWorld(3, 30000);
  std::filesystem::create_directories(dir.file("scans"));
  for (int j = 0; j < scans; ++j) {
    writeVelodyneBin(dir.file("scans/00000" + std::to_string(j) + ".bin"), observe(world, motion(0.5 * j, 0.5 * j)));
  }
  const std::string cmd = std::string(PWCLO_TOOLS_DIR) + "/pwclo_odometry " + args + " --scans " + dir.file("scans") +
                          " --out " + dir.file("out") + " --quiet > " + dir.file("log.txt") + " 2> " +
                          dir.file("err.txt");
  ToolRun r;
  r.rc = std::system(cmd.c_str());
  r.err = pcl_pwclo::readFileBytes(dir.file("err.txt"));
  std::ifstream in(dir.file("out/scans_summary.txt"));
  r.summary.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  std::ifstream poses(dir.file("out/scans.txt"));
  for (std::string line; std::getline(poses, line);) ++r.poses;
  return r;
}
}  // namespace

TEST(BaselineParams, TheToolRefusesABadValueBeforeReadingData) {
  const ToolRun r = runOdometryTool("--method icp --baseline-params best");
  EXPECT_NE(r.rc, 0);
  EXPECT_NE(r.err.find("--baseline-params 'best': choose shared (one set for every method) or tuned"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(r.summary.empty());
}

TEST(BaselineParams, TheToolRunsTunedByDefaultAndExplicitOptionsOverride) {
  const ToolRun t = runOdometryTool("--method gicp"), s = runOdometryTool("--method gicp --baseline-params shared"),
                o = runOdometryTool(
                    "--method gicp --voxel 0.3 --max-correspondence 0.7 --max-iterations 7 --epsilon 1e-5"),
                n = runOdometryTool(
                    "--method ndt --baseline-params shared --ndt-resolution 2 --ndt-step 0.2 --ndt-iterations 9 "
                    "--ndt-epsilon 1e-3");
  for (const ToolRun* r : {&t, &s, &o, &n}) ASSERT_EQ(r->rc, 0) << r->err;
  const std::string &tuned = t.summary, &shared = s.summary, &over = o.summary, &ndt = n.summary;
  EXPECT_NE(tuned.find("parameters voxel 0.25 m, GICP (covariances from 20 neighbours, BFGS), max correspondence 2 m, "
                       "max 50 iterations, epsilon 1e-06"),
            std::string::npos)
      << tuned;
  EXPECT_NE(shared.find("parameters voxel 0.25 m, GICP (covariances from 20 neighbours, BFGS), max correspondence 1 m, "
                        "max 50 iterations, epsilon 1e-06"),
            std::string::npos)
      << shared;
  EXPECT_NE(over.find("parameters voxel 0.3 m, GICP (covariances from 20 neighbours, BFGS), max correspondence 0.7 m, "
                      "max 7 iterations, epsilon 1e-05"),
            std::string::npos)
      << over;
  EXPECT_NE(ndt.find("NDT resolution 2 m, step 0.2 m, max 9 iterations, epsilon 0.001"), std::string::npos) << ndt;
  EXPECT_NE(tuned.find("\nguess constant-velocity\n"), std::string::npos) << tuned;  // PCL's default guess
}

// --stride N: every N-th scan, one pose each (pwclo_eval --gt-stride N compares them).
TEST(OdometryTool, StrideUsesEveryNthScan) {
  const ToolRun all = runOdometryTool("--method icp", 5), every2 = runOdometryTool("--method icp --stride 2", 5),
                every3 = runOdometryTool("--method icp --stride 3", 5),
                zero = runOdometryTool("--method icp --stride 0", 5);
  for (const ToolRun* r : {&all, &every2, &every3}) ASSERT_EQ(r->rc, 0) << r->err;
  EXPECT_EQ(all.poses, 5u);
  EXPECT_EQ(every2.poses, 3u);  // scans 0, 2, 4
  EXPECT_EQ(every3.poses, 2u);  // scans 0, 3
  EXPECT_NE(every2.summary.find("frames 3\nstride 2\npairs 2\n"), std::string::npos) << every2.summary;
  EXPECT_NE(zero.rc, 0);
  EXPECT_NE(zero.err.find("--stride"), std::string::npos) << zero.err;
}
