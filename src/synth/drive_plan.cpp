#include "synth/drive_plan.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDs = 0.25;     // integration step along the path, metres
constexpr double kSimDt = 0.01;  // speed simulation step, seconds
constexpr double kSideStreetHalf = 60.0;

/// A perpendicular street crossing the main road at arc length s.
void addCrossing(Route& route, double s) {
  const Vec2 p = route.main.point(s), n = route.main.left(s);
  route.side_streets.emplace_back(std::vector<Vec2>{p - kSideStreetHalf * n, p + kSideStreetHalf * n});
  route.crossing_s.push_back(s);
}

/// The piecewise curvature of a preset drive, sampled every kDs, with the places where a stop
/// may happen and where side streets cross.
struct CurvaturePlan {
  std::vector<double> kappa, cruise;  // per sample
  std::vector<double> stop_candidates, crossings;
  std::vector<std::pair<double, double>> turns;  // [start, end] arc lengths
};

CurvaturePlan planCurvature(const Preset& p, double length, Rng& rng) {
  CurvaturePlan plan;
  const auto push = [&](double len, double k0, double k1, double cruise) {
    const int n = std::max(1, static_cast<int>(std::lround(len / kDs)));
    for (int i = 0; i < n; ++i) {
      plan.kappa.push_back(k0 + (k1 - k0) * (i + 0.5) / n);
      plan.cruise.push_back(cruise);
    }
  };
  const auto here = [&] { return plan.kappa.size() * kDs; };
  bool first = true;
  while (here() < length) {
    // A straight; the first one holds the margin behind the start.
    double straight = rng.uniform(p.straight_min_m, p.straight_max_m);
    if (first) straight += kRouteMargin_m + 20.0;
    const double cruise = rng.uniform(p.cruise_min_mps, p.cruise_max_mps);
    const double s0 = here();
    push(straight, 0.0, 0.0, cruise);
    if (p.crossing_spacing_max_m > 0.0) {
      double s = s0 + (first ? kRouteMargin_m * 0.5 : 30.0) + rng.uniform(0.0, p.crossing_spacing_min_m);
      while (s < here() - 30.0) {
        plan.crossings.push_back(s);
        s += rng.uniform(p.crossing_spacing_min_m, p.crossing_spacing_max_m);
      }
    }
    first = false;
    // A turn: clothoid ramp in, arc, ramp out; total angle = kappa * (ramp + arc).
    const double angle = rng.uniform(p.turn_angle_min_deg, p.turn_angle_max_deg) * kPi / 180.0;
    const double radius = rng.uniform(p.turn_radius_min_m, p.turn_radius_max_m);
    const double sign = rng.uniform() < 0.5 ? -1.0 : 1.0;
    const double kappa = sign / radius;
    const double ramp = std::clamp(0.3 * angle * radius, 2.0, 30.0);
    const double arc = std::max(0.0, angle * radius - ramp);
    plan.stop_candidates.push_back(here() - 4.0);
    const double t0 = here();
    push(ramp, 0.0, kappa, cruise);
    push(arc, kappa, kappa, cruise);
    push(ramp, kappa, 0.0, cruise);
    plan.turns.emplace_back(t0, here());
  }
  return plan;
}

std::vector<Vec2> integratePath(const std::vector<double>& kappa) {
  std::vector<Vec2> points{Vec2::Zero()};
  double heading = 0.0;
  Vec2 p = Vec2::Zero();
  for (std::size_t i = 0; i < kappa.size(); ++i) {
    const double mid = heading + 0.5 * kappa[i] * kDs;
    p += kDs * Vec2(std::cos(mid), std::sin(mid));
    heading += kappa[i] * kDs;
    if (i % 2 == 1) points.push_back(p);  // a vertex every 0.5 m
  }
  return points;
}

/// The highest speed at each sample that respects the cruise speed, the lateral acceleration in
/// curves and the deceleration needed for what comes next.
std::vector<double> allowedSpeed(const CurvaturePlan& plan, const Preset& p) {
  std::vector<double> v(plan.kappa.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double k = std::abs(plan.kappa[i]);
    v[i] = k > 1e-9 ? std::min(plan.cruise[i], std::sqrt(p.lateral_accel_mps2 / k)) : plan.cruise[i];
  }
  for (std::size_t i = v.size() - 1; i-- > 0;) {
    v[i] = std::min(v[i], std::sqrt(v[i + 1] * v[i + 1] + 2.0 * p.decel_mps2 * kDs));
  }
  return v;
}

/// The other arms of the crossing at each corner: the incoming street continues straight on,
/// the outgoing street starts behind the corner.
void addCornerStreets(Route& route, const CurvaturePlan& curv) {
  for (const auto& [s0, s1] : curv.turns) {
    const Vec2 a = route.main.point(s0), b = route.main.point(s1);
    route.side_streets.emplace_back(std::vector<Vec2>{a, a + kSideStreetHalf * route.main.tangent(s0)});
    route.side_streets.emplace_back(std::vector<Vec2>{b, b - kSideStreetHalf * route.main.tangent(s1)});
  }
}

using Stop = std::pair<double, double>;  // (arc length, duration)

/// Stops: some corners and crossings, in order along the road.
std::vector<Stop> drawStops(const CurvaturePlan& curv, const Preset& p, Rng& rng) {
  std::vector<Stop> stops;
  for (double s : curv.stop_candidates) {
    if (rng.uniform() < p.stop_probability) stops.emplace_back(s, rng.uniform(p.stop_min_s, p.stop_max_s));
  }
  for (double s : curv.crossings) {
    if (rng.uniform() < 0.5 * p.stop_probability) stops.emplace_back(s - 8.0, rng.uniform(p.stop_min_s, p.stop_max_s));
  }
  std::sort(stops.begin(), stops.end());
  return stops;
}

/// Lateral drift within the lane (+-0.3 m over 80-200 m).
struct LaneDrift {
  double amp = 0.0, len = 0.0, phase = 0.0;
};

/// Draws the drift of one drive: its amplitude, wavelength and phase.
LaneDrift drawLaneDrift(Rng& rng) {
  LaneDrift d;
  d.amp = rng.uniform(0.1, 0.3);
  d.len = rng.uniform(80.0, 200.0);
  d.phase = rng.uniform(0.0, 2.0 * kPi);
  return d;
}

/// The ego vehicle's state at arc length s of the main road, in its lane with the drift.
PlanarState egoState(const Route& route, const LaneDrift& d, double s, double v, double a) {
  const double arg = 2.0 * kPi * s / d.len + d.phase;
  const double drift = d.amp * std::sin(arg);
  const double drift_slope = d.amp * 2.0 * kPi / d.len * std::cos(arg);
  PlanarState st;
  st.xy = route.main.offsetPoint(s, route.ego_lane_offset + drift);
  st.yaw = route.main.heading(s) + std::atan(drift_slope);
  st.speed = v;
  st.accel = a;
  st.route_s = s;
  return st;
}

/// The ego vehicle's speed along the main road, a step at a time: it keeps to the allowed speed
/// (allowedSpeed), brakes for the next stop and waits there.
class SpeedSimulation {
 public:
  SpeedSimulation(std::vector<double> v_allow, const std::vector<Stop>& stops, const Preset& p)
      : v_allow_(std::move(v_allow)), stops_(stops), p_(p) {
    v_ = allowed(s_);
    while (next_stop_ < stops_.size() && stops_[next_stop_].first < s_ + 5.0) ++next_stop_;
  }

  double s() const { return s_; }
  double v() const { return v_; }
  double a() const { return a_; }

  /// Advances by dt seconds.
  void step(double dt) {
    if (dwell_ > 0.0) {
      dwell_ -= dt;
      a_ = 0.0;
      v_ = 0.0;
      return;
    }
    // Looking a second ahead makes up for the lag of the speed controller below.
    double target = std::min(allowed(s_), allowed(s_ + v_));
    if (next_stop_ < stops_.size()) {
      const double to_stop = stops_[next_stop_].first - s_;
      if (to_stop <= 0.3) {
        dwell_ = stops_[next_stop_].second;
        ++next_stop_;
        a_ = -v_ / dt;
        v_ = 0.0;
        return;
      }
      target = std::min(target, std::max(std::sqrt(1.6 * p_.decel_mps2 * (to_stop - 0.3)), 0.5));
    }
    a_ = std::clamp((target - v_) / 0.5, -1.3 * p_.decel_mps2, p_.accel_mps2);
    v_ = std::max(0.0, v_ + a_ * dt);
    s_ += v_ * dt;
  }

 private:
  double allowed(double s) const {
    const auto i = static_cast<std::size_t>(std::clamp(s / kDs, 0.0, double(v_allow_.size() - 1)));
    return v_allow_[i];
  }

  const std::vector<double> v_allow_;
  const std::vector<Stop>& stops_;
  const Preset& p_;
  double s_ = kRouteMargin_m, v_ = 0.0, a_ = 0.0, dwell_ = 0.0;
  std::size_t next_stop_ = 0;
};

}  // namespace

double DrivePlan::routeSAt(double time_s) const {
  const double f = time_s / period_s + 1.0;  // index into states
  if (f <= 0.0) return states.front().route_s + f * states.front().speed * period_s;
  const double last = static_cast<double>(states.size() - 1);
  if (f >= last) return states.back().route_s + (f - last) * states.back().speed * period_s;
  const auto i = static_cast<std::size_t>(f);
  const double w = f - static_cast<double>(i);
  return (1.0 - w) * states[i].route_s + w * states[i + 1].route_s;
}

DrivePlan planPresetDrive(const Preset& p, std::size_t frames, double period_s, Rng& rng) {
  DrivePlan plan;
  plan.period_s = period_s;
  const double duration = (static_cast<double>(frames) + 1.0) * period_s;
  const double needed = kRouteMargin_m * 2.0 + p.cruise_max_mps * duration + 50.0;
  const CurvaturePlan curv = planCurvature(p, needed, rng);
  plan.route.main = Lane(integratePath(curv.kappa));
  plan.route.ego_lane_offset = p.laneOffset(p.ego_lane);
  for (double s : curv.crossings) addCrossing(plan.route, s);
  if (p.environment == Environment::Urban || p.environment == Environment::Parking) addCornerStreets(plan.route, curv);
  const std::vector<Stop> stops = drawStops(curv, p, rng);

  // Speed simulation from frame -1 to frame N (10 ms steps; 'period / dt' steps per frame).
  SpeedSimulation sim(allowedSpeed(curv, p), stops, p);
  const int steps_per_frame = std::max(1, static_cast<int>(std::lround(period_s / kSimDt)));
  const double dt = period_s / steps_per_frame;
  const LaneDrift drift = drawLaneDrift(rng);
  const auto record = [&] { plan.states.push_back(egoState(plan.route, drift, sim.s(), sim.v(), sim.a())); };
  record();
  for (std::size_t f = 0; f <= frames; ++f) {
    for (int k = 0; k < steps_per_frame; ++k) sim.step(dt);
    record();
  }
  return plan;
}

DrivePlan planDriveAlong(const std::vector<SE3>& poses, const Preset& p, double period_s, Rng& rng) {
  if (poses.size() < 2) throw Error("trajectory: at least 2 poses are needed, got " + std::to_string(poses.size()));
  DrivePlan plan;
  plan.period_s = period_s;
  plan.route.ego_lane_offset = p.laneOffset(p.ego_lane);
  const std::size_t n = poses.size();
  std::vector<PlanarState> states(n + 2);
  for (std::size_t i = 0; i < n; ++i) {
    states[i + 1].xy = poses[i].block<2, 1>(0, 3);
    states[i + 1].yaw = std::atan2(poses[i](1, 0), poses[i](0, 0));
  }
  // Frames -1 and N continue the motion of the first and last step.
  states[0] = states[1];
  states[0].xy = 2.0 * states[1].xy - states[2].xy;
  states[n + 1] = states[n];
  states[n + 1].xy = 2.0 * states[n].xy - states[n - 1].xy;
  // The road's centre line: beside the ego path, extended straight before and after it. The
  // ego's arc length along it is tracked while it is built.
  const auto centre = [&](const PlanarState& st) {
    const Vec2 left(-std::sin(st.yaw), std::cos(st.yaw));
    return Vec2(st.xy - plan.route.ego_lane_offset * left);
  };
  std::vector<Vec2> line;
  const Vec2 t0(std::cos(states[1].yaw), std::sin(states[1].yaw));
  for (double back = kRouteMargin_m; back > 0.0; back -= 1.0) line.push_back(centre(states[1]) - back * t0);
  double line_length = kRouteMargin_m - 1.0;
  for (std::size_t i = 1; i <= n; ++i) {
    const Vec2 c = centre(states[i]);
    const double step = (c - line.back()).norm();
    if (step >= 0.5) {
      line.push_back(c);
      line_length += step;
    }
    states[i].route_s = line_length + (c - line.back()).norm();
  }
  states[0].route_s = states[1].route_s - (states[2].route_s - states[1].route_s);
  states[n + 1].route_s = states[n].route_s + (states[n].route_s - states[n - 1].route_s);
  for (std::size_t i = 0; i < n + 2; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n + 2 ? i : i + 1;
    states[i].speed = (states[b].xy - states[a].xy).norm() / ((b - a) * period_s);
  }
  for (std::size_t i = 0; i < n + 2; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n + 2 ? i : i + 1;
    states[i].accel = (states[b].speed - states[a].speed) / ((b - a) * period_s);
  }
  const Vec2 t1(std::cos(states[n].yaw), std::sin(states[n].yaw));
  for (double ahead = 1.0; ahead <= kRouteMargin_m; ahead += 1.0) line.push_back(centre(states[n]) + ahead * t1);
  plan.route.main = Lane(line);
  // Side streets where the road runs straight.
  if (p.crossing_spacing_max_m > 0.0) {
    const Lane& main = plan.route.main;
    double s = kRouteMargin_m * 0.5 + rng.uniform(0.0, p.crossing_spacing_min_m);
    while (s < main.length() - 30.0) {
      const double turn = std::abs(std::remainder(main.heading(s + 15.0) - main.heading(s - 15.0), 2.0 * kPi));
      if (turn < 10.0 * kPi / 180.0) {
        addCrossing(plan.route, s);
        s += rng.uniform(p.crossing_spacing_min_m, p.crossing_spacing_max_m);
      } else {
        s += 10.0;
      }
    }
  }
  plan.states = std::move(states);
  return plan;
}

}  // namespace pcl_pwclo::synth
