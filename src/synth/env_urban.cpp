// Urban scenery along one side of a road: buildings in two rows, walls, bushes, trees, street furniture,
// poles and parked cars (docs/spec/synthetic-lidar.md §3.2-§3.4).
#include "synth/environments.h"

#include <algorithm>
#include <vector>

#include "synth/objects.h"
#include "synth/placer.h"

namespace pcl_pwclo::synth::detail {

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
      placed = placer.place(makeBuilding(len, depth, height, rng), s + 0.5 * len, side, facade, 0.5 * len, -1.5, depth,
                            kerb_line - 1.6);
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
    placer.place(makeStreetFurniture(rng), s, side, w + rng.uniform(1.0, std::max(1.2, p.sidewalk_m - 0.8)), 2.0, -1.0,
                 1.0, w + 0.2);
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

}  // namespace pcl_pwclo::synth::detail
