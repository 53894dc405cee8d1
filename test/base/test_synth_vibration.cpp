// pwclo_synth --vibration (WorldOptions::vibration_deg): 0 leaves every file byte-identical
// (test_synth_default_bytes' checksums), a vibration changes each frame's pitch and roll only
// (path, height and heading stay), by about its sigma, and bad values are refused. That the scans
// are cast from the shaken poses is test_synth_gicp's VibrationIsRenderedIntoTheScans.
#include <gtest/gtest.h>

#include <cmath>

#include "synth/world.h"
#include "synth_world.h"
#include "test_util.h"

namespace synth = pcl_pwclo::synth;

TEST(SynthVibration, ZeroIsTheDefaultWorld) {
  synth::WorldOptions a = pcl_pwclo::test_util::worldOptions("urban", 3, 21), b = a;
  b.vibration_deg = 0.0;
  const synth::World wa(a), wb(b);
  EXPECT_EQ(wa.lidarPoses(), wb.lidarPoses());
  for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(wa.scan(i).scan == wb.scan(i).scan) << "frame " << i;
}

TEST(SynthVibration, ShakesPitchAndRollOnly) {
  synth::WorldOptions a = pcl_pwclo::test_util::worldOptions("country", 60, 22), b = a;
  b.vibration_deg = 0.3;
  const synth::World wa(a), wb(b);
  const auto pa = wa.lidarPoses(), pb = wb.lidarPoses();
  ASSERT_EQ(pa.size(), pb.size());
  // The sensor's attitude against the unshaken one, frame by frame, about the sensor's own axes:
  // x roll, y pitch, z yaw. Frame 0 is the reference of both, so compare the shakes of frames
  // 1.. against frame 0's (the written poses are relative to frame 0).
  const double kDeg = 180.0 / 3.14159265358979323846;
  double sum2 = 0.0, worst_yaw = 0.0, worst_xy = 0.0;
  for (std::size_t i = 1; i < pa.size(); ++i) {
    const pcl_pwclo::Mat3 d = pa[i].topLeftCorner<3, 3>().transpose() * pb[i].topLeftCorner<3, 3>();
    const pcl_pwclo::Vec3 r = pcl_pwclo::rotationVector(d) * kDeg;
    sum2 += r.x() * r.x() + r.y() * r.y();
    worst_yaw = std::max(worst_yaw, std::abs(r.z()));
    // The position moves only by frame 0's own shake (the poses are relative to it): well under
    // the 0.3 deg x ~300 m = 1.6 m of a route's far end, and the same for both.
    worst_xy = std::max(worst_xy, (pa[i].topRightCorner<3, 1>() - pb[i].topRightCorner<3, 1>()).norm());
  }
  const double rms = std::sqrt(sum2 / (2.0 * double(pa.size() - 1)));
  std::printf(
      "[ measured ] rms pitch / roll shake %.3f deg against frame 0 (sigma 0.3: sqrt(2) x 0.3 = 0.42), "
      "largest yaw %.4f deg\n",
      rms, worst_yaw);
  EXPECT_GT(rms, 0.3);
  EXPECT_LT(rms, 0.6);
  EXPECT_LT(worst_yaw, 0.05);  // the heading barely moves (only through frame 0's tilt)
  EXPECT_GT(worst_xy, 0.0);
}

TEST(SynthVibration, BadValuesAreRefused) {
  for (double bad : {-0.1, 2.5, std::nan("")}) {
    synth::WorldOptions o = pcl_pwclo::test_util::worldOptions("urban", 2, 1);
    o.vibration_deg = bad;
    EXPECT_PWCLO_ERROR(synth::World{o}, "standard deviation of the per-frame pitch and roll in 0..2");
  }
}
