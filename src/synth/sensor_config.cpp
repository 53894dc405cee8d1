#include "pcl_pwclo/synth/sensor_config.h"

#include "synth/sensor.h"

namespace pwclo::synth {

std::vector<double> nominalElevationsDeg(const SensorConfig& config) {
  return SensorModel::nominalElevationsDeg(config);
}

}  // namespace pwclo::synth
