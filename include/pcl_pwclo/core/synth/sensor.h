// A spinning multi-beam LiDAR: its beam elevation table, azimuth steps per revolution, rotation
// period, range limits, range noise and drop-outs, and how it is mounted (height above the road,
// pitch). The defaults are the Velodyne HDL-64E as mounted on the KITTI car (docs/synthetic-data.md,
// "Sensor"; docs/spec/synthetic-lidar.md §2): 64 beams in two blocks, ~2,083 azimuth steps per
// revolution at 10 Hz, 120 m range, 2 cm range noise, drop-outs, 1.73 m above the road. The other
// sensors of pwclo_synth --sensor are in sensor_catalog.h. The sensor frame is x forward, y left, z up.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pcl_pwclo/core/random.h"

namespace pwclo::synth {

/// The HDL-64E's elevation layouts (used when SensorConfig::elevations_deg is empty).
enum class BeamLayout {
  TwoBlock,  ///< 32 beams +2.0 .. -8.33 deg and 32 beams -8.83 .. -24.8 deg (the real unit)
  Uniform    ///< 64 beams evenly from +2.0 to -24.8 deg (as CARLA and most simulators do)
};

struct SensorConfig {
  std::string model = "hdl64";   ///< the catalogue name (sensor_catalog.h), written to synth.txt
  BeamLayout layout = BeamLayout::TwoBlock;
  /// The nominal beam elevations in degrees, highest first; empty: the HDL-64E's `layout`.
  std::vector<double> elevations_deg;
  double jitter_deg = 0.05;      ///< per-laser elevation offset, uniform in +-jitter (drawn once)
  int azimuth_steps = 2083;      ///< firings per laser per revolution (1.333 M points/s at 10 Hz)
  double max_range_m = 120.0;    ///< for bright targets (80 % reflectivity)
  double dark_range_m = 40.0;    ///< for dark ones (~10 %); grazing or dark surfaces lie between
  double min_range_m = 2.0;      ///< closer returns are discarded
  double range_noise_m = 0.02;   ///< sigma along the ray
  double dropout = 0.07;         ///< random no-return probability per ray
  double height_m = 1.73;        ///< mount height: the sensor origin above the road under it
  /// Mount pitch about the sensor's y (left) axis, right-handed: positive tilts the forward beams
  /// down towards the road. The written poses are those of the pitched sensor.
  double mount_pitch_deg = 0.0;
  double period_s = 0.1;         ///< one revolution (10 Hz)
  bool rolling_shutter = false;  ///< fire each column at its own time, then compensate ego motion
};

/// The beam and column geometry of one sensor (its per-laser jitter is drawn at construction).
class SensorModel {
 public:
  /// Throws pwclo::Error naming the value and the allowed range for a bad configuration
  /// (azimuth steps, range limits, drop-out, elevation table, mount height or pitch).
  SensorModel(const SensorConfig& config, Rng& rng);

  /// The HDL-64E's nominal elevations in degrees for a layout, beam 0 the highest.
  static std::vector<double> nominalElevationsDeg(BeamLayout layout);
  /// The nominal elevations of a configuration: its table, or the HDL-64E's layout.
  static std::vector<double> nominalElevationsDeg(const SensorConfig& config);

  const SensorConfig& config() const { return config_; }
  int beams() const { return static_cast<int>(elevation_.size()); }
  int columns() const { return config_.azimuth_steps; }
  /// Elevation of beam b in radians (nominal + jitter).
  double elevation(int b) const { return elevation_[b]; }
  const std::vector<double>& elevations() const { return elevation_; }
  /// Azimuth of column k in radians: the sweep starts behind the sensor and turns clockwise seen
  /// from above (decreasing atan2(y, x)), as a Velodyne does; forward is mid-sweep.
  double azimuth(int k) const;
  /// Fire time of column k relative to the frame time: (k + 0.5) / N - 0.5 revolutions.
  double columnTimeOffset(int k) const;
  /// Unit ray direction of beam b, column k, in the sensor frame.
  Eigen::Vector3d direction(int b, int k) const;

 private:
  SensorConfig config_;
  std::vector<double> elevation_, cos_el_, sin_el_, cos_az_, sin_az_;
};

}  // namespace pwclo::synth
