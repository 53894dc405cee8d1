#include "synth/sensor.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::synth {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

void linspace(double from, double to, int n, std::vector<double>& out) {
  for (int i = 0; i < n; ++i) out.push_back(from + (to - from) * i / (n - 1));
}

/// A number as the user typed it (%g), for error messages.
std::string text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The mount limits: a sensor on a robot, a car or a mast; a tilt a spinning sensor is mounted at.
constexpr double kMinHeight_m = 0.1, kMaxHeight_m = 10.0, kMaxTilt_deg = 45.0, kMaxYaw_deg = 180.0;

/// A mount angle within +-bound degrees, or an error naming it, the value, the range and the
/// option (`hint`: the option and what a positive value does).
void checkMountAngle(const char* which, double deg, double bound, const char* hint) {
  if (!(std::abs(deg) <= bound)) {
    throw Error(std::string("sensor: mount ") + which + " " + text(deg) + " deg out of range; use -" + text(bound) +
                ".." + text(bound) + " deg (" + hint + ")");
  }
}
constexpr int kMaxBeams = 256;

void checkElevations(const std::vector<double>& deg) {
  if (deg.size() < 2 || deg.size() > static_cast<std::size_t>(kMaxBeams)) {
    throw Error("sensor: an elevation table of " + std::to_string(deg.size()) + " beams; give 2.." +
                std::to_string(kMaxBeams) + " elevations, highest first");
  }
  for (std::size_t b = 0; b < deg.size(); ++b) {
    if (!(std::abs(deg[b]) < 90.0)) {
      throw Error("sensor: beam " + std::to_string(b) + " elevation " + text(deg[b]) + " deg is not in (-90, 90)");
    }
    if (b > 0 && !(deg[b] < deg[b - 1])) {
      throw Error("sensor: beam " + std::to_string(b) + " elevation " + text(deg[b]) + " deg is not below beam " +
                  std::to_string(b - 1) + "'s " + text(deg[b - 1]) + " deg; list the elevations highest first");
    }
  }
}
}  // namespace

std::vector<double> SensorModel::nominalElevationsDeg(BeamLayout layout) {
  std::vector<double> deg;
  if (layout == BeamLayout::TwoBlock) {
    linspace(2.0, -8.33, 32, deg);    // upper block, ~1/3 deg apart
    linspace(-8.83, -24.8, 32, deg);  // lower block, ~1/2 deg apart
  } else {
    linspace(2.0, -24.8, 64, deg);
  }
  return deg;
}

std::vector<double> SensorModel::nominalElevationsDeg(const SensorConfig& config) {
  return config.elevations_deg.empty() ? nominalElevationsDeg(config.layout) : config.elevations_deg;
}

SensorModel::SensorModel(const SensorConfig& config, Rng& rng) : config_(config) {
  if (config.azimuth_steps < 16 || config.azimuth_steps > 100000) {
    throw Error("sensor: azimuth steps " + std::to_string(config.azimuth_steps) +
                " out of range; use 16..100000 (HDL-64E at 10 Hz: about 2083)");
  }
  if (!(config.max_range_m > config.min_range_m) || !(config.min_range_m >= 0.0)) {
    throw Error("sensor: range limits " + std::to_string(config.min_range_m) + ".." +
                std::to_string(config.max_range_m) + " m are not an interval; use e.g. 2..120");
  }
  if (!(config.dropout >= 0.0 && config.dropout < 1.0)) {
    throw Error("sensor: drop-out " + std::to_string(config.dropout) + " must lie in [0, 1)");
  }
  if (!(config.dark_range_m > 0.0)) {
    throw Error("sensor: dark-target range " + text(config.dark_range_m) + " m must be positive");
  }
  if (!(config.height_m >= kMinHeight_m && config.height_m <= kMaxHeight_m)) {
    throw Error("sensor: mount height " + text(config.height_m) + " m out of range; use " + text(kMinHeight_m) + ".." +
                text(kMaxHeight_m) + " m above the road (--mount-height; KITTI's HDL-64E: 1.73)");
  }
  checkMountAngle("pitch", config.mount_pitch_deg, kMaxTilt_deg, "--mount-pitch; positive tilts forward down");
  checkMountAngle("yaw", config.mount_yaw_deg, kMaxYaw_deg, "--mount-yaw; 180 points the sensor's x axis backwards");
  checkMountAngle("roll", config.mount_roll_deg, kMaxTilt_deg, "--mount-roll; positive lowers the left side");
  if (config.rolling_shutter_raw && !config.rolling_shutter) {
    throw Error("sensor: an uncompensated rolling shutter (--rolling-shutter-raw) needs the rolling shutter on");
  }
  const std::vector<double> nominal = nominalElevationsDeg(config);
  checkElevations(nominal);
  for (double deg : nominal) {
    const double jitter = config.jitter_deg > 0.0 ? rng.uniform(-config.jitter_deg, config.jitter_deg) : 0.0;
    const double el = (deg + jitter) * kDeg;
    elevation_.push_back(el);
    cos_el_.push_back(std::cos(el));
    sin_el_.push_back(std::sin(el));
  }
  for (int k = 0; k < config.azimuth_steps; ++k) {
    const double az = azimuth(k);
    cos_az_.push_back(std::cos(az));
    sin_az_.push_back(std::sin(az));
  }
}

double SensorModel::azimuth(int k) const {
  return kPi - 2.0 * kPi * (k + 0.5) / config_.azimuth_steps;
}

double SensorModel::columnTimeOffset(int k) const {
  return ((k + 0.5) / config_.azimuth_steps - 0.5) * config_.period_s;
}

Eigen::Vector3d SensorModel::direction(int b, int k) const {
  return {cos_el_[b] * cos_az_[k], cos_el_[b] * sin_az_[k], sin_el_[b]};
}

}  // namespace pcl_pwclo::synth
