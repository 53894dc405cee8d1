#include "pcl_pwclo/core/synth/scene_builder.h"

#include <algorithm>
#include <cmath>

#include "pcl_pwclo/core/synth/objects.h"

namespace pwclo::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Places static bodies beside a road (the main road or a side street), keeping them off every
/// road and off each other.
class Placer {
 public:
  Placer(Scene& scene, RoadRaster& raster, const Lane& lane) : scene_(scene), raster_(raster), lane_(lane) {}

  const Lane& lane() const { return lane_; }

  /// A body at arc length s, `distance` from the centre line on `side` (+1 left, -1 right), its
  /// body y axis pointing away from the road. `footprint_*` describe the area it claims in its
  /// body frame (x half length, y from y0 to y1); `min_road` is the least road distance allowed
  /// anywhere on the footprint. Returns false (and places nothing) when it does not fit.
  bool place(const std::vector<Part>& parts, double s, int side, double distance, double half_length,
             double y0, double y1, double min_road, bool check_occupancy = true) {
    const Vec2 origin = lane_.offsetPoint(s, side * distance);
    const double yaw = lane_.heading(s) + (side > 0 ? 0.0 : kPi);
    const Vec2 away(-std::sin(yaw), std::cos(yaw));
    Footprint fp;
    fp.center = origin + 0.5 * (y0 + y1) * away;
    fp.yaw = yaw;
    fp.half_length = half_length;
    fp.half_width = 0.5 * (y1 - y0);
    if (min_road > 0.0 && raster_.minDistance(fp) < min_road) return false;
    // Bodies may touch (a row of houses, the segments of a fence): the occupancy test leaves out
    // a rim of about one raster cell.
    Footprint core = fp;
    core.half_length = std::max(0.1, fp.half_length - 0.3);
    core.half_width = std::max(0.1, fp.half_width - 0.3);
    if (check_occupancy && !raster_.isFree(core)) return false;
    if (check_occupancy) raster_.occupy(core);
    scene_.addStatic(parts, origin, yaw, scene_.ground().height(origin.x(), origin.y()));
    return true;
  }

  /// A run of equal segments (a fence, a wall, a guard rail...) from s0 to s1, each `segment`
  /// long and made by `make()`, following the road's curve.
  template <typename Make>
  void placeRun(double s0, double s1, double segment, int side, double distance, double y0, double y1,
                double min_road, Make&& make, bool check_occupancy = true) {
    for (double t = s0; t + segment <= s1; t += segment) {
      place(make(), t + 0.5 * segment, side, distance, 0.5 * segment, y0, y1, min_road, check_occupancy);
    }
  }

 private:
  Scene& scene_;
  RoadRaster& raster_;
  const Lane& lane_;
};

/// Fills the free ground between `d0` and `d1` from the centre line with trees, bushes and small
/// sheds or kiosks (each spot taken with probability `density`), so that no stretch of the route
/// is bare: gardens, yards, the inside of corners.
void fillOpenGround(Placer& placer, int side, double d0, double d1, double density, double min_road, Rng& rng) {
  const double L = placer.lane().length();
  for (double s = rng.uniform(0.0, 4.0); s < L; s += rng.uniform(4.0, 8.0)) {
    for (double d = d0 + rng.uniform(0.0, 3.0); d < d1; d += rng.uniform(4.0, 8.0)) {
      if (rng.uniform() >= density) continue;
      const double u = rng.uniform();
      if (u < 0.45) {
        placer.place(makeTree(rng), s, side, d, 0.4, -0.4, 0.4, min_road);
      } else if (u < 0.8) {
        placer.place(makeBush(rng), s, side, d, 1.0, -1.0, 1.0, min_road);
      } else {
        const double len = rng.uniform(2.5, 6.0), depth = rng.uniform(2.0, 4.0);
        placer.place(makeWall(len, rng.uniform(2.2, 3.5), depth, static_cast<float>(rng.uniform(0.25, 0.6))), s, side,
                     d + 0.5 * depth, 0.5 * len, -0.5 * depth, 0.5 * depth, min_road);
      }
    }
  }
}

// ---- urban -----------------------------------------------------------------------------------

void placeUrbanSide(Placer& placer, const Preset& p, int side, Rng& rng) {
  const double L = placer.lane().length();
  const double w = p.roadHalfWidth(), kerb_line = w + p.sidewalk_m;
  // Buildings with gaps, walls in some gaps, bushes in front of set-back ones.
  for (double s = rng.uniform(0.0, 10.0); s < L;) {
    double len = rng.uniform(8.0, 40.0);
    const double setback = rng.uniform() < 0.3 ? 0.0 : rng.uniform(0.5, 6.0);
    double depth = rng.uniform(10.0, 20.0);
    const double height = rng.uniform(6.0, 25.0);
    const double facade = kerb_line + setback;
    bool placed = false;
    // On curves and at corners a long, deep block would reach a road: try smaller ones.
    for (int attempt = 0; attempt < 4 && !placed; ++attempt, len *= 0.6, depth = std::max(5.0, 0.6 * depth)) {
      if (len < 5.0) break;
      placed = placer.place(makeBuilding(len, depth, height, rng), s + 0.5 * len, side, facade, 0.5 * len, -1.5,
                            depth, kerb_line - 1.6);
    }
    if (placed && setback > 2.0 && rng.uniform() < 0.4) {
      const double bush_len = std::min(len - 1.0, rng.uniform(3.0, 12.0));
      placer.place(makeBush(rng, bush_len), s + 0.5 * len, side, kerb_line + 0.5 * setback, 0.5 * bush_len, -0.8, 0.8,
                   kerb_line - 0.2);
    }
    s += placed ? len : 3.0;
    const double gap = rng.uniform() < 0.3 ? 0.2 : rng.uniform(2.0, 10.0);
    if (gap > 4.0 && rng.uniform() < 0.4) {
      placer.place(makeWall(gap, rng.uniform(1.2, 2.5), 0.3, static_cast<float>(rng.uniform(0.3, 0.5))), s + 0.5 * gap,
                   side, kerb_line + 1.0, 0.5 * gap, -0.2, 0.2, kerb_line - 0.2);
    }
    s += gap;
  }
  // A second row behind the first: it also fills the inside of corners, where the first row
  // finds no room.
  for (double s = rng.uniform(0.0, 10.0); s < L;) {
    const double len = rng.uniform(10.0, 30.0), depth = rng.uniform(8.0, 15.0);
    placer.place(makeBuilding(len, depth, rng.uniform(8.0, 30.0), rng), s + 0.5 * len, side,
                 kerb_line + rng.uniform(18.0, 30.0), 0.5 * len, -1.5, depth, kerb_line - 1.6);
    s += len + rng.uniform(2.0, 8.0);
  }
  fillOpenGround(placer, side, kerb_line + 1.0, kerb_line + 30.0, 0.5, kerb_line - 0.2, rng);
  // Trees in some stretches of the sidewalk.
  for (double block = 0.0; block < L; block += 60.0) {
    if (rng.uniform() >= 0.6) continue;
    for (double s = block + rng.uniform(0.0, 8.0); s < block + 60.0; s += rng.uniform(8.0, 14.0)) {
      placer.place(makeTree(rng), s, side, w + 1.3, 0.4, -0.4, 0.4, w + 0.5);
    }
  }
  // Street furniture on the sidewalk.
  for (double s = rng.uniform(0.0, 10.0); s < L; s += rng.uniform(8.0, 20.0)) {
    placer.place(makeStreetFurniture(rng), s, side, w + rng.uniform(1.0, std::max(1.2, p.sidewalk_m - 0.8)), 2.0, -1.0, 1.0,
                 w + 0.2);
  }
  // Poles: street lights, signs, bollards at the curb.
  for (double s = rng.uniform(0.0, 15.0); s < L; s += rng.uniform(15.0, 30.0)) {
    const double u = rng.uniform();
    const PoleKind kind = u < 0.5 ? PoleKind::Light : u < 0.85 ? PoleKind::Sign : PoleKind::Bollard;
    placer.place(makePole(kind, rng), s, side, w + 0.4, 0.25, -0.25, 0.25, w + 0.1);
  }
  // Parked cars in the parking lane.
  if (p.parked_occupancy_max > 0.0) {
    const double lane_edge = p.median_m + p.lanes_per_direction * p.lane_width_m + 1.0;  // + bike lane
    const double centre = 0.5 * (lane_edge + w);
    for (double block = 0.0; block < L; block += 80.0) {
      const double occupancy = rng.uniform(p.parked_occupancy_min, p.parked_occupancy_max);
      for (double s = block + rng.uniform(0.0, 3.0); s < block + 80.0;) {
        double len = 4.5;
        std::vector<Part> car = makeCar(rng, &len);
        if (rng.uniform() < occupancy) {
          placer.place(car, s + 0.5 * len, side, centre, 0.5 * len, -1.0, 1.0, lane_edge - 0.1);
        }
        s += len + rng.uniform(0.5, 2.0);
      }
    }
  }
}

// ---- country ---------------------------------------------------------------------------------

void placeCountrySide(Placer& placer, const Preset& p, int side, Rng& rng) {
  const double L = placer.lane().length();
  const double w = p.roadHalfWidth();
  for (double s = 0.0; s < L;) {
    const double stretch = rng.uniform(30.0, 120.0);
    // What lines the road: a fence, a wall or a hedge, or nothing.
    const double u = rng.uniform();
    if (u < 0.2) {
      const double d = w + rng.uniform(1.5, 4.0), h = rng.uniform(1.0, 1.6);
      placer.placeRun(s, s + stretch, 10.0, side, d, -0.1, 0.1, w + 1.0, [&] { return makeFence(10.0, h); });
    } else if (u < 0.3) {
      const double d = w + rng.uniform(1.5, 5.0), h = rng.uniform(0.8, 1.8);
      const float refl = static_cast<float>(rng.uniform(0.25, 0.5));
      placer.placeRun(s, s + stretch, 8.0, side, d, -0.2, 0.2, w + 1.0, [&] { return makeWall(8.0, h, 0.4, refl); });
    } else if (u < 0.65) {
      const double d = w + rng.uniform(1.5, 4.0);
      placer.placeRun(s, s + stretch, 8.0, side, d, -1.0, 1.0, w + 0.5, [&] { return makeBush(rng, 8.0); });
    }
    // A row or a grove of trees near the road.
    if (rng.uniform() < 0.75) {
      const double spacing = rng.uniform(4.0, 10.0);
      const bool grove = rng.uniform() < 0.4;
      for (double t = s; t < s + stretch; t += spacing * rng.uniform(0.7, 1.3)) {
        const double d = w + (grove ? rng.uniform(3.0, 25.0) : rng.uniform(5.0, 8.0));
        placer.place(makeTree(rng), t, side, d, 0.4, -0.4, 0.4, w + 1.5);
      }
    }
    // The edge of a wood or an orchard further back.
    if (rng.uniform() < 0.6) {
      const double d0 = w + rng.uniform(10.0, 20.0);
      for (double t = s; t < s + stretch; t += rng.uniform(2.5, 5.0)) {
        const double d = d0 + rng.uniform(0.0, 8.0);
        if (rng.uniform() < 0.5) {
          placer.place(makeTree(rng), t, side, d, 0.4, -0.4, 0.4, w + 1.5);
        } else {
          placer.place(makeBush(rng), t, side, d, 1.0, -1.0, 1.0, w + 1.5);  // undergrowth
        }
      }
    }
    // A house now and then, set back from the road, with a car in front.
    if (rng.uniform() < 0.6) {
      const double len = rng.uniform(8.0, 15.0), depth = rng.uniform(8.0, 12.0), setback = rng.uniform(6.0, 20.0);
      if (placer.place(makeBuilding(len, depth, rng.uniform(4.0, 8.0), rng), s + 0.5 * stretch, side, w + setback,
                       0.5 * len, -1.5, depth, w + 3.0) &&
          rng.uniform() < 0.4) {
        placer.place(makeCar(rng), s + 0.5 * stretch + rng.uniform(-3.0, 3.0), side, w + 0.5 * setback, 2.5, -1.0, 1.0, w + 1.0);
      }
    }
    s += stretch;
  }
  fillOpenGround(placer, side, w + 2.0, w + 30.0, 0.25, w + 1.0, rng);
  // Bushes and utility poles.
  for (double s = rng.uniform(0.0, 5.0); s < L; s += rng.uniform(2.5, 8.0)) {
    placer.place(makeBush(rng), s, side, w + rng.uniform(1.5, 6.0), 1.0, -1.0, 1.0, w + 1.0);
  }
  if (side < 0) {
    for (double s = rng.uniform(0.0, 30.0); s < L; s += rng.uniform(35.0, 50.0)) {
      placer.place(makePole(PoleKind::Utility, rng), s, side, w + 1.5, 0.3, -0.3, 0.3, w + 0.5);
    }
  }
  for (double s = rng.uniform(0.0, 100.0); s < L; s += rng.uniform(80.0, 250.0)) {
    placer.place(makePole(PoleKind::Sign, rng), s, side, w + 0.8, 0.3, -0.3, 0.3, w + 0.3);
  }
}

// ---- highway ---------------------------------------------------------------------------------

void placeHighwaySide(Placer& placer, const Preset& p, int side, Rng& rng) {
  const double L = placer.lane().length();
  const double w = p.roadHalfWidth();
  // The median barrier (once) and the guard rail along the shoulder.
  if (side > 0) {
    placer.placeRun(0.0, L, 10.0, 1, 0.0, -0.25, 0.25, 0.0, [] { return makeWall(10.0, 0.9, 0.5, 0.45f); }, false);
  }
  placer.placeRun(0.0, L, 8.0, side, w + 0.3, -0.1, 0.2, 0.0, [] { return makeGuardRail(8.0); });
  // Noise barriers, trees and light poles beyond it.
  for (double s = 0.0; s < L;) {
    const double stretch = rng.uniform(100.0, 400.0);
    if (rng.uniform() < 0.4) {
      const double d = w + rng.uniform(2.0, 5.0), h = rng.uniform(3.0, 5.0);
      const float refl = static_cast<float>(rng.uniform(0.25, 0.5));
      placer.placeRun(s, s + stretch, 8.0, side, d, -0.15, 0.15, w + 1.0, [&] { return makeWall(8.0, h, 0.3, refl); });
    } else {
      for (double t = s; t < s + stretch; t += rng.uniform(3.0, 8.0)) {
        placer.place(makeTree(rng), t, side, w + rng.uniform(5.0, 25.0), 0.4, -0.4, 0.4, w + 3.0);
      }
    }
    s += stretch;
  }
  for (double s = rng.uniform(0.0, 40.0); s < L; s += rng.uniform(40.0, 70.0)) {
    placer.place(makePole(PoleKind::Light, rng), s, side, w + 1.5, 0.3, -0.3, 0.3, w + 0.5);
  }
  if (side > 0) {
    for (double s = rng.uniform(100.0, 400.0); s < L; s += rng.uniform(400.0, 700.0)) {
      placer.place(makeGantry(w + 1.0, rng), s, 1, 0.0, 0.5, -w - 1.5, w + 1.5, 0.0, false);
    }
  }
}

// ---- corridor --------------------------------------------------------------------------------

/// Smooth walls close to the road and nothing else: translation along the road is unobservable
/// from the geometry (docs/spec/synthetic-lidar.md §3.2, the degenerate case).
void placeCorridorSide(Placer& placer, const Preset& p, int side) {
  const double d = p.roadHalfWidth() + 1.0;
  placer.placeRun(0.0, placer.lane().length(), 10.0, side, d, -0.2, 0.2, 0.0, [] { return makeWall(10.0, 5.0, 0.4, 0.4f); });
}

// ---- parking ---------------------------------------------------------------------------------

/// A car parked in a perpendicular bay, nose in or out, its near end `gap` beyond the aisle edge.
void placeBayCar(Placer& placer, const Preset& p, double s, int side, double gap, Rng& rng) {
  double len = 4.5;
  const std::vector<Part> car = makeCar(rng, &len);
  const bool nose_in = rng.uniform() < 0.6;
  std::vector<Part> turned;
  for (const Part& part : car) turned.push_back(quarterTurn(part, nose_in));  // its length now along y
  const double centre = p.roadHalfWidth() + gap + 0.5 * len;
  placer.place(turned, s, side, centre, 1.0, -0.5 * len, 0.5 * len, p.roadHalfWidth() - 0.1);
}

/// Rows of perpendicular bays along the aisle, in stretches that are either a parking deck
/// (square pillars between every third bay at the aisle edge, a wall behind the bays, 2.6-3.2 m
/// high; no ceiling) or an open lot (behind the bays a second row facing away, a planted island or a
/// building front; light poles). Cars and pillars stand 0.2-1 m beyond the aisle edge, walls 6 m:
/// a few metres from the sensor.
void placeParkingSide(Placer& placer, const Preset& p, int side, Rng& rng) {
  const double L = placer.lane().length();
  const double aisle = p.roadHalfWidth(), back = aisle + p.bay_depth_m, bay = p.bay_width_m;
  for (double s = rng.uniform(0.0, 5.0); s < L;) {
    const double stretch = rng.uniform(20.0, 60.0), end = std::min(L, s + stretch);
    const bool deck = rng.uniform() < 0.5;
    const double occupancy = rng.uniform(p.parked_occupancy_min, p.parked_occupancy_max);
    const double storey = rng.uniform(2.6, 3.2);  // a deck's pillars and walls
    int k = 0;
    for (double t = s; t + bay <= end; t += bay, ++k) {
      if (deck && k % 3 == 0) {
        placer.place(makePillar(0.4, storey, static_cast<float>(rng.uniform(0.35, 0.55))), t, side,
                     aisle + 0.4, 0.2, -0.2, 0.2, aisle - 0.1);
      }
      if (rng.uniform() < occupancy) placeBayCar(placer, p, t + 0.5 * bay + rng.uniform(-0.1, 0.1), side, rng.uniform(0.2, 0.8), rng);
    }
    if (deck) {
      // The wall behind the bays, a storey high (an open deck: no ceiling is modelled).
      const float refl = static_cast<float>(rng.uniform(0.3, 0.55));
      placer.placeRun(s, end, 5.0, side, back + 0.5, -0.15, 0.15, aisle, [&] { return makeWall(5.0, storey, 0.3, refl); });
    } else {
      const double u = rng.uniform();
      if (u < 0.4) {  // a second row, back to back
        for (double t = s; t + bay <= end; t += bay) {
          if (rng.uniform() < occupancy) {
            placeBayCar(placer, p, t + 0.5 * bay + rng.uniform(-0.1, 0.1), side, p.bay_depth_m + rng.uniform(0.2, 0.8), rng);
          }
        }
      } else if (u < 0.75) {  // a planted island
        for (double t = s + rng.uniform(0.0, 4.0); t < end; t += rng.uniform(6.0, 12.0)) {
          if (rng.uniform() < 0.6) {
            placer.place(makeTree(rng), t, side, back + 1.0, 0.4, -0.4, 0.4, aisle);
          } else {
            placer.place(makeBush(rng), t, side, back + 1.2, 1.0, -1.0, 1.0, aisle);
          }
        }
      } else {  // a shop or campus building front
        const double len = std::max(5.0, end - s - 1.0), depth = rng.uniform(10.0, 20.0);
        placer.place(makeBuilding(len, depth, rng.uniform(4.0, 12.0), rng), 0.5 * (s + end), side,
                     back + rng.uniform(1.0, 3.0), 0.5 * len, -1.5, depth, aisle);
      }
      for (double t = s + rng.uniform(0.0, 10.0); t < end; t += rng.uniform(20.0, 30.0)) {
        placer.place(makePole(PoleKind::Light, rng), t, side, back + 0.4, 0.25, -0.25, 0.25, aisle);
      }
    }
    s = end + rng.uniform(0.0, 3.0);
  }
}

// ---- traffic ---------------------------------------------------------------------------------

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

void addTraffic(Scene& scene, const Preset& preset, double scale, Rng& rng) {
  // The densities x scale (x 1.0 is exact: the default draws are unchanged).
  Preset p = preset;
  for (double* per_km : {&p.oncoming_per_km, &p.same_direction_per_km, &p.cyclists_per_km, &p.pedestrians_per_km}) *per_km *= scale;
  const DrivePlan& plan = scene.plan();
  const double T = static_cast<double>(plan.frames()) * plan.period_s;
  const double s_begin = plan.states.front().route_s, s_end = plan.states.back().route_s;
  const auto sway = [&](Motion& m) {
    m.sway_m = rng.uniform(0.0, 3.0);
    m.sway_omega = 2.0 * kPi / rng.uniform(10.0, 30.0);
    m.sway_phase = rng.uniform(0.0, 2.0 * kPi);
  };
  const auto gap = [&](double per_km) { return 15.0 + rng.uniform(0.0, 2.0 * std::max(1000.0 / per_km - 15.0, 1.0)); };
  // Oncoming lanes (against the main road's direction, at positive offsets).
  if (p.oncoming_per_km > 0.0) {
    for (int lane = 0; lane < p.lanes_per_direction; ++lane) {
      const double v = rng.uniform(p.traffic_speed_min_mps, p.traffic_speed_max_mps);
      for (double s = s_begin - 100.0; s < s_end + v * T + 150.0; s += gap(p.oncoming_per_km)) {
        Motion m;
        m.offset_m = -p.laneOffset(lane);
        m.reverse = true;
        m.s0 = s;
        m.speed_mps = v;
        sway(m);
        scene.addMoving(makeCar(rng), m);
      }
    }
  }
  // Other lanes of the ego's direction: overtaking and overtaken cars.
  if (p.same_direction_per_km > 0.0) {
    for (int lane = 0; lane < p.lanes_per_direction; ++lane) {
      if (lane == p.ego_lane) continue;
      const double v = rng.uniform(p.traffic_speed_min_mps, p.traffic_speed_max_mps);
      for (double s = s_begin - v * T - 200.0; s < s_end + 200.0; s += gap(p.same_direction_per_km)) {
        Motion m;
        m.offset_m = p.laneOffset(lane);
        m.s0 = s;
        m.speed_mps = v;
        sway(m);
        scene.addMoving(makeCar(rng), m);
      }
    }
  }
  // A lead car ahead in the ego lane, and in town sometimes one behind.
  const double ego_offset = plan.route.ego_lane_offset;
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
  // Cyclists in the bike lanes, both directions.
  if (p.cyclists_per_km > 0.0) {
    const double bike = p.median_m + p.lanes_per_direction * p.lane_width_m + 0.5;
    for (int dir : {-1, 1}) {
      for (double s = s_begin - 60.0; s < s_end + 60.0; s += gap(0.5 * p.cyclists_per_km)) {
        const double v = rng.uniform(4.0, 6.0), sway = rng.uniform(0.0, 1.0), period = rng.uniform(8.0, 20.0),
                     phase = rng.uniform(0.0, 2.0 * kPi);
        scene.addMoving(makeCyclist(rng), alongMainRoad(dir * bike, dir > 0, s, v, sway, period, phase));
      }
    }
  }
  // Cars crossing at side streets, a few seconds before or after the ego vehicle passes: scale
  // chances per crossing (its whole part, plus one more with the fraction's probability; at 1 the
  // draws are the preset's).
  const int whole = static_cast<int>(scale);
  const double fraction = scale - whole;
  for (std::size_t k = 0; k < plan.route.crossing_s.size(); ++k) {
    int chances = whole;
    if (fraction > 0.0 && rng.uniform() < fraction) ++chances;
    for (int c = 0; c < chances; ++c) {
      double t_cross = 0.0;
      if (!crossingTime(plan, k, p.crossing_car_probability, 3.0, 8.0, rng, t_cross)) continue;
      const double v = p.environment == Environment::Parking ? rng.uniform(p.traffic_speed_min_mps, p.traffic_speed_max_mps)
                                                             : rng.uniform(6.0, 10.0);
      const bool reverse = rng.uniform() < 0.5;
      scene.addMoving(makeCar(rng), acrossMainRoad(plan.route, k, t_cross, v, reverse, reverse ? -p.laneOffset(0) : p.laneOffset(0)));
    }
  }
  if (p.pedestrians_per_km > 0.0) addPedestrians(scene, p, rng);
}

}  // namespace

void populateScene(Scene& scene, RoadRaster& raster, const Preset& preset, const SceneOptions& options, Rng& rng) {
  // The main road first, then the side streets (which get what still fits).
  std::vector<const Lane*> lanes{&scene.plan().route.main};
  for (const Lane& street : scene.plan().route.side_streets) lanes.push_back(&street);
  for (const Lane* lane : lanes) {
    Placer placer(scene, raster, *lane);
    for (int side : {1, -1}) {
      Rng side_rng = rng.split();
      switch (preset.environment) {
        case Environment::Urban: placeUrbanSide(placer, preset, side, side_rng); break;
        case Environment::Country: placeCountrySide(placer, preset, side, side_rng); break;
        case Environment::Highway: placeHighwaySide(placer, preset, side, side_rng); break;
        case Environment::Corridor: placeCorridorSide(placer, preset, side); break;
        case Environment::Parking: placeParkingSide(placer, preset, side, side_rng); break;
      }
    }
  }
  if (options.moving_objects) {
    Rng traffic = rng.split();
    addTraffic(scene, preset, options.traffic_scale, traffic);
  }
  scene.buildIndex();
}

}  // namespace pwclo::synth
