// Deskewing (geometric/deskew.h) against the generator's own compensation: the same world scanned
// with an uncompensated rolling shutter and deskewed with the true motion of one revolution lands
// on the compensated scan, point for point; left as it is, it does not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "pcl_pwclo/geometric/deskew.h"
#include "synth/world.h"
#include "test_util.h"

using namespace pcl_pwclo;

TEST(Deskew, SweepFractionIsTheFiringTimeFromTheAzimuth) {
  EXPECT_NEAR(geometric::sweepFraction(1.0f, 0.0f), 0.0, 1e-12);             // forward: the frame time
  EXPECT_NEAR(geometric::sweepFraction(0.0f, 1.0f), -0.25, 1e-12);           // left: a quarter earlier
  EXPECT_NEAR(geometric::sweepFraction(0.0f, -1.0f), 0.25, 1e-12);           // right: a quarter later
  EXPECT_NEAR(std::abs(geometric::sweepFraction(-1.0f, 1e-6f)), 0.5, 1e-6);  // behind: the sweep's ends
}

// The highway (2-3 m a frame: up to ~1.5 m of skew at the sweep's ends) and an urban corner
// (the drive turning up to ~4 deg a frame).
class DeskewWorld : public ::testing::TestWithParam<const char*> {};

TEST_P(DeskewWorld, UndoesTheGeneratorsRollingShutter) {
  synth::WorldOptions o;
  o.preset = GetParam();
  o.seed = 21;
  o.frames = 4;
  o.moving_objects = false;
  o.sensor.rolling_shutter = true;
  synth::WorldOptions raw = o;
  raw.sensor.rolling_shutter_raw = true;
  const synth::World wc(o), wr(raw);
  const std::vector<SE3> poses = wc.lidarPoses();
  for (std::size_t i : {2u, 3u}) {
    const synth::ScanOutput comp = wc.scan(i), skewed = wr.scan(i);
    ASSERT_EQ(comp.scan.rows(), skewed.scan.rows()) << "the same rays hit the same surfaces";
    Points pts = skewed.scan.leftCols<3>(), before = pts;
    const geometric::SweepDeskew deskew(inverse(poses[i - 1]) * poses[i]);
    for (Eigen::Index k = 0; k < pts.rows(); ++k) pts.row(k) = deskew(pts.row(k).transpose()).transpose();
    std::vector<double> after_err, before_err;
    for (Eigen::Index k = 0; k < pts.rows(); ++k) {
      const Eigen::Vector3f c = comp.scan.row(k).head<3>().transpose();
      after_err.push_back((pts.row(k).transpose() - c).norm());
      before_err.push_back((before.row(k).transpose() - c).norm());
    }
    std::sort(after_err.begin(), after_err.end());
    std::sort(before_err.begin(), before_err.end());
    const auto median = [](const std::vector<double>& v) { return v[v.size() / 2]; };
    EXPECT_GT(median(before_err), o.preset == "highway" ? 0.3 : 0.05) << "frame " << i << ": the raw sweep is skewed";
    EXPECT_LT(median(after_err), 0.02) << "frame " << i;
    EXPECT_LT(after_err[after_err.size() * 99 / 100], 0.1) << "frame " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Presets, DeskewWorld, ::testing::Values("highway", "urban"));

TEST(Deskew, RawShutterNeedsTheShutter) {
  synth::SensorConfig cfg;
  cfg.rolling_shutter_raw = true;
  Rng rng(1);
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "--rolling-shutter-raw");
}
