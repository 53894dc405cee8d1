// A sparse 2D raster over the world, stored in tiles only where the route passes: the distance
// to the nearest road centre line (for the road's crown and curbs, and to keep scenery off the
// road) and an occupancy layer (so that scenery placed on one pass of a loop is not placed again
// over itself on the next).
#pragma once

#include <cstdint>
#include <memory>
#include <unordered_map>

#include "synth/route.h"

namespace pcl_pwclo::synth {

/// An oriented rectangle on the ground: centre, heading, half length (along the heading) and
/// half width.
struct Footprint {
  Vec2 center = Vec2::Zero();
  double yaw = 0.0, half_length = 0.5, half_width = 0.5;
};

class RoadRaster {
 public:
  /// `cell_m`: raster resolution; `reach_m`: distances beyond it are reported as `reach_m`.
  explicit RoadRaster(double cell_m = 0.5, double reach_m = 16.0);

  /// Lowers the distance layer to the distance from `lane`'s centre line (within reach).
  void addLane(const Lane& lane);
  /// Distance to the nearest centre line added (bilinear between cell centres), at most reach().
  double distance(double x, double y) const;
  double reach() const { return reach_; }

  /// The smallest road distance over the footprint (sampled at about the cell size).
  double minDistance(const Footprint& f) const;
  /// True when no cell of the footprint is occupied.
  bool isFree(const Footprint& f) const;
  /// Marks the footprint's cells occupied.
  void occupy(const Footprint& f);

 private:
  static constexpr int kTile = 64;  // cells per tile side
  struct Tile {
    float distance[kTile * kTile];
    std::uint8_t occupied[kTile * kTile];
  };
  static std::uint64_t key(std::int64_t tx, std::int64_t ty);
  const Tile* findTile(std::int64_t tx, std::int64_t ty) const;
  Tile& tile(std::int64_t tx, std::int64_t ty);
  float cellDistance(std::int64_t ix, std::int64_t iy) const;
  template <typename F>
  void forEachCell(const Footprint& f, F&& visit) const;

  double cell_, reach_;
  std::unordered_map<std::uint64_t, std::unique_ptr<Tile>> tiles_;
};

}  // namespace pcl_pwclo::synth
