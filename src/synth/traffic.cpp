// The moving objects of a scene (docs/spec/synthetic-lidar.md §3.3): oncoming and same-direction cars, a
// lead car and one behind, cyclists, and cars and pedestrians crossing at side streets.
#include "synth/traffic.h"

#include <algorithm>
#include <cstddef>

#include "synth/drive_plan.h"
#include "synth/objects.h"
#include "synth/route.h"

namespace pcl_pwclo::synth::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Time at which the ego vehicle passes arc length s on the main road (or a negative value when
/// it never gets there).
double egoTimeAt(const DrivePlan& plan, double s) {
  for (std::size_t i = 1; i < plan.states.size(); ++i) {
    if (plan.states[i].route_s >= s) return (static_cast<double>(i) - 1.0) * plan.period_s;
  }
  return -1.0;
}

/// A body travelling along the main road `offset` from its centre line (left positive), against
/// its direction when `reverse`, from arc length s0 at `speed`, swaying by `sway_m` with a period.
Motion alongMainRoad(double offset, bool reverse, double s0, double speed, double sway_m, double sway_period_s,
                     double sway_phase) {
  Motion m;
  m.offset_m = offset;
  m.reverse = reverse;
  m.s0 = s0;
  m.speed_mps = speed;
  m.sway_m = sway_m;
  m.sway_omega = 2.0 * kPi / sway_period_s;
  m.sway_phase = sway_phase;
  return m;
}

/// A body crossing the main road along side street k (`offset` from its centre line) at
/// `speed`, reaching the crossing at `t_cross`.
Motion acrossMainRoad(const Route& route, std::size_t k, double t_cross, double speed, bool reverse, double offset) {
  const double mid = 0.5 * route.side_streets[k].length();
  Motion m;
  m.lane = static_cast<int>(k);
  m.reverse = reverse;
  m.offset_m = offset;
  m.speed_mps = speed;
  m.s0 = reverse ? mid + speed * t_cross : mid - speed * t_cross;
  return m;
}

/// With probability `p`, when the ego vehicle passes crossing k: a time `lo`-`hi` seconds before
/// or after it, in `t_cross`. Returns false for none.
bool crossingTime(const DrivePlan& plan, std::size_t k, double p, double lo, double hi, Rng& rng, double& t_cross) {
  if (rng.uniform() >= p) return false;
  const double t_ego = egoTimeAt(plan, plan.route.crossing_s[k]);
  if (t_ego < 0.0) return false;
  t_cross = t_ego + (rng.uniform() < 0.5 ? -1.0 : 1.0) * rng.uniform(lo, hi);
  return true;
}

/// Pedestrians walking along both edges of the main road, either way, and across it on the side
/// streets a few seconds before or after the ego vehicle passes (parking).
void addPedestrians(Scene& scene, const Preset& p, Rng& rng) {
  const DrivePlan& plan = scene.plan();
  const double s_begin = plan.states.front().route_s, s_end = plan.states.back().route_s;
  const double edge = p.roadHalfWidth();
  for (int side : {-1, 1}) {
    for (double s = s_begin - 60.0; s < s_end + 60.0; s += rng.uniform(0.2, 1.8) * 1000.0 / p.pedestrians_per_km) {
      // Clear of the cars in the lanes and in the bays.
      const double offset = side * (edge - rng.uniform(0.15, 0.25));
      const bool reverse = rng.uniform() < 0.5;
      const double v = rng.uniform(0.8, 1.6), sway = rng.uniform(0.0, 0.5), period = rng.uniform(5.0, 15.0),
                   phase = rng.uniform(0.0, 2.0 * kPi);
      scene.addMoving(makePedestrian(rng), alongMainRoad(offset, reverse, s, v, sway, period, phase));
    }
  }
  for (std::size_t k = 0; k < plan.route.crossing_s.size(); ++k) {
    double t_cross = 0.0;
    if (!crossingTime(plan, k, 0.6, 2.0, 6.0, rng, t_cross)) continue;
    const double v = rng.uniform(0.8, 1.6);
    const bool reverse = rng.uniform() < 0.5;
    const double offset = rng.uniform(-2.0, 2.0);
    scene.addMoving(makePedestrian(rng), acrossMainRoad(plan.route, k, t_cross, v, reverse, offset));
  }
}

/// The preset with its densities x scale (x 1.0 is exact: the default draws are unchanged).
Preset scaledTraffic(const Preset& preset, double scale) {
  Preset p = preset;
  for (double* per_km : {&p.oncoming_per_km, &p.same_direction_per_km, &p.cyclists_per_km, &p.pedestrians_per_km})
    *per_km *= scale;
  return p;
}

/// The distance to the next car (or cyclist) of a stream of `per_km` a kilometre.
double streamGap(double per_km, Rng& rng) {
  return 15.0 + rng.uniform(0.0, 2.0 * std::max(1000.0 / per_km - 15.0, 1.0));
}

/// A car in a lane of the main road `offset` from its centre line, against its direction when
/// `reverse`, from arc length s0 at `speed`, swaying along the lane.
void addLaneCar(Scene& scene, double offset, bool reverse, double s0, double speed, Rng& rng) {
  Motion m;
  m.offset_m = offset;
  m.reverse = reverse;
  m.s0 = s0;
  m.speed_mps = speed;
  m.sway_m = rng.uniform(0.0, 3.0);
  m.sway_omega = 2.0 * kPi / rng.uniform(10.0, 30.0);
  m.sway_phase = rng.uniform(0.0, 2.0 * kPi);
  scene.addMoving(makeCar(rng), m);
}

/// Oncoming lanes (against the main road's direction, at positive offsets).
void addOncomingCars(Scene& scene, const Preset& p, Rng& rng) {
  const DrivePlan& plan = scene.plan();
  const double T = static_cast<double>(plan.frames()) * plan.period_s;
  const double s_begin = plan.states.front().route_s, s_end = plan.states.back().route_s;
  for (int lane = 0; lane < p.lanes_per_direction; ++lane) {
    const double v = rng.uniform(p.traffic_speed_min_mps, p.traffic_speed_max_mps);
    for (double s = s_begin - 100.0; s < s_end + v * T + 150.0; s += streamGap(p.oncoming_per_km, rng))
      addLaneCar(scene, -p.laneOffset(lane), true, s, v, rng);
  }
}

/// Other lanes of the ego's direction: overtaking and overtaken cars.
void addSameDirectionCars(Scene& scene, const Preset& p, Rng& rng) {
  const DrivePlan& plan = scene.plan();
  const double T = static_cast<double>(plan.frames()) * plan.period_s;
  const double s_begin = plan.states.front().route_s, s_end = plan.states.back().route_s;
  for (int lane = 0; lane < p.lanes_per_direction; ++lane) {
    if (lane == p.ego_lane) continue;
    const double v = rng.uniform(p.traffic_speed_min_mps, p.traffic_speed_max_mps);
    for (double s = s_begin - v * T - 200.0; s < s_end + 200.0; s += streamGap(p.same_direction_per_km, rng))
      addLaneCar(scene, p.laneOffset(lane), false, s, v, rng);
  }
}

/// A lead car ahead in the ego lane, and in town sometimes one behind.
void addEgoLaneCars(Scene& scene, const Preset& p, Rng& rng) {
  const double ego_offset = scene.plan().route.ego_lane_offset;
  const double min_gap = p.environment == Environment::Highway ? 25.0 : 10.0;
  if (rng.uniform() < p.lead_car_probability) {
    Motion m;
    m.offset_m = ego_offset;
    m.follows_ego = true;
    m.gap_m = rng.uniform(min_gap, 2.5 * min_gap);
    m.gap_sway_m = rng.uniform(0.0, 0.4 * min_gap);
    m.gap_period_m = rng.uniform(60.0, 200.0);
    m.sway_phase = rng.uniform(0.0, 2.0 * kPi);
    m.gap_m += m.gap_sway_m;
    scene.addMoving(makeCar(rng), m);
  }
  if (p.environment == Environment::Urban && rng.uniform() < 0.4) {
    Motion m;
    m.offset_m = ego_offset;
    m.follows_ego = true;
    m.gap_m = -rng.uniform(9.0, 20.0);
    m.gap_period_m = 100.0;
    scene.addMoving(makeCar(rng), m);
  }
}

/// Cyclists in the bike lanes, both directions.
void addCyclists(Scene& scene, const Preset& p, Rng& rng) {
  const DrivePlan& plan = scene.plan();
  const double s_begin = plan.states.front().route_s, s_end = plan.states.back().route_s;
  const double bike = p.median_m + p.lanes_per_direction * p.lane_width_m + 0.5;
  for (int dir : {-1, 1}) {
    for (double s = s_begin - 60.0; s < s_end + 60.0; s += streamGap(0.5 * p.cyclists_per_km, rng)) {
      const double v = rng.uniform(4.0, 6.0), sway = rng.uniform(0.0, 1.0), period = rng.uniform(8.0, 20.0),
                   phase = rng.uniform(0.0, 2.0 * kPi);
      scene.addMoving(makeCyclist(rng), alongMainRoad(dir * bike, dir > 0, s, v, sway, period, phase));
    }
  }
}

/// Cars crossing at side streets, a few seconds before or after the ego vehicle passes: scale
/// chances per crossing (its whole part, plus one more with the fraction's probability; at 1 the
/// draws are the preset's).
void addCrossingCars(Scene& scene, const Preset& p, double scale, Rng& rng) {
  const DrivePlan& plan = scene.plan();
  const int whole = static_cast<int>(scale);
  const double fraction = scale - whole;
  for (std::size_t k = 0; k < plan.route.crossing_s.size(); ++k) {
    int chances = whole;
    if (fraction > 0.0 && rng.uniform() < fraction) ++chances;
    for (int c = 0; c < chances; ++c) {
      double t_cross = 0.0;
      if (!crossingTime(plan, k, p.crossing_car_probability, 3.0, 8.0, rng, t_cross)) continue;
      const double v = p.environment == Environment::Parking
                           ? rng.uniform(p.traffic_speed_min_mps, p.traffic_speed_max_mps)
                           : rng.uniform(6.0, 10.0);
      const bool reverse = rng.uniform() < 0.5;
      scene.addMoving(makeCar(rng),
                      acrossMainRoad(plan.route, k, t_cross, v, reverse, reverse ? -p.laneOffset(0) : p.laneOffset(0)));
    }
  }
}

}  // namespace

void addTraffic(Scene& scene, const Preset& preset, double scale, Rng& rng) {
  const Preset p = scaledTraffic(preset, scale);
  if (p.oncoming_per_km > 0.0) addOncomingCars(scene, p, rng);
  if (p.same_direction_per_km > 0.0) addSameDirectionCars(scene, p, rng);
  addEgoLaneCars(scene, p, rng);
  if (p.cyclists_per_km > 0.0) addCyclists(scene, p, rng);
  addCrossingCars(scene, p, scale, rng);
  if (p.pedestrians_per_km > 0.0) addPedestrians(scene, p, rng);
}

}  // namespace pcl_pwclo::synth::detail
