#include "synth/preset.h"

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::synth {
namespace {

Preset urban() {
  Preset p;  // the defaults are the urban preset
  p.name = "urban";
  return p;
}

Preset country() {
  Preset p;
  p.name = "country";
  p.environment = Environment::Country;
  p.cruise_min_mps = 11.0, p.cruise_max_mps = 15.0;
  p.straight_min_m = 80.0, p.straight_max_m = 300.0;
  p.turn_radius_min_m = 40.0, p.turn_radius_max_m = 150.0;
  p.turn_angle_min_deg = 15.0, p.turn_angle_max_deg = 70.0;
  p.stop_probability = 0.1;
  p.crossing_spacing_min_m = 200.0, p.crossing_spacing_max_m = 400.0;
  p.shoulder_m = 1.0, p.sidewalk_m = 0.0, p.curb_height_m = 0.0;
  p.parked_occupancy_min = 0.0, p.parked_occupancy_max = 0.0;
  p.oncoming_per_km = 6.0;
  p.cyclists_per_km = 1.0;
  p.lead_car_probability = 0.5;
  p.crossing_car_probability = 0.4;
  p.traffic_speed_min_mps = 10.0, p.traffic_speed_max_mps = 16.0;
  return p;
}

Preset highway() {
  Preset p;
  p.name = "highway";
  p.environment = Environment::Highway;
  p.cruise_min_mps = 20.0, p.cruise_max_mps = 30.0;
  p.accel_mps2 = 1.2, p.decel_mps2 = 2.0, p.lateral_accel_mps2 = 2.0;
  p.straight_min_m = 200.0, p.straight_max_m = 800.0;
  p.turn_radius_min_m = 400.0, p.turn_radius_max_m = 1200.0;
  p.turn_angle_min_deg = 5.0, p.turn_angle_max_deg = 30.0;
  p.stop_probability = 0.0;
  p.crossing_spacing_min_m = 0.0, p.crossing_spacing_max_m = 0.0;
  p.median_m = 0.6, p.lanes_per_direction = 2, p.ego_lane = 1;
  p.shoulder_m = 2.5, p.sidewalk_m = 0.0, p.curb_height_m = 0.0;
  p.parked_occupancy_min = 0.0, p.parked_occupancy_max = 0.0;
  p.oncoming_per_km = 15.0;
  p.same_direction_per_km = 8.0;
  p.cyclists_per_km = 0.0;
  p.lead_car_probability = 0.6;
  p.crossing_car_probability = 0.0;
  p.traffic_speed_min_mps = 20.0, p.traffic_speed_max_mps = 33.0;
  return p;
}

Preset corridor() {
  Preset p = country();
  p.name = "corridor";
  p.environment = Environment::Corridor;
  p.turn_radius_min_m = 200.0, p.turn_radius_max_m = 600.0;
  p.turn_angle_min_deg = 5.0, p.turn_angle_max_deg = 30.0;
  p.stop_probability = 0.0;
  p.crossing_spacing_min_m = 0.0, p.crossing_spacing_max_m = 0.0;
  p.oncoming_per_km = 3.0;
  p.cyclists_per_km = 0.0;
  p.lead_car_probability = 0.0;
  return p;
}

/// A parking lot or deck: slow driving along 6 m aisles, 90-degree corners into the next aisle,
/// cross aisles every 25-45 m, stops for pedestrians; everything within a few metres.
Preset parking() {
  Preset p;
  p.name = "parking";
  p.environment = Environment::Parking;
  p.cruise_min_mps = 1.5, p.cruise_max_mps = 3.0;
  p.accel_mps2 = 1.0, p.decel_mps2 = 1.5, p.lateral_accel_mps2 = 1.5;
  p.straight_min_m = 30.0, p.straight_max_m = 80.0;
  p.turn_radius_min_m = 5.0, p.turn_radius_max_m = 8.0;
  p.turn_angle_min_deg = 80.0, p.turn_angle_max_deg = 95.0;
  p.stop_probability = 0.4;
  p.stop_min_s = 1.0, p.stop_max_s = 4.0;
  p.crossing_spacing_min_m = 25.0, p.crossing_spacing_max_m = 45.0;
  p.lane_width_m = 3.0;
  p.shoulder_m = 0.0, p.sidewalk_m = 6.0, p.curb_height_m = 0.0;  // the bays are paved, no curb
  p.parked_occupancy_min = 0.5, p.parked_occupancy_max = 0.95;
  p.oncoming_per_km = 8.0;
  p.cyclists_per_km = 0.0;
  p.lead_car_probability = 0.15;
  p.crossing_car_probability = 0.3;
  p.traffic_speed_min_mps = 2.0, p.traffic_speed_max_mps = 4.0;
  p.pedestrians_per_km = 60.0;
  return p;
}

const std::vector<Preset>& allPresets() {
  static const std::vector<Preset> presets = {urban(), country(), highway(), corridor(), parking()};
  return presets;
}

}  // namespace

const Preset& presetByName(const std::string& name) {
  for (const auto& p : allPresets()) {
    if (p.name == name) return p;
  }
  throw Error("unknown preset '" + name + "'; choose one of urban, country, highway, corridor, parking");
}

std::vector<std::string> presetNames() {
  std::vector<std::string> names;
  for (const auto& p : allPresets()) names.push_back(p.name);
  return names;
}

}  // namespace pcl_pwclo::synth
