// What determines one synthetic sequence (pwclo_synth's options): the preset, the seed, the
// frames or a trajectory to follow, the traffic and the sensor. The world built from them is
// internal to the generator (src/synth/world.h).
#pragma once

#include <cstdint>
#include <string>

#include "pcl_pwclo/synth/sensor_config.h"

namespace pcl_pwclo::synth {

struct WorldOptions {
  std::string preset = "urban";
  std::uint64_t seed = 1;
  /// Frames to make; 0 with a trajectory file: all its poses from trajectory_start on.
  std::size_t frames = 0;
  /// A KITTI camera-frame pose file to drive along (empty: plan the drive from the preset).
  std::string trajectory_file;
  std::size_t trajectory_start = 0;
  bool moving_objects = true;
  /// Traffic densities x this (pwclo_synth --traffic-scale: crowded scenes, issue 14 item 3): the
  /// preset's moving cars, cyclists and pedestrians per km of route multiplied; 1 (the default)
  /// gives byte-identical files to a generator without the option; 0..20.
  double traffic_scale = 1.0;
  /// Road vibration (pwclo_synth --vibration): every frame's pitch and roll get an independent
  /// normal offset of this standard deviation, in degrees, rendered into the scan like any body
  /// motion (the written poses carry it). A training source of physically rendered pitch and roll
  /// (docs/synthetic-data.md, "Vibration"); 0 (the default) gives byte-identical files to a
  /// generator without the option; 0..2.
  double vibration_deg = 0.0;
  SensorConfig sensor;
};

}  // namespace pcl_pwclo::synth
