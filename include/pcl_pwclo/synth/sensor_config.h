// The configuration of one simulated spinning LiDAR (pwclo_synth --sensor, --mount-height,
// --mount-pitch, --min-range): beams, columns, ranges, noise and mount. The sensor model that
// draws rays from it is internal to the generator (src/synth/sensor.h); the catalogue of real
// sensors is sensor_catalog.h. The defaults are the Velodyne HDL-64E as mounted on the KITTI car
// (docs/synthetic-data.md, "Sensor"; docs/spec/synthetic-lidar.md §2).
#pragma once

#include <string>
#include <vector>

namespace pcl_pwclo::synth {

/// The HDL-64E's elevation layouts (used when SensorConfig::elevations_deg is empty).
enum class BeamLayout {
  TwoBlock,  ///< 32 beams +2.0 .. -8.33 deg and 32 beams -8.83 .. -24.8 deg (the real unit)
  Uniform    ///< 64 beams evenly from +2.0 to -24.8 deg (as CARLA and most simulators do)
};

struct SensorConfig {
  std::string model = "hdl64";  ///< the catalogue name (sensor_catalog.h), written to synth.txt
  BeamLayout layout = BeamLayout::TwoBlock;
  /// The nominal beam elevations in degrees, highest first; empty: the HDL-64E's `layout`.
  std::vector<double> elevations_deg;
  double jitter_deg = 0.05;     ///< per-laser elevation offset, uniform in +-jitter (drawn once)
  int azimuth_steps = 2083;     ///< firings per laser per revolution (1.333 M points/s at 10 Hz)
  double max_range_m = 120.0;   ///< for bright targets (80 % reflectivity)
  double dark_range_m = 40.0;   ///< for dark ones (~10 %); grazing or dark surfaces lie between
  double min_range_m = 2.0;     ///< closer returns are discarded
  double range_noise_m = 0.02;  ///< sigma along the ray
  double dropout = 0.07;        ///< random no-return probability per ray
  double height_m = 1.73;       ///< mount height: the sensor origin above the road under it
  /// Mount pitch about the sensor's y (left) axis, right-handed: positive tilts the forward beams
  /// down towards the road. The written poses are those of the pitched sensor.
  double mount_pitch_deg = 0.0;
  /// Mount yaw about the sensor's z (up) axis, right-handed, applied before the pitch: 180 points
  /// the sensor's x axis backwards, 90 to the vehicle's left (the vehicle drives along the
  /// sensor's -y). The written poses are those of the yawed sensor.
  double mount_yaw_deg = 0.0;
  /// Mount roll about the sensor's x axis, right-handed, applied after the pitch: positive lowers
  /// the sensor's left side (-45..45).
  double mount_roll_deg = 0.0;
  double period_s = 0.1;         ///< one revolution (10 Hz)
  bool rolling_shutter = false;  ///< fire each column at its own time, then compensate ego motion
  /// With rolling_shutter: leave each point in the sensor frame of its firing time, uncompensated,
  /// as a real sensor gives it (deskewing is then the user's: geometric/deskew.h).
  bool rolling_shutter_raw = false;
};

/// The nominal beam elevations of `config` in degrees, highest first (its elevations_deg, or the
/// HDL-64E's `layout`), before the per-laser jitter.
std::vector<double> nominalElevationsDeg(const SensorConfig& config);

}  // namespace pcl_pwclo::synth
