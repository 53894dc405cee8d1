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

#include "pcl_pwclo/synth/sensor_config.h"
#include "pcl_pwclo/util/random.h"

namespace pcl_pwclo::synth {

/// The beam and column geometry of one sensor (its per-laser jitter is drawn at construction).
class SensorModel {
 public:
  /// Throws pcl_pwclo::Error naming the value and the allowed range for a bad configuration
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

}  // namespace pcl_pwclo::synth
