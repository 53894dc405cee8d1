// Procedural scenery and traffic along a route (docs/spec/synthetic-lidar.md §3.1-§3.4): building
// facades of varied setback, height and relief with glass windows, poles and signs, trees and
// bushes, walls, fences, guard rails and noise barriers, parked cars; moving cars (oncoming,
// overtaking, a lead car, crossing at side streets) and cyclists. Everything is placed along the
// whole route before the first frame, checked against the road and against what stands already.
// Each environment in its own file (synth/environments.h), their shared Placer in synth/placer.h,
// the traffic in synth/traffic.h.
#pragma once

#include "pcl_pwclo/util/random.h"
#include "synth/preset.h"
#include "synth/road_raster.h"
#include "synth/scene.h"

namespace pcl_pwclo::synth {

struct SceneOptions {
  bool moving_objects = true;
  /// Multiplies the preset's traffic densities (oncoming, same-direction, cyclists, pedestrians
  /// per km) and the chances of a crossing car per side street; the cars ahead of and behind the
  /// ego vehicle stay as they are: WorldOptions::traffic_scale.
  double traffic_scale = 1.0;
};

/// Fills `scene` with the preset's scenery along the route of the scene's plan, and with traffic
/// (unless options.moving_objects is false). `raster` holds the route and receives the
/// occupancy of what is placed. Calls scene.buildIndex().
void populateScene(Scene& scene, RoadRaster& raster, const Preset& preset, const SceneOptions& options, Rng& rng);

}  // namespace pcl_pwclo::synth
