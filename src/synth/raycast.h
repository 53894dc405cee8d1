// The ray caster: one scan of the sensor (any beam table) through a synthetic scene
// (docs/spec/synthetic-lidar.md §3.6).
// Per frame, the bodies within range are bucketed by the azimuth columns their bounding spheres
// cover (sorted near to far, so a ray stops testing once it has a nearer hit); the ground is
// traced last, only up to the nearest object hit. Then range noise, drop-outs, range limits of
// dark surfaces and the reflectance model turn hits into points.
#pragma once

#include <cstdint>
#include <vector>

#include "pcl_pwclo/dataset/scan.h"
#include "pcl_pwclo/util/random.h"
#include "synth/scene.h"
#include "synth/sensor.h"
#include "synth/trajectory.h"

namespace pcl_pwclo::synth {

struct ScanOutput {
  Scan scan;                          ///< x y z reflectance in the sensor frame at the frame time
  std::vector<std::uint32_t> labels;  ///< one per point (see Label)
};

class RayCaster {
 public:
  /// The scene and the sensor must outlive the caster.
  RayCaster(const Scene& scene, const SensorModel& sensor) : scene_(scene), sensor_(sensor) {}

  /// Scans frame `frame` of the trajectory. Points are ordered by beam (highest first), then by
  /// firing order. `rng` supplies the per-ray randomness (noise, drop-outs, foliage, glass).
  /// With config().rolling_shutter each column fires at its own time and the points are then
  /// expressed in the sensor frame at the frame time (ego motion compensated).
  ScanOutput scan(const EgoTrajectory& ego, std::size_t frame, Rng& rng) const;

  /// The nearest hit of the world ray o + t d with the moving bodies alone, posed at `time_s`
  /// (every surface counts as solid). Returns false when it misses them all.
  bool castMovingOnly(const Vec3& o, const Vec3& d, double time_s, double& t, std::uint32_t& label) const;

 private:
  const Scene& scene_;
  const SensorModel& sensor_;
};

}  // namespace pcl_pwclo::synth
