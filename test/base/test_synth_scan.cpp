// Scans of the procedural worlds: point counts, the non-ground points the network needs, ground
// consistent with the surface, labels that mark exactly the points on moving objects, rolling
// shutter compensation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "pcl_pwclo/dataset/preprocess.h"
#include "synth/world.h"
#include "test_util.h"

namespace synth = pcl_pwclo::synth;
using pcl_pwclo::SE3;
using pcl_pwclo::Vec3;

namespace {

synth::WorldOptions urban(std::size_t frames, std::uint64_t seed = 1) {
  synth::WorldOptions o;
  o.preset = "urban";
  o.frames = frames;
  o.seed = seed;
  return o;
}

/// Sensor-frame point i of a scan.
Vec3 point(const pcl_pwclo::Scan& s, Eigen::Index i) {
  return {s(i, 0), s(i, 1), s(i, 2)};
}

}  // namespace

TEST(SynthScan, UrbanScansHoldKittiLikePointCountsAndEnoughNonGroundPoints) {
  const synth::World world(urban(40, 3));
  pcl_pwclo::PreprocessOptions crop;  // 60 m x 60 m, ground below -1.18 m removed (as the network does)
  for (std::size_t i = 0; i < world.frames(); i += 6) {
    const synth::ScanOutput out = world.scan(i);
    EXPECT_GE(out.scan.rows(), 100000) << "frame " << i;
    EXPECT_LE(out.scan.rows(), 130000) << "frame " << i;
    EXPECT_EQ(out.labels.size(), static_cast<std::size_t>(out.scan.rows()));
    EXPECT_GE(pcl_pwclo::validPointIndices(out.scan, crop).size(), 15000u) << "frame " << i;
    EXPECT_GE(out.scan.col(3).minCoeff(), 0.0f);
    EXPECT_LE(out.scan.col(3).maxCoeff(), 1.0f);
    EXPECT_TRUE(out.scan.allFinite());
  }
}

TEST(SynthScan, EveryPresetGivesTheNetworkEnoughPoints) {
  for (const std::string preset : {"country", "highway", "corridor", "parking"}) {
    synth::WorldOptions o = urban(30, 2);
    o.preset = preset;
    const synth::World world(o);
    for (std::size_t i = 0; i < world.frames(); i += 10) {
      const synth::ScanOutput out = world.scan(i);
      // The network samples 8,192; open country and highways hold fewer than streets (~11k-14k at
      // the sparsest, ~19k on average).
      EXPECT_GE(pcl_pwclo::validPointIndices(out.scan, {}).size(), 10000u) << preset << " frame " << i;
      EXPECT_GE(out.scan.rows(), 60000) << preset << " frame " << i;
    }
  }
}

TEST(SynthScan, GroundPointsLieOnTheGroundSurface) {
  const synth::World world(urban(10, 4));
  for (std::size_t i : {0u, 9u}) {
    const synth::ScanOutput out = world.scan(i);
    const SE3 T = world.ego().frame(i);
    std::size_t n = 0, near_sensor = 0;
    double near_sum = 0.0;
    for (Eigen::Index k = 0; k < out.scan.rows(); ++k) {
      if (out.labels[static_cast<std::size_t>(k)] != pcl_pwclo::kLabelGround) continue;
      const Vec3 p = point(out.scan, k);
      const Vec3 w = T.block<3, 3>(0, 0) * p + T.block<3, 1>(0, 3);
      // Range noise (sigma 2 cm along the ray) moves a point at most ~1 cm vertically (sigma).
      const double dz = w.z() - world.ground().height(w.x(), w.y());
      if (std::abs(dz) > 0.06) {
        // Allowed only at the curb step (0.13 m).
        EXPECT_LT(std::abs(dz), world.preset().curb_height_m + 0.06) << "frame " << i << " point " << k;
      } else {
        ++n;
      }
      if (std::hypot(p.x(), p.y()) < 6.0 && std::abs(p.y()) < 1.5) {
        near_sum += p.z();
        ++near_sensor;
      }
    }
    EXPECT_GT(n, 20000u);
    ASSERT_GT(near_sensor, 100u);
    // Right under the car the road is 1.73 m down (up to the road's slope and the body's pitch).
    EXPECT_NEAR(near_sum / static_cast<double>(near_sensor), -1.73, 0.05);
  }
}

TEST(SynthScan, LabelsMarkExactlyThePointsOnMovingObjects) {
  for (const std::string preset : {"urban", "parking"}) {  // parking: pedestrians too
    SCOPED_TRACE(preset);
    synth::WorldOptions options = urban(30, 5);
    options.preset = preset;
    const synth::World world(options);
    std::size_t moving_points = 0;
    for (std::size_t i = 0; i < world.frames(); i += 3) {
      const synth::ScanOutput out = world.scan(i);
      const SE3 T = world.ego().frame(i);
      const Vec3 o = T.block<3, 1>(0, 3);
      const double time = static_cast<double>(i) * world.ego().period();
      for (Eigen::Index k = 0; k < out.scan.rows(); ++k) {
        const Vec3 p = point(out.scan, k);
        const double range = p.norm();
        const Vec3 d = T.block<3, 3>(0, 0) * (p / range);
        double t = 0.0;
        std::uint32_t label = 0;
        const bool hit = world.caster().castMovingOnly(o, d, time, t, label);
        const std::uint32_t got = out.labels[static_cast<std::size_t>(k)];
        if (got >= pcl_pwclo::kLabelMovingFirst) {
          ++moving_points;
          ASSERT_TRUE(hit) << "frame " << i << " point " << k;
          EXPECT_EQ(label, got);
          EXPECT_NEAR(t, range, 0.12);  // 6 sigma of the range noise
        } else if (hit) {
          // A moving object on this ray must lie behind the point.
          EXPECT_GT(t, range - 0.12) << "frame " << i << " point " << k << " label " << got;
        }
      }
    }
    EXPECT_GT(moving_points, 500u);
  }
}

TEST(SynthScan, NoMovingObjectsMeansNoMovingLabels) {
  synth::WorldOptions o = urban(3, 5);
  o.moving_objects = false;
  const synth::World world(o);
  EXPECT_TRUE(world.scene().movingBodies().empty());
  const synth::ScanOutput out = world.scan(2);
  for (std::uint32_t l : out.labels) EXPECT_LT(l, pcl_pwclo::kLabelMovingFirst);
}

TEST(SynthScan, RollingShutterCompensatesTheEgoMotionForStaticGeometry) {
  synth::WorldOptions o = urban(6, 6);
  o.moving_objects = false;
  o.sensor.rolling_shutter = true;
  const synth::World rolling(o);
  o.sensor.rolling_shutter = false;
  const synth::World instant(o);
  const std::size_t i = 4;
  const SE3 T = instant.ego().frame(i);
  const double speed = (instant.ego().frame(i + 1).block<3, 1>(0, 3) - T.block<3, 1>(0, 3)).norm() / 0.1;
  ASSERT_GT(speed, 3.0);  // moving: 15+ cm of travel within the sweep

  // The instantaneous scan's points in a hash grid of 10 cm cells.
  const synth::ScanOutput a = instant.scan(i), b = rolling.scan(i);
  std::unordered_map<std::int64_t, std::vector<Vec3>> grid;
  const auto key = [](const Vec3& p, int dx, int dy, int dz) {
    const auto c = [](double v, int d) { return static_cast<std::int64_t>(std::floor(v / 0.1)) + d + (1 << 20); };
    return (c(p.x(), dx) << 42) ^ (c(p.y(), dy) << 21) ^ c(p.z(), dz);
  };
  for (Eigen::Index k = 0; k < a.scan.rows(); ++k) grid[key(point(a.scan, k), 0, 0, 0)].push_back(point(a.scan, k));
  // Static geometry in the compensated rolling-shutter scan sits where the instantaneous scan has it.
  std::vector<double> nearest;
  for (Eigen::Index k = 0; k < b.scan.rows(); k += 5) {
    const Vec3 p = point(b.scan, k);
    if (b.labels[static_cast<std::size_t>(k)] == pcl_pwclo::kLabelGround || p.norm() > 40.0) continue;
    double best = 0.2;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(key(p, dx, dy, dz));
          if (it == grid.end()) continue;
          for (const Vec3& q : it->second) best = std::min(best, (q - p).norm());
        }
    nearest.push_back(best);
  }
  ASSERT_GT(nearest.size(), 3000u);
  std::sort(nearest.begin(), nearest.end());
  // Uncompensated, the ego's 0.3+ m of travel within the sweep would shift them by ~0.1-0.3 m;
  // foliage and windows (random depths) make the tail.
  EXPECT_LT(nearest[nearest.size() / 2], 0.04);
  EXPECT_LT(nearest[nearest.size() * 7 / 10], 0.08);
}

TEST(SynthScan, RollingShutterLeavesMovingObjectsSmeared) {
  synth::WorldOptions o = urban(12, 7);
  o.sensor.rolling_shutter = true;
  const synth::World world(o);
  std::size_t moving = 0, off = 0;
  for (std::size_t i = 2; i < world.frames(); i += 3) {
    const synth::ScanOutput out = world.scan(i);
    const SE3 T = world.ego().frame(i);
    const Vec3 o_frame = T.block<3, 1>(0, 3);
    const double time = static_cast<double>(i) * world.ego().period();
    for (Eigen::Index k = 0; k < out.scan.rows(); ++k) {
      if (out.labels[static_cast<std::size_t>(k)] < pcl_pwclo::kLabelMovingFirst) continue;
      ++moving;
      // Where is the object at the frame time along this point's line of sight?
      const Vec3 w = T.block<3, 3>(0, 0) * point(out.scan, k) + o_frame;
      const double range = (w - o_frame).norm();
      double t = 0.0;
      std::uint32_t label = 0;
      if (!world.caster().castMovingOnly(o_frame, (w - o_frame) / range, time, t, label) || std::abs(t - range) > 0.1)
        ++off;
    }
  }
  ASSERT_GT(moving, 300u);
  // Points fired before or after mid-sweep caught the objects elsewhere: a good part of them lie
  // off the objects' frame-time surfaces (static geometry is exact; see above).
  EXPECT_GT(static_cast<double>(off) / static_cast<double>(moving), 0.1) << off << " of " << moving;
}
