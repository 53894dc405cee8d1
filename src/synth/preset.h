// Presets of the synthetic generator: how the ego vehicle drives (speeds, turns, stops), what
// the road looks like (lanes, curbs) and what stands and moves beside it (docs/synthetic-data.md,
// "Scenes" and "Motion"; docs/spec/synthetic-lidar.md §1.7, §3.1-§3.5).
#pragma once

#include <string>
#include <vector>

namespace pcl_pwclo::synth {

/// The kind of scenery placed along the road.
enum class Environment {
  Urban,
  Country,
  Highway,
  Corridor,  ///< deliberately degenerate: two smooth walls and the ground (like KITTI 01's hardest parts)
  Parking    ///< close range: rows of parked cars, pillars, walls, pedestrians, a few metres away
};

struct Preset {
  std::string name;
  Environment environment = Environment::Urban;

  // ---- ego motion (metres, seconds) ----
  double cruise_min_mps = 7.0, cruise_max_mps = 11.0;  ///< cruise speed drawn per straight
  double accel_mps2 = 1.8, decel_mps2 = 2.5;           ///< longitudinal limits
  double lateral_accel_mps2 = 3.0;                     ///< bounds the speed in curves
  double straight_min_m = 60.0, straight_max_m = 200.0;
  double turn_radius_min_m = 7.0, turn_radius_max_m = 25.0;
  double turn_angle_min_deg = 60.0, turn_angle_max_deg = 95.0;
  double stop_probability = 0.3;  ///< a stop before a turn / crossing
  double stop_min_s = 1.5, stop_max_s = 6.0;
  double crossing_spacing_min_m = 80.0, crossing_spacing_max_m = 150.0;  ///< side streets; 0: none

  // ---- road cross-section, from the centre line outwards ----
  double median_m = 0.0;  ///< half width of the median (highway barrier)
  int lanes_per_direction = 1;
  double lane_width_m = 3.5;
  int ego_lane = 0;                                               ///< 0 = the lane nearest the centre
  double shoulder_m = 3.0;                                        ///< bike + parking lane (urban) or hard shoulder
  double sidewalk_m = 3.0;                                        ///< beyond the curb
  double curb_height_m = 0.13;                                    ///< 0: no curb
  double parked_occupancy_min = 0.4, parked_occupancy_max = 0.9;  ///< 0: no parked cars
  double bay_width_m = 2.6, bay_depth_m = 5.5;                    ///< perpendicular parking bays (parking)

  // ---- traffic (per km of route) ----
  double oncoming_per_km = 12.0;
  double same_direction_per_km = 0.0;  ///< in the other lanes of the ego's direction
  double cyclists_per_km = 3.0;
  double lead_car_probability = 0.6;
  double crossing_car_probability = 0.7;
  double traffic_speed_min_mps = 6.0, traffic_speed_max_mps = 12.0;
  double pedestrians_per_km = 0.0;  ///< walking along the road's edges, each side

  /// Half width of the paved road: median + lanes + shoulder (the curb sits here).
  double roadHalfWidth() const { return median_m + lanes_per_direction * lane_width_m + shoulder_m; }
  /// Lateral offset (left positive) of the centre of lane `lane` of the ego's direction (right).
  double laneOffset(int lane) const { return -(median_m + (lane + 0.5) * lane_width_m); }
};

/// "urban" (0.6-1.1 m/frame, 90-degree corners, stops, buildings, parked cars), "country"
/// (1.1-1.5 m/frame, wide curves, trees, fences, walls), "highway" (2-3 m/frame, barriers),
/// "corridor" (1.1-1.5 m/frame between two featureless walls: degenerate along the road) or
/// "parking" (0.15-0.3 m/frame along 6 m aisles between rows of perpendicular parked cars,
/// pillars and walls, tight corners, pedestrians walking: most returns within a few metres).
/// Throws pcl_pwclo::Error naming the value and the choices for any other name.
const Preset& presetByName(const std::string& name);
std::vector<std::string> presetNames();

}  // namespace pcl_pwclo::synth
