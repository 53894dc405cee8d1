// Highway scenery along one side of a road: the median barrier, guard rails, noise barriers, trees, light
// poles and gantries (docs/spec/synthetic-lidar.md §3.2).
#include "synth/environments.h"

#include "synth/objects.h"
#include "synth/placer.h"

namespace pcl_pwclo::synth::detail {

void placeHighwaySide(Placer& placer, const Preset& p, int side, Rng& rng) {
  const double L = placer.lane().length();
  const double w = p.roadHalfWidth();
  // The median barrier (once) and the guard rail along the shoulder.
  if (side > 0) {
    placer.placeRun(
        0.0, L, 10.0, 1, 0.0, -0.25, 0.25, 0.0, [] { return makeWall(10.0, 0.9, 0.5, 0.45f); }, false);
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

}  // namespace pcl_pwclo::synth::detail
