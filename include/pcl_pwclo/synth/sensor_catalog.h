// The LiDARs pwclo_synth --sensor simulates, with the figures of each maker's datasheet and user
// manual (docs/synthetic-data.md, "Sensors", has a table per sensor with the sources and says
// which figures are the maker's and which are ours): Velodyne HDL-64E (the default: KITTI's
// sensor), HDL-32E, VLP-16 (Puck), VLP-32C (Ultra Puck), Ouster OS1-64 and OS1-128.
#pragma once

#include <string>
#include <vector>

#include "pcl_pwclo/synth/sensor_config.h"

namespace pcl_pwclo::synth {

struct SensorSpec {
  std::string name;     ///< the --sensor value, e.g. "vlp16"
  std::string model;    ///< the maker's name, e.g. "Velodyne VLP-16 (Puck)"
  SensorConfig config;  ///< its beams, columns, ranges and noise at 10 Hz, mounted at the defaults
};

/// hdl64 (SensorConfig's defaults, bit for bit), hdl32, vlp16, vlp32c, os1-64 or os1-128. Throws
/// pcl_pwclo::Error naming the value and the choices for any other name.
const SensorSpec& sensorByName(const std::string& name);
std::vector<std::string> sensorNames();

}  // namespace pcl_pwclo::synth
