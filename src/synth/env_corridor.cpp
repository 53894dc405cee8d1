// The corridor: smooth walls along both sides of a road, the deliberately degenerate preset
// (docs/spec/synthetic-lidar.md §3.2).
#include "synth/environments.h"

#include "synth/objects.h"
#include "synth/placer.h"

namespace pcl_pwclo::synth::detail {

/// Smooth walls close to the road and nothing else: translation along the road is unobservable
/// from the geometry (docs/spec/synthetic-lidar.md §3.2, the degenerate case).
void placeCorridorSide(Placer& placer, const Preset& p, int side) {
  const double d = p.roadHalfWidth() + 1.0;
  placer.placeRun(0.0, placer.lane().length(), 10.0, side, d, -0.2, 0.2, 0.0,
                  [] { return makeWall(10.0, 5.0, 0.4, 0.4f); });
}

}  // namespace pcl_pwclo::synth::detail
