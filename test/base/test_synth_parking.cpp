// The parking preset: slow driving along aisles between perpendicular parked cars, pillars and
// walls, with pedestrians walking: a close-range scene (most non-ground returns within a few
// metres, where urban streets put them beyond 8 m) whose pedestrians are moving objects.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "pcl_pwclo/synth/sensor_catalog.h"
#include "synth/world.h"
#include "test_util.h"

namespace synth = pcl_pwclo::synth;
using pcl_pwclo::Vec3;

namespace {

synth::WorldOptions options(const std::string& preset, const std::string& sensor, double height_m) {
  synth::WorldOptions o;
  o.preset = preset;
  o.seed = 5;
  o.frames = 200;
  o.sensor = synth::sensorByName(sensor).config;
  o.sensor.height_m = height_m;
  return o;
}

/// The median over frames 0, 10, 20, ... of each scan's median range, of all its points and of
/// its non-ground points.
std::pair<double, double> typicalRanges(const synth::World& world) {
  const auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  std::vector<double> all_medians, object_medians;
  for (std::size_t i = 0; i < world.frames(); i += 10) {
    const synth::ScanOutput out = world.scan(i);
    std::vector<double> all, objects;
    for (Eigen::Index k = 0; k < out.scan.rows(); ++k) {
      all.push_back(out.scan.row(k).head<3>().norm());
      if (out.labels[static_cast<std::size_t>(k)] != pcl_pwclo::kLabelGround) objects.push_back(all.back());
    }
    all_medians.push_back(median(all));
    object_medians.push_back(median(objects));
  }
  return {median(all_medians), median(object_medians)};
}

/// The extent of a body's parts in its own frame.
Vec3 extent(const synth::Scene& scene, const synth::Body& body) {
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  for (std::uint32_t i = 0; i < body.part_count; ++i) {
    lo = lo.cwiseMin(scene.parts()[body.first_part + i].lo);
    hi = hi.cwiseMax(scene.parts()[body.first_part + i].hi);
  }
  return hi - lo;
}

}  // namespace

TEST(SynthParking, MostReturnsLieWithinAFewMetres) {
  // A VLP-16 on a small robot (0.6 m) in the lot and on urban streets (measured, seed 5: all points
  // 3.68 m against 5.81 m, non-ground points 4.21 m against 11.38 m).
  const auto [parking_all, parking_objects] = typicalRanges(synth::World(options("parking", "vlp16", 0.6)));
  const auto [urban_all, urban_objects] = typicalRanges(synth::World(options("urban", "vlp16", 0.6)));
  std::printf("median range, all / non-ground points: parking %.2f / %.2f m, urban %.2f / %.2f m\n", parking_all,
              parking_objects, urban_all, urban_objects);
  EXPECT_LT(parking_all, 4.0);
  EXPECT_LT(parking_objects, 6.0);
  EXPECT_GT(urban_all, 5.0);
  EXPECT_GT(urban_objects, 9.0);
}

TEST(SynthParking, RowsOfPerpendicularCarsPillarsAndWalkingPedestrians) {
  const synth::World world(options("parking", "hdl64", 1.73));
  const synth::Scene& scene = world.scene();
  std::size_t perpendicular_cars = 0, pillars = 0, pedestrians = 0;
  for (const synth::Body& body : scene.bodies()) {
    const Vec3 e = extent(scene, body);
    if (body.motion < 0) {
      // A car turned into a bay: 4.2-5.6 m long across the aisle (body y), 1.7-2.1 m wide.
      if (e.y() > 4.1 && e.y() < 5.7 && e.x() > 1.6 && e.x() < 2.2) ++perpendicular_cars;
      if (std::abs(e.x() - 0.4) < 1e-9 && std::abs(e.y() - 0.4) < 1e-9 && e.z() > 3.0)
        ++pillars;  // 0.5 m below ground + 2.6-3.2 m
    } else if (e.z() < 2.0 && e.x() < 0.4) {
      ++pedestrians;  // 1.55-1.95 m tall, 0.16-0.3 m deep
      const synth::Motion& m = scene.motions()[static_cast<std::size_t>(body.motion)];
      EXPECT_GE(m.speed_mps, 0.8);
      EXPECT_LE(m.speed_mps, 1.6);
    }
  }
  EXPECT_GT(perpendicular_cars, 30u);
  EXPECT_GT(pillars, 10u);
  EXPECT_GT(pedestrians, 5u);
  // Pedestrians are moving objects: some of their points carry their labels (the labels are
  // checked ray by ray in test_synth_scan).
  std::size_t pedestrian_points = 0;
  for (std::size_t i = 0; i < world.frames(); i += 20) {
    const synth::ScanOutput out = world.scan(i);
    for (std::uint32_t label : out.labels) {
      if (label < pcl_pwclo::kLabelMovingFirst) continue;
      const synth::Body& body = scene.bodies()[scene.movingBodies()[label - pcl_pwclo::kLabelMovingFirst]];
      if (extent(scene, body).z() < 2.0 && extent(scene, body).x() < 0.4) ++pedestrian_points;
    }
  }
  EXPECT_GT(pedestrian_points, 200u);
}
