#include "pcl_pwclo/synth/sensor_config.h"

#include "synth/sensor.h"

namespace pcl_pwclo::synth {

std::vector<double> nominalElevationsDeg(const SensorConfig& config) {
  return SensorModel::nominalElevationsDeg(config);
}

}  // namespace pcl_pwclo::synth
