#include "pcl_pwclo/synth/sensor_catalog.h"

#include <utility>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::synth {
namespace {

/// n elevations evenly from `top` down to `bottom` degrees (for makers that give only the field
/// of view and the beam count).
std::vector<double> evenly(double top, double bottom, int n) {
  std::vector<double> deg;
  for (int i = 0; i < n; ++i) deg.push_back(top + (bottom - top) * i / (n - 1));
  return deg;
}

// Every sensor turns at 10 Hz (SensorConfig::period_s), the rate the KITTI HDL-64E ran at, and
// keeps the default 7 % random drop-outs and 0.05 deg per-laser jitter (no maker gives either).

SensorSpec hdl64() {
  // HDL-64E S2 datasheet: +2 .. -24.8 deg in two blocks, ~1.333 M points/s, 120 m (cars, foliage)
  // and 50 m (pavement), < 2 cm (1 sigma). The defaults of SensorConfig.
  return {"hdl64", "Velodyne HDL-64E S2/S3", SensorConfig{}};
}

/// A Velodyne: its table, azimuth steps at 10 Hz, bright-target range and noise. None gives a
/// dark-target range (the HDL-64E's ratio, 1/3, is used) or a minimum range (0.5 m, ours).
SensorConfig velodyne(const char* model, std::vector<double> elevations_deg, int azimuth_steps, double max_range_m,
                      double range_noise_m) {
  SensorConfig c;
  c.model = model;
  c.elevations_deg = std::move(elevations_deg);
  c.azimuth_steps = azimuth_steps;
  c.max_range_m = max_range_m;
  c.dark_range_m = max_range_m / 3.0;
  c.min_range_m = 0.5;
  c.range_noise_m = range_noise_m;
  return c;
}

SensorSpec hdl32() {
  // HDL-32E user manual, firing-order table: 32 lasers +10.67 .. -30.67 deg, 1.33 deg apart;
  // datasheet: ~695,000 points/s (-> 2172 per laser per turn at 10 Hz, 0.166 deg), up to 100 m,
  // +-2 cm typical. (The manual's "valid data range" starts at 5 cm.)
  return {"hdl32", "Velodyne HDL-32E",
          velodyne("hdl32", {10.67,  9.33,   8.00,   6.67,   5.33,   4.00,   2.67,   1.33,   0.00,   -1.33,  -2.67,
                             -4.00,  -5.33,  -6.66,  -8.00,  -9.33,  -10.67, -12.00, -13.33, -14.67, -16.00, -17.33,
                             -18.67, -20.00, -21.33, -22.67, -24.00, -25.33, -26.66, -28.00, -29.33, -30.67},
                   2172, 100.0, 0.02)};
}

SensorSpec vlp16() {
  // VLP-16 datasheet and user manual: 16 lasers +15 .. -15 deg, 2 deg apart; azimuth resolution
  // 0.1-0.4 deg at 5-20 Hz (0.2 deg, 1800 steps, at 10 Hz); up to 100 m; +-3 cm typical.
  return {"vlp16", "Velodyne VLP-16 (Puck)", velodyne("vlp16", evenly(15.0, -15.0, 16), 1800, 100.0, 0.03)};
}

SensorSpec vlp32c() {
  // VLP-32C user manual, laser table: 32 lasers +15 .. -25 deg, densest (1/3 deg) around the
  // horizon; azimuth resolution 0.1-0.4 deg at 5-20 Hz (0.2 deg, 1800 steps, at 10 Hz); up to
  // 200 m; +-3 cm typical.
  return {"vlp32c", "Velodyne VLP-32C (Ultra Puck)",
          velodyne("vlp32c", {15.0,   10.333, 7.0,    4.667,  3.333,  2.333,  1.667,  1.333,  1.0,     0.667, 0.333,
                              0.0,    -0.333, -0.667, -1.0,   -1.333, -1.667, -2.0,   -2.333, -2.667,  -3.0,  -3.333,
                              -3.667, -4.0,   -4.667, -5.333, -6.148, -7.254, -8.843, -11.31, -15.639, -25.0},
                   1800, 200.0, 0.03)};
}

SensorConfig os1(int beams, double half_fov_deg) {
  // Ouster OS1 (Gen 1) datasheet: 0.8-120 m at 80 % and 0.8-40 m at 10 % reflectivity; 2048,
  // 1024 or 512 columns at 10 Hz (2048: the datasheet's points per second); range repeatability
  // +-1.5 cm (SNR > 250) to +-3 cm (SNR 100), 1 sigma: 3 cm. Only the field of view is given: the
  // beams are spaced evenly (each unit's beam_altitude_angles differ slightly).
  SensorConfig c;
  c.elevations_deg = evenly(half_fov_deg, -half_fov_deg, beams);
  c.azimuth_steps = 2048;
  c.max_range_m = 120.0;
  c.dark_range_m = 40.0;
  c.min_range_m = 0.8;
  c.range_noise_m = 0.03;
  return c;
}

SensorSpec os1_64() {
  SensorConfig c = os1(64, 16.6);  // +16.6 .. -16.6 deg (33.2 deg)
  c.model = "os1-64";
  return {"os1-64", "Ouster OS1-64 (Gen 1)", c};
}

SensorSpec os1_128() {
  SensorConfig c = os1(128, 22.5);  // +22.5 .. -22.5 deg (45 deg)
  c.model = "os1-128";
  return {"os1-128", "Ouster OS1-128 (Gen 1)", c};
}

const std::vector<SensorSpec>& allSensors() {
  static const std::vector<SensorSpec> sensors = {hdl64(), hdl32(), vlp16(), vlp32c(), os1_64(), os1_128()};
  return sensors;
}

}  // namespace

const SensorSpec& sensorByName(const std::string& name) {
  for (const auto& s : allSensors()) {
    if (s.name == name) return s;
  }
  std::string choices;
  for (const auto& s : allSensors()) choices += (choices.empty() ? "" : ", ") + s.name;
  throw Error("unknown sensor '" + name + "'; choose one of " + choices);
}

std::vector<std::string> sensorNames() {
  std::vector<std::string> names;
  for (const auto& s : allSensors()) names.push_back(s.name);
  return names;
}

}  // namespace pcl_pwclo::synth
