// The HDL-64E model and the ray caster on a bare, flat world: beam layout, jitter, column timing,
// elevation angles recovered from the points, ground at -1.73 m within the noise, reflectance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

#include "synth/raycast.h"
#include "synth_flat_world.h"
#include "test_util.h"

namespace synth = pcl_pwclo::synth;
using pcl_pwclo::SE3;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

using pcl_pwclo::test_util::FlatWorld;

}  // namespace

TEST(SynthSensor, TwoBlockLayoutMatchesTheHdl64e) {
  const auto deg = synth::SensorModel::nominalElevationsDeg(synth::BeamLayout::TwoBlock);
  ASSERT_EQ(deg.size(), 64u);
  EXPECT_DOUBLE_EQ(deg[0], 2.0);
  EXPECT_DOUBLE_EQ(deg[31], -8.33);
  EXPECT_DOUBLE_EQ(deg[32], -8.83);
  EXPECT_DOUBLE_EQ(deg[63], -24.8);
  for (int b = 1; b < 32; ++b) EXPECT_NEAR(deg[b - 1] - deg[b], 10.33 / 31.0, 1e-9);
  for (int b = 33; b < 64; ++b) EXPECT_NEAR(deg[b - 1] - deg[b], 15.97 / 31.0, 1e-9);
  const auto uni = synth::SensorModel::nominalElevationsDeg(synth::BeamLayout::Uniform);
  ASSERT_EQ(uni.size(), 64u);
  for (int b = 1; b < 64; ++b) EXPECT_NEAR(uni[b - 1] - uni[b], 26.8 / 63.0, 1e-9);
}

TEST(SynthSensor, JitterStaysWithinItsBoundAndFollowsTheSeed) {
  synth::SensorConfig cfg;
  cfg.jitter_deg = 0.05;
  pcl_pwclo::Rng a(7), b(7), c(8);
  const synth::SensorModel sa(cfg, a), sb(cfg, b), sc(cfg, c);
  const auto nominal = synth::SensorModel::nominalElevationsDeg(cfg.layout);
  bool differs = false;
  for (int k = 0; k < 64; ++k) {
    EXPECT_LE(std::abs(sa.elevation(k) / kDeg - nominal[k]), 0.05 + 1e-12);
    EXPECT_EQ(sa.elevation(k), sb.elevation(k));
    differs = differs || sa.elevation(k) != sc.elevation(k);
  }
  EXPECT_TRUE(differs);
  cfg.jitter_deg = 0.0;
  pcl_pwclo::Rng d(1);
  const synth::SensorModel exact(cfg, d);
  for (int k = 0; k < 64; ++k) EXPECT_NEAR(exact.elevation(k) / kDeg, nominal[k], 1e-12);
}

TEST(SynthSensor, ColumnsSweepClockwiseWithForwardAtMidSweep) {
  synth::SensorConfig cfg;
  pcl_pwclo::Rng rng(1);
  const synth::SensorModel s(cfg, rng);
  const int n = s.columns();
  EXPECT_EQ(n, 2083);
  for (int k = 1; k < n; ++k) EXPECT_LT(s.azimuth(k), s.azimuth(k - 1));
  EXPECT_NEAR(s.columnTimeOffset(0), -0.05, 1e-4);
  EXPECT_NEAR(s.columnTimeOffset(n - 1), 0.05, 1e-4);
  // Forward (azimuth 0) fires at the frame time.
  EXPECT_NEAR(s.azimuth(n / 2), 0.0, 2.0 * 3.14159265 / n);
  EXPECT_NEAR(s.columnTimeOffset(n / 2), 0.0, 0.1 / n);
  EXPECT_NEAR(s.direction(10, 100).norm(), 1.0, 1e-12);
}

TEST(SynthSensor, BadSensorConfigurationsAreRejected) {
  pcl_pwclo::Rng rng(1);
  synth::SensorConfig cfg;
  cfg.azimuth_steps = 0;
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "azimuth steps");
  cfg = {};
  cfg.dropout = 1.0;
  EXPECT_PWCLO_ERROR(synth::SensorModel(cfg, rng), "drop-out");
}

TEST(SynthSensor, FlatGroundLiesAtMinus173WithinTheNoise) {
  FlatWorld world;
  synth::SensorConfig cfg;
  pcl_pwclo::Rng srng(3);
  const synth::SensorModel sensor(cfg, srng);
  const synth::RayCaster caster(*world.scene, sensor);
  pcl_pwclo::Rng rng(5);
  const synth::ScanOutput out = caster.scan(*world.ego, 0, rng);
  ASSERT_GT(out.scan.rows(), 30000);
  double sum = 0.0, worst = 0.0;
  for (Eigen::Index i = 0; i < out.scan.rows(); ++i) {
    EXPECT_EQ(out.labels[static_cast<std::size_t>(i)], pcl_pwclo::kLabelGround);
    const double z = out.scan(i, 2);
    // Noise is along the ray; its vertical part is at most 2 cm * sin(24.8 deg) ~ 0.84 cm (sigma).
    sum += z + 1.73;
    worst = std::max(worst, std::abs(z + 1.73));
  }
  EXPECT_NEAR(sum / static_cast<double>(out.scan.rows()), 0.0, 1e-3);
  EXPECT_LT(worst, 5.0 * 0.02 * std::sin(24.9 * kDeg) + 2e-3);
  // No ground closer than the lowest beam reaches (1.73 / tan 24.8 deg ~ 3.75 m), none above it.
  for (Eigen::Index i = 0; i < out.scan.rows(); ++i) {
    EXPECT_GT(std::hypot(out.scan(i, 0), out.scan(i, 1)), 3.6);
  }
}

TEST(SynthSensor, ElevationAnglesOfThePointsAreTheConfiguredBeams) {
  FlatWorld world;
  // A ring of walls 20 m around the sensor catches the upper beams too.
  for (int k = 0; k < 16; ++k) {
    const double a = 2.0 * 3.14159265358979323846 * k / 16.0;
    world.scene->addStatic({synth::Part::box({-4.5, -0.2, -0.5}, {4.5, 0.2, 12.0}, 0.5f)},
                           {20.0 * std::cos(a), 20.0 * std::sin(a)}, a + 1.5707963267948966, 0.0);
  }
  world.scene->buildIndex();
  synth::SensorConfig cfg;
  cfg.azimuth_steps = 1000;
  pcl_pwclo::Rng srng(11);
  const synth::SensorModel sensor(cfg, srng);
  const synth::RayCaster caster(*world.scene, sensor);
  pcl_pwclo::Rng rng(2);
  const synth::ScanOutput out = caster.scan(*world.ego, 0, rng);
  std::set<int> seen;
  for (Eigen::Index i = 0; i < out.scan.rows(); ++i) {
    const double el = std::atan2(out.scan(i, 2), std::hypot(out.scan(i, 0), out.scan(i, 1)));
    int nearest = 0;
    for (int b = 1; b < 64; ++b) {
      if (std::abs(sensor.elevation(b) - el) < std::abs(sensor.elevation(nearest) - el)) nearest = b;
    }
    // float32 coordinates at up to 120 m: the angle is exact to ~1e-6 rad.
    ASSERT_NEAR(el, sensor.elevation(nearest), 2e-5) << "point " << i;
    seen.insert(nearest);
  }
  EXPECT_EQ(seen.size(), 64u);
}

TEST(SynthSensor, ReflectanceLiesInZeroOne) {
  FlatWorld world;
  world.scene->addStatic({synth::Part::box({-5.0, -0.2, 0.0}, {5.0, 0.2, 3.0}, 0.9f, synth::Surface::Retro)},
                         {8.0, 0.0}, 1.5707963267948966, 0.0);
  world.scene->buildIndex();
  synth::SensorConfig cfg;
  pcl_pwclo::Rng srng(1), rng(2);
  const synth::SensorModel sensor(cfg, srng);
  const synth::ScanOutput out = synth::RayCaster(*world.scene, sensor).scan(*world.ego, 0, rng);
  ASSERT_GT(out.scan.rows(), 0);
  EXPECT_GE(out.scan.col(3).minCoeff(), 0.0f);
  EXPECT_LE(out.scan.col(3).maxCoeff(), 1.0f);
  EXPECT_GT(out.scan.col(3).maxCoeff(), 0.5f);  // the retro-reflective board is bright
}

// An independent check of the ray caster (the byte checksums of test_synth_default_bytes come from
// the generator itself): on the flat world with two boxes (one turned by 0.4 rad), every point is
// on its ray (the direction from the sensor through it) at the range where that ray first meets
// the ground z = 0 or a box, computed here by the slab method, plus the range noise: N(0, 2 cm)
// along the ray. Measured on 103,420 points (8,635 on the boxes): mean +0.018 mm (a standard error
// is 0.062 mm), sd 2.00 cm, none beyond 5.5 sd; the bounds are the noise's (mean within 4 standard
// errors, sd within 3 %, |error| < 5.5 sd: 4e-8 a point). The label says which surface the ray met
// first (ground or static): all 103,420 agree.
TEST(SynthSensor, EveryPointLiesAtTheRangeOfAnIndependentRayCast) {
  FlatWorld world;
  struct Box {
    Eigen::Vector3d lo, hi;
    double x, y, yaw;
  };
  const std::vector<Box> boxes = {{{-2.0, -1.0, 0.0}, {2.0, 1.0, 3.0}, 12.0, 5.0, 0.4},
                                  {{-1.0, -3.0, 0.0}, {1.0, 3.0, 2.0}, -9.0, -4.0, 0.0}};
  for (const Box& b : boxes) world.scene->addStatic({synth::Part::box(b.lo, b.hi, 0.5f)}, {b.x, b.y}, b.yaw, 0.0);
  world.scene->buildIndex();
  synth::SensorConfig cfg;
  pcl_pwclo::Rng srng(3);
  const synth::SensorModel sensor(cfg, srng);
  const synth::RayCaster caster(*world.scene, sensor);
  pcl_pwclo::Rng rng(8);
  const synth::ScanOutput out = caster.scan(*world.ego, 0, rng);
  const Eigen::Vector3d origin(0.0, 0.0, 1.73);  // the sensor in the world (FlatWorld: no rotation)
  // The first hit of origin + t d on a box (slab method in the box's frame), or infinity.
  auto boxHit = [&](const Box& b, const Eigen::Vector3d& d) {
    const double c = std::cos(b.yaw), s = std::sin(b.yaw);
    const Eigen::Vector3d q = origin - Eigen::Vector3d(b.x, b.y, 0.0);
    const Eigen::Vector3d o(c * q.x() + s * q.y(), -s * q.x() + c * q.y(), q.z());
    const Eigen::Vector3d e(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
    double t0 = 0.0, t1 = INFINITY;
    for (int a = 0; a < 3; ++a) {
      const double ta = (b.lo[a] - o[a]) / e[a], tb = (b.hi[a] - o[a]) / e[a];
      t0 = std::max(t0, std::min(ta, tb));
      t1 = std::min(t1, std::max(ta, tb));
    }
    return t0 <= t1 ? t0 : INFINITY;
  };
  const double sigma = cfg.range_noise_m;
  std::size_t on_boxes = 0, beyond = 0, wrong_label = 0;
  double sum = 0.0, sum2 = 0.0;
  const Eigen::Index n = out.scan.rows();
  ASSERT_GT(n, 30000);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p = out.scan.row(i).head<3>().transpose().cast<double>();
    const Eigen::Vector3d d = p.normalized();
    const double ground = d.z() < 0 ? -origin.z() / d.z() : INFINITY;
    double box = INFINITY;
    for (const Box& b : boxes) box = std::min(box, boxHit(b, d));
    const double expected = std::min(ground, box);
    ASSERT_TRUE(std::isfinite(expected)) << "point " << i << " is on no surface: " << p.transpose();
    const double err = p.norm() - expected;
    sum += err;
    sum2 += err * err;
    beyond += std::abs(err) > 5.5 * sigma;
    const bool box_first = box < ground;
    on_boxes += box_first;
    wrong_label += out.labels[std::size_t(i)] != (box_first ? pcl_pwclo::kLabelStatic : pcl_pwclo::kLabelGround);
  }
  const double mean = sum / double(n), sd = std::sqrt(sum2 / double(n) - mean * mean);
  std::printf(
      "[ measured ] %lld points, %zu on the boxes: range error mean %.2e m, sd %.5f m, %zu beyond 5.5 sd, "
      "%zu labels of the other surface\n",
      static_cast<long long>(n), on_boxes, mean, sd, beyond, wrong_label);
  EXPECT_GT(on_boxes, 1000u);  // the boxes are seen
  EXPECT_LT(std::abs(mean), 4.0 * sigma / std::sqrt(double(n)));
  EXPECT_NEAR(sd, sigma, 0.03 * sigma);
  EXPECT_EQ(beyond, 0u);
  EXPECT_EQ(wrong_label, 0u);
}
