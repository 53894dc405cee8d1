// Parking scenery along one side of an aisle: perpendicular bays with parked cars, deck pillars and walls,
// planted islands, building fronts and light poles (docs/spec/synthetic-lidar.md §3.2-§3.3).
#include "synth/environments.h"

#include <algorithm>
#include <vector>

#include "synth/objects.h"
#include "synth/placer.h"

namespace pcl_pwclo::synth::detail {
namespace {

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

}  // namespace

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
        placer.place(makePillar(0.4, storey, static_cast<float>(rng.uniform(0.35, 0.55))), t, side, aisle + 0.4, 0.2,
                     -0.2, 0.2, aisle - 0.1);
      }
      if (rng.uniform() < occupancy)
        placeBayCar(placer, p, t + 0.5 * bay + rng.uniform(-0.1, 0.1), side, rng.uniform(0.2, 0.8), rng);
    }
    if (deck) {
      // The wall behind the bays, a storey high (an open deck: no ceiling is modelled).
      const float refl = static_cast<float>(rng.uniform(0.3, 0.55));
      placer.placeRun(s, end, 5.0, side, back + 0.5, -0.15, 0.15, aisle,
                      [&] { return makeWall(5.0, storey, 0.3, refl); });
    } else {
      const double u = rng.uniform();
      if (u < 0.4) {  // a second row, back to back
        for (double t = s; t + bay <= end; t += bay) {
          if (rng.uniform() < occupancy) {
            placeBayCar(placer, p, t + 0.5 * bay + rng.uniform(-0.1, 0.1), side, p.bay_depth_m + rng.uniform(0.2, 0.8),
                        rng);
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

}  // namespace pcl_pwclo::synth::detail
