// What the environments share (docs/spec/synthetic-lidar.md §3.1-§3.2): the Placer, which puts static
// bodies beside a road, clear of every road and of each other on the raster, and fillOpenGround.
#pragma once

#include <vector>

#include "pcl_pwclo/util/random.h"
#include "synth/road_raster.h"
#include "synth/route.h"
#include "synth/scene.h"
#include "synth/shapes.h"

namespace pcl_pwclo::synth::detail {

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
  bool place(const std::vector<Part>& parts, double s, int side, double distance, double half_length, double y0,
             double y1, double min_road, bool check_occupancy = true);

  /// A run of equal segments (a fence, a wall, a guard rail...) from s0 to s1, each `segment`
  /// long and made by `make()`, following the road's curve.
  template <typename Make>
  void placeRun(double s0, double s1, double segment, int side, double distance, double y0, double y1, double min_road,
                Make&& make, bool check_occupancy = true) {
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
void fillOpenGround(Placer& placer, int side, double d0, double d1, double density, double min_road, Rng& rng);

}  // namespace pcl_pwclo::synth::detail
