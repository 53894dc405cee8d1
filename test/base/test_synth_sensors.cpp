// The sensors of pwclo_synth --sensor and the mount options: each sensor's distinct beam
// elevations, vertical field of view and rays per scan against its datasheet (the tables here are
// typed from the makers' documents, not read from the catalogue); deterministic scans; the mount
// height shifting the ground in the sensor frame; the mount pitch tilting it, with the poses
// those of the tilted sensor; clear errors for bad values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "pcl_pwclo/synth/sensor_catalog.h"
#include "synth/world.h"
#include "synth_flat_world.h"
#include "test_util.h"

namespace synth = pcl_pwclo::synth;
using pcl_pwclo::Mat3;
using pcl_pwclo::SE3;
using pcl_pwclo::Vec3;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

/// n values evenly from a to b.
std::vector<double> evenly(double a, double b, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(a + (b - a) * i / (n - 1));
  return v;
}

/// A sensor's datasheet: beam elevations (any order), vertical field of view, rays per laser per
/// revolution at 10 Hz.
struct Datasheet {
  std::string name;
  std::vector<double> elevations_deg;
  double fov_deg;
  int columns;
};

std::vector<Datasheet> datasheets() {
  std::vector<double> hdl64 = evenly(2.0, -8.33, 32), lower = evenly(-8.83, -24.8, 32);
  hdl64.insert(hdl64.end(), lower.begin(), lower.end());
  return {
      // HDL-64E S2: +2 .. -24.8 deg; ~1.333 M points/s / 64 lasers / 10 Hz = 2083.
      {"hdl64", hdl64, 26.8, 2083},
      // HDL-32E user manual, firing order table (DSR 0..31); ~695,000 points/s / 32 / 10 Hz = 2172.
      {"hdl32",
       {-30.67, -9.33,  -29.33, -8.00,  -28.00, -6.66,  -26.66, -5.33,  -25.33, -4.00,  -24.00,
        -2.67,  -22.67, -1.33,  -21.33, 0.00,   -20.00, 1.33,   -18.67, 2.67,   -17.33, 4.00,
        -16.00, 5.33,   -14.67, 6.67,   -13.33, 8.00,   -12.00, 9.33,   -10.67, 10.67},
       41.34,
       2172},
      // VLP-16 user manual, laser IDs 0..15; 0.2 deg at 10 Hz.
      {"vlp16", {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15}, 30.0, 1800},
      // VLP-32C user manual, laser IDs 0..31; 0.2 deg at 10 Hz.
      {"vlp32c",
       {-25.0,  -1.0,   -1.667, -15.639, -11.31, 0.0,    -0.667, -8.843, -7.254, 0.333,  -0.333,
        -6.148, -5.333, 1.333,  0.667,   -4.0,   -4.667, 1.667,  1.0,    -3.667, -3.333, 3.333,
        2.333,  -2.667, -3.0,   7.0,     4.667,  -2.333, -2.0,   15.0,   10.333, -1.333},
       40.0,
       1800},
      // OS1 (Gen 1) datasheet: +-16.6 deg (64) and +-22.5 deg (128), 2048 columns; 1,310,720 and
      // 2,621,440 points/s at 10 Hz. Only the field of view is given: even spacing.
      {"os1-64", evenly(16.6, -16.6, 64), 33.2, 2048},
      {"os1-128", evenly(22.5, -22.5, 128), 45.0, 2048},
  };
}

/// A flat world with a closed room of 12 m high walls 10 m around the still sensor: every ray
/// returns (from a wall or the ground) when drop-outs are off.
struct Room : pcl_pwclo::test_util::FlatWorld {
  Room() {
    const double a = 9.8, b = 10.2, top = 12.0;
    scene->addStatic(
        {synth::Part::box({a, -b, -0.5}, {b, b, top}, 0.5f), synth::Part::box({-b, -b, -0.5}, {-a, b, top}, 0.5f),
         synth::Part::box({-b, a, -0.5}, {b, b, top}, 0.5f), synth::Part::box({-b, -b, -0.5}, {b, -a, top}, 0.5f)},
        {0.0, 0.0}, 0.0, 0.0);
    scene->buildIndex();
  }
};

double elevationDeg(const pcl_pwclo::Scan& s, Eigen::Index i) {
  return std::atan2(s(i, 2), std::hypot(s(i, 0), s(i, 1))) / kDeg;
}

/// z = a x + b y + c fitted (least squares) to the ground points of a scan whose horizontal range
/// lies in [r0, r1].
Eigen::Vector3d groundPlane(const synth::ScanOutput& out, double r0, double r1, std::size_t* count = nullptr) {
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atz = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (Eigen::Index i = 0; i < out.scan.rows(); ++i) {
    if (out.labels[static_cast<std::size_t>(i)] != pcl_pwclo::kLabelGround) continue;
    const double r = std::hypot(out.scan(i, 0), out.scan(i, 1));
    if (r < r0 || r > r1) continue;
    const Eigen::Vector3d row(out.scan(i, 0), out.scan(i, 1), 1.0);
    AtA += row * row.transpose();
    Atz += row * out.scan(i, 2);
    ++n;
  }
  if (count) *count = n;
  return AtA.ldlt().solve(Atz);
}

std::string scanBytes(const synth::ScanOutput& out) {
  std::string bytes(reinterpret_cast<const char*>(out.scan.data()),
                    static_cast<std::size_t>(out.scan.size()) * sizeof(float));
  bytes.append(reinterpret_cast<const char*>(out.labels.data()), out.labels.size() * sizeof(std::uint32_t));
  return bytes;
}

synth::WorldOptions parking(const std::string& sensor, std::size_t frames = 2, std::uint64_t seed = 3) {
  synth::WorldOptions o;
  o.preset = "parking";
  o.seed = seed;
  o.frames = frames;
  o.sensor = synth::sensorByName(sensor).config;
  return o;
}

}  // namespace

TEST(SynthSensors, TheCatalogueListsTheSixSensorsAndHdl64IsTheDefault) {
  EXPECT_EQ(synth::sensorNames(), (std::vector<std::string>{"hdl64", "hdl32", "vlp16", "vlp32c", "os1-64", "os1-128"}));
  const synth::SensorConfig& hdl64 = synth::sensorByName("hdl64").config;
  const synth::SensorConfig defaults;
  EXPECT_EQ(hdl64.model, "hdl64");
  EXPECT_TRUE(hdl64.elevations_deg.empty());  // the two-block layout of the defaults
  EXPECT_EQ(hdl64.azimuth_steps, defaults.azimuth_steps);
  EXPECT_EQ(hdl64.max_range_m, defaults.max_range_m);
  EXPECT_EQ(hdl64.min_range_m, defaults.min_range_m);
  EXPECT_EQ(hdl64.range_noise_m, defaults.range_noise_m);
  EXPECT_EQ(hdl64.height_m, 1.73);
  EXPECT_EQ(hdl64.mount_pitch_deg, 0.0);
}

TEST(SynthSensors, EachSensorsBeamsFieldOfViewAndRaysMatchItsDatasheet) {
  for (const Datasheet& sheet : datasheets()) {
    SCOPED_TRACE(sheet.name);
    synth::SensorConfig cfg = synth::sensorByName(sheet.name).config;
    cfg.jitter_deg = 0.0;  // the nominal table
    cfg.dropout = 0.0;
    pcl_pwclo::Rng srng(1), rng(2);
    const synth::SensorModel sensor(cfg, srng);
    const Room room;
    const synth::ScanOutput out = synth::RayCaster(*room.scene, sensor).scan(*room.ego, 0, rng);
    // Every ray returns: beams x columns points.
    const std::size_t beams = sheet.elevations_deg.size();
    EXPECT_EQ(sensor.beams(), static_cast<int>(beams));
    EXPECT_EQ(sensor.columns(), sheet.columns);
    EXPECT_EQ(static_cast<std::size_t>(out.scan.rows()), beams * static_cast<std::size_t>(sheet.columns));
    // The distinct elevations of the points (range noise is along the ray: it keeps the angle).
    std::vector<double> seen;
    for (Eigen::Index i = 0; i < out.scan.rows(); ++i) {
      const double el = elevationDeg(out.scan, i);
      const bool known = std::any_of(seen.begin(), seen.end(), [&](double e) { return std::abs(e - el) < 2e-3; });
      if (!known) seen.push_back(el);
    }
    std::vector<double> expected = sheet.elevations_deg;
    std::sort(expected.begin(), expected.end());
    std::sort(seen.begin(), seen.end());
    ASSERT_EQ(seen.size(), expected.size());
    for (std::size_t b = 0; b < beams; ++b) {
      // HDL-32E: the manual rounds to 0.01 deg (-26.66 for -26.667): the catalogue has its table.
      EXPECT_NEAR(seen[b], expected[b], 1e-3) << "beam " << b;
    }
    EXPECT_NEAR(seen.back() - seen.front(), sheet.fov_deg, 0.011);
  }
}

TEST(SynthSensors, EverySensorIsDeterministicAndTheSensorsDiffer) {
  std::set<std::string> scans;
  for (const std::string& name : synth::sensorNames()) {
    const synth::World a(parking(name)), b(parking(name));
    const std::string bytes = scanBytes(a.scan(1));
    EXPECT_EQ(bytes, scanBytes(b.scan(1))) << name;
    scans.insert(bytes);
    EXPECT_EQ(a.sensor().config().model, name);
  }
  EXPECT_EQ(scans.size(), synth::sensorNames().size());
}

TEST(SynthSensors, MountHeightShiftsTheGroundInTheSensorFrame) {
  // The same world with the sensor at 1.73 m and at 0.6 m: the vehicle drives the same path, so
  // the sensor is 1.13 m lower and the ground 1.13 m higher in its frame.
  synth::WorldOptions high = parking("hdl64", 3), low = high;
  low.sensor.height_m = 0.6;
  const synth::World wh(high), wl(low);
  for (std::size_t i = 0; i < wh.frames(); ++i) {
    SE3 d = wh.ego().frame(i) - wl.ego().frame(i);
    EXPECT_NEAR(d(2, 3), 1.13, 1e-12);
    d(2, 3) = 0.0;
    EXPECT_LT(d.cwiseAbs().maxCoeff(), 1e-12);  // only the height differs
  }
  for (std::size_t i : {0u, 2u}) {
    std::size_t nh = 0, nl = 0;
    const Eigen::Vector3d ph = groundPlane(wh.scan(i), 4.0, 10.0, &nh), pl = groundPlane(wl.scan(i), 4.0, 10.0, &nl);
    ASSERT_GT(nh, 1000u);
    ASSERT_GT(nl, 1000u);
    EXPECT_NEAR(pl.z() - ph.z(), 1.13, 0.01) << "frame " << i;  // the plane's height under the sensor
    EXPECT_NEAR(ph.z(), -1.73, 0.05) << "frame " << i;          // up to the lot's slope and crown
    EXPECT_NEAR(pl.x(), ph.x(), 0.002) << "frame " << i;        // the same slope
    EXPECT_NEAR(pl.y(), ph.y(), 0.002) << "frame " << i;
  }
}

TEST(SynthSensors, MountPitchTiltsTheSensorAndThePosesAreTheTiltedSensors) {
  synth::WorldOptions level = parking("os1-64", 4), tilted = level;
  const double pitch = 8.0;
  tilted.sensor.mount_pitch_deg = pitch;
  const synth::World wl(level), wt(tilted);
  // The sensor pose is the vehicle pose times Ry(pitch): the relative poses conjugate by it.
  SE3 M = SE3::Identity();
  M.block<3, 3>(0, 0) = Eigen::AngleAxisd(pitch * kDeg, Vec3::UnitY()).toRotationMatrix();
  const std::vector<SE3> pl = wl.lidarPoses(), pt = wt.lidarPoses();
  ASSERT_EQ(pl.size(), pt.size());
  for (std::size_t i = 0; i < pl.size(); ++i) {
    EXPECT_LT((pt[i] - pcl_pwclo::inverse(M) * pl[i] * M).cwiseAbs().maxCoeff(), 1e-9) << "pose " << i;
  }
  for (std::size_t i = 0; i < wt.frames(); ++i) {
    const SE3 D = pcl_pwclo::inverse(wl.ego().frame(i)) * wt.ego().frame(i);
    EXPECT_LT((D - M).cwiseAbs().maxCoeff(), 1e-12) << "frame " << i;
  }
  // Positive pitch tilts the forward beams down: world up leans backwards in the sensor frame,
  // by the pitch (the fitted ground normals differ by Ry(pitch)).
  const Eigen::Vector3d al = groundPlane(wl.scan(1), 3.0, 12.0), at = groundPlane(wt.scan(1), 3.0, 12.0);
  const Vec3 nl = Vec3(-al.x(), -al.y(), 1.0).normalized(), nt = Vec3(-at.x(), -at.y(), 1.0).normalized();
  const Mat3 R = M.block<3, 3>(0, 0);
  EXPECT_LT(std::acos(std::min(1.0, nt.dot(R.transpose() * nl))) / kDeg, 0.1);
  EXPECT_LT(nt.x(), -std::sin((pitch - 1.0) * kDeg));
  // The written poses place the tilted sensor's ground points on the ground surface.
  for (std::size_t i : {0u, 3u}) {
    const synth::ScanOutput out = wt.scan(i);
    const SE3 T = wt.ego().frame(i);
    std::size_t n = 0;
    for (Eigen::Index k = 0; k < out.scan.rows(); ++k) {
      if (out.labels[static_cast<std::size_t>(k)] != pcl_pwclo::kLabelGround) continue;
      const Vec3 w = T.block<3, 3>(0, 0) * Vec3(out.scan(k, 0), out.scan(k, 1), out.scan(k, 2)) + T.block<3, 1>(0, 3);
      // 3 cm range noise: at most ~2.6 cm vertically (sigma) on the steepest beams.
      ASSERT_LT(std::abs(w.z() - wt.ground().height(w.x(), w.y())), 0.15) << "frame " << i << " point " << k;
      ++n;
    }
    EXPECT_GT(n, 20000u);
  }
}

// A sensor mounted backwards (yaw 180) and one turned left and rolled: the poses are the level
// forward mount's conjugated by Rz(yaw) Rx(roll), and the scans are the forward sensor's points
// turned into the mount's frame (the world and the drive do not depend on the mount), which shows
// as the road ahead of the vehicle lying along the sensor's -x (yaw 180) or -y (yaw 90).
TEST(SynthSensors, MountYawAndRollTurnTheSensorAndThePosesAreTheTurnedSensors) {
  const synth::WorldOptions level = parking("os1-64", 6);
  for (const auto& [yaw, roll] : {std::pair{180.0, 0.0}, std::pair{90.0, 6.0}}) {
    synth::WorldOptions turned = level;
    turned.sensor.mount_yaw_deg = yaw;
    turned.sensor.mount_roll_deg = roll;
    const synth::World wl(level), wt(turned);
    SE3 M = SE3::Identity();
    M.block<3, 3>(0, 0) = (Eigen::AngleAxisd(yaw * kDeg, Vec3::UnitZ()) * Eigen::AngleAxisd(roll * kDeg, Vec3::UnitX()))
                              .toRotationMatrix();
    const std::vector<SE3> pl = wl.lidarPoses(), pt = wt.lidarPoses();
    ASSERT_EQ(pl.size(), pt.size());
    for (std::size_t i = 0; i < pl.size(); ++i) {
      EXPECT_LT((pt[i] - pcl_pwclo::inverse(M) * pl[i] * M).cwiseAbs().maxCoeff(), 1e-9) << "yaw " << yaw;
    }
    // The drive between frames 0 and 5 in the turned sensor's frame: the forward sensor's motion
    // (mostly +x) turned by the mount.
    const Vec3 forward = (pcl_pwclo::inverse(pl[0]) * pl[5]).block<3, 1>(0, 3);
    const Vec3 moved = (pcl_pwclo::inverse(pt[0]) * pt[5]).block<3, 1>(0, 3);
    ASSERT_GT(forward.x(), 0.3) << "the parking drive moves forward";
    if (yaw == 180.0) {
      EXPECT_LT(moved.x(), -0.3) << "a backwards sensor sees the drive along its -x";
    } else {
      EXPECT_LT(moved.y(), -0.3) << "a sensor turned left sees the drive along its -y";
    }
    // The turned scans' ground points land on the ground surface through the written poses.
    const synth::ScanOutput out = wt.scan(2);
    const SE3 T = wt.ego().frame(2);
    std::size_t n = 0;
    for (Eigen::Index k = 0; k < out.scan.rows(); ++k) {
      if (out.labels[static_cast<std::size_t>(k)] != pcl_pwclo::kLabelGround) continue;
      const Vec3 w = T.block<3, 3>(0, 0) * Vec3(out.scan(k, 0), out.scan(k, 1), out.scan(k, 2)) + T.block<3, 1>(0, 3);
      ASSERT_LT(std::abs(w.z() - wt.ground().height(w.x(), w.y())), 0.15) << "yaw " << yaw << " point " << k;
      ++n;
    }
    EXPECT_GT(n, 20000u) << "yaw " << yaw;
  }
}

TEST(SynthSensors, BadSensorsAndMountsGiveClearErrors) {
  EXPECT_PWCLO_ERROR(synth::sensorByName("hdl65"), "unknown sensor 'hdl65'");
  EXPECT_PWCLO_ERROR(synth::sensorByName("HDL64"), "hdl64, hdl32, vlp16, vlp32c, os1-64, os1-128");
  pcl_pwclo::Rng rng(1);
  synth::SensorConfig cfg;
  cfg.height_m = -1.0;
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "mount height -1 m");
  cfg.height_m = 0.0;
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "mount height 0 m");
  cfg.height_m = 25.0;
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "--mount-height");
  cfg = {};
  cfg.mount_pitch_deg = 60.0;
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "mount pitch 60 deg");
  cfg.mount_pitch_deg = -45.5;
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "mount pitch -45.5 deg out of range; use -45..45");
  cfg.mount_pitch_deg = std::nan("");
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "mount pitch nan");
  cfg = {};
  cfg.mount_yaw_deg = 200.0;
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "mount yaw 200 deg out of range; use -180..180");
  cfg.mount_yaw_deg = std::nan("");
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "mount yaw nan");
  cfg = {};
  cfg.mount_roll_deg = -50.0;
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "mount roll -50 deg out of range; use -45..45");
  cfg = {};
  cfg.elevations_deg = {2.0, 3.0, -1.0};
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "beam 1 elevation 3 deg is not below beam 0's 2 deg");
  cfg.elevations_deg = {1.0};
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "1 beams");
  cfg.elevations_deg = {95.0, 0.0};
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "elevation 95 deg");
  cfg = {};
  cfg.dark_range_m = 0.0;
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "dark-target range");
  // A world with a bad mount fails before it builds anything.
  synth::WorldOptions o = parking("vlp16");
  o.sensor.height_m = -0.5;
  EXPECT_PWCLO_ERROR(synth::World{o}, "mount height -0.5 m");
}
