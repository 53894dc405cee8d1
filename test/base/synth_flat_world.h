// A flat, empty test world for the sensor tests: the route is a straight road, nothing stands on
// it (until a test adds bodies and calls scene->buildIndex()), and the sensor sits still at
// `height_m` above the ground at the origin.
#pragma once

#include <memory>
#include <vector>

#include "synth/raycast.h"

namespace pcl_pwclo::test_util {

struct FlatWorld {
  pcl_pwclo::synth::DrivePlan plan;
  pcl_pwclo::synth::RoadRaster raster;
  std::unique_ptr<pcl_pwclo::synth::Ground> ground;
  std::unique_ptr<pcl_pwclo::synth::Scene> scene;
  std::unique_ptr<pcl_pwclo::synth::EgoTrajectory> ego;

  explicit FlatWorld(double crown = 0.0, double height_m = 1.73) {
    namespace synth = pcl_pwclo::synth;
    plan.route.main = synth::Lane({{-300.0, 0.0}, {300.0, 0.0}});
    plan.states.assign(4, synth::PlanarState{});
    raster.addLane(plan.route.main);
    synth::GroundConfig gc;
    gc.crown_slope = crown;
    gc.curb_height_m = 0.0;
    ground = std::make_unique<synth::Ground>(synth::Terrain::flat(), raster, gc);
    scene = std::make_unique<synth::Scene>(plan, *ground);
    scene->buildIndex();
    pcl_pwclo::SE3 T = pcl_pwclo::SE3::Identity();
    T(2, 3) = height_m;
    ego = std::make_unique<synth::EgoTrajectory>(std::vector<pcl_pwclo::SE3>(4, T), 0.1);
  }
};

}  // namespace pcl_pwclo::test_util
