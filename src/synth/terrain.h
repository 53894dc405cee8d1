// The smooth ground of the synthetic world: a gentle grade plus smooth value noise at two scales
// (hills of ~1 m over ~120 m, bumps of ~2 cm over ~5 m; docs/spec/synthetic-lidar.md §3.2). Defined
// everywhere, deterministic from a seed, with a known bound on its slope for ray marching.
#pragma once

#include <cstdint>

namespace pcl_pwclo::synth {

struct TerrainConfig {
  double grade_max = 0.02;  ///< a constant grade of up to this slope, random direction
  double hill_cell_m = 120.0, hill_amplitude_m = 0.8;
  double bump_cell_m = 5.0, bump_amplitude_m = 0.02;
};

class Terrain {
 public:
  Terrain(std::uint64_t seed, const TerrainConfig& config = {});
  /// Height (m) at (x, y).
  double height(double x, double y) const;
  /// An upper bound of |grad height| everywhere.
  double slopeBound() const { return slope_bound_; }
  /// A flat terrain (height 0), for tests.
  static Terrain flat();

 private:
  double noise(double x, double y, double cell, std::uint64_t octave) const;

  std::uint64_t seed_ = 0;
  TerrainConfig config_;
  double gx_ = 0.0, gy_ = 0.0, slope_bound_ = 0.0;
};

}  // namespace pcl_pwclo::synth
