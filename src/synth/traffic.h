// The moving objects of a scene (docs/spec/synthetic-lidar.md §3.3): oncoming and same-direction cars, a lead
// car and one behind, cyclists, and cars and pedestrians crossing at side streets.
#pragma once

#include "pcl_pwclo/util/random.h"
#include "synth/preset.h"
#include "synth/scene.h"

namespace pcl_pwclo::synth::detail {

/// Adds the preset's traffic along the route of the scene's plan, its densities x `scale`
/// (SceneOptions::traffic_scale).
void addTraffic(Scene& scene, const Preset& preset, double scale, Rng& rng);

}  // namespace pcl_pwclo::synth::detail
