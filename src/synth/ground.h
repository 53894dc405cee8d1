// The ground surface: the terrain, the road's crown (a cross-fall towards the curbs), and the
// curb step up to the sidewalk (docs/spec/synthetic-lidar.md §3.1-§3.2). Rays are traced against it
// by sphere tracing with the terrain's slope bound, stepping exactly onto the curb line.
#pragma once

#include <Eigen/Core>

#include "synth/road_raster.h"
#include "synth/terrain.h"

namespace pcl_pwclo::synth {

struct GroundConfig {
  double road_half_width_m = 6.5;  ///< the curb line, from the nearest centre line
  double curb_height_m = 0.13;
  double sidewalk_m = 3.0;     ///< paved beyond the curb, then grass
  double crown_slope = 0.015;  ///< cross-fall of the road surface
};

class Ground {
 public:
  /// `raster` must outlive the ground.
  Ground(const Terrain& terrain, const RoadRaster& raster, const GroundConfig& config);

  /// Height of the surface at (x, y).
  double height(double x, double y) const;
  /// Height without the curb step (the road surface continued), and the road distance.
  double smoothHeight(double x, double y, double road_distance) const;
  /// Reflectivity of the surface at (x, y): asphalt, paving or grass.
  float reflectivity(double x, double y) const;
  /// The first hit of the ray o + t d (d unit) with 0 < t < t_max; false on a miss.
  bool intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, double& t) const;

  const GroundConfig& config() const { return config_; }
  const Terrain& terrain() const { return terrain_; }

 private:
  Terrain terrain_;
  const RoadRaster& raster_;
  GroundConfig config_;
  double slope_bound_;
};

}  // namespace pcl_pwclo::synth
