// Country scenery along one side of a road: fences, walls and hedges, rows and groves of trees, woods, houses,
// bushes and poles (docs/spec/synthetic-lidar.md §3.2-§3.4).
#include "synth/environments.h"

#include "synth/objects.h"
#include "synth/placer.h"

namespace pcl_pwclo::synth::detail {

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
        placer.place(makeCar(rng), s + 0.5 * stretch + rng.uniform(-3.0, 3.0), side, w + 0.5 * setback, 2.5, -1.0, 1.0,
                     w + 1.0);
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

}  // namespace pcl_pwclo::synth::detail
