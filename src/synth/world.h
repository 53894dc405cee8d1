// Everything that stays fixed over one synthetic sequence, built once from the options: the
// drive plan and route, the road raster and ground, the ego trajectory, the scene and the sensor.
// Any frame can then be scanned on its own (and on any thread): frame i draws its randomness from
// a stream seeded by (seed, i), so the files do not depend on the order or the thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pcl_pwclo/synth/world_options.h"
#include "synth/raycast.h"
#include "synth/scene_builder.h"

namespace pcl_pwclo::synth {

class World {
 public:
  /// Builds the world; throws pcl_pwclo::Error for bad options (unknown preset, no frames, a
  /// malformed or too short trajectory file), naming the value and the fix.
  explicit World(const WorldOptions& options);
  ~World();

  std::size_t frames() const { return ego_->frames(); }
  /// Scans frame i (deterministic in the options and i).
  ScanOutput scan(std::size_t i) const;
  /// Ground truth: the LiDAR poses relative to frame 0, and the same in KITTI's camera frame
  /// (Tr * T_lidar * Tr^-1 with KITTI sequence 00's Tr).
  std::vector<SE3> lidarPoses() const { return ego_->lidarPoses(); }
  std::vector<SE3> cameraPoses() const;

  const WorldOptions& options() const { return options_; }
  const Preset& preset() const { return *preset_; }
  const DrivePlan& plan() const { return *plan_; }
  const Ground& ground() const { return *ground_; }
  const RoadRaster& raster() const { return *raster_; }
  const EgoTrajectory& ego() const { return *ego_; }
  const Scene& scene() const { return *scene_; }
  const SensorModel& sensor() const { return *sensor_; }
  const RayCaster& caster() const { return *caster_; }

 private:
  WorldOptions options_;
  const Preset* preset_;
  std::unique_ptr<DrivePlan> plan_;
  std::unique_ptr<RoadRaster> raster_;
  std::unique_ptr<Ground> ground_;
  std::unique_ptr<EgoTrajectory> ego_;
  std::unique_ptr<Scene> scene_;
  std::unique_ptr<SensorModel> sensor_;
  std::unique_ptr<RayCaster> caster_;
};

/// Reads a KITTI camera-frame trajectory, keeps `frames` poses from `start` (all when 0), and
/// returns them in the LiDAR frame relative to the first kept pose. Throws pcl_pwclo::Error naming the
/// file for a malformed file or too few poses.
std::vector<SE3> readTrajectoryLidar(const std::string& path, std::size_t start, std::size_t frames);

}  // namespace pcl_pwclo::synth
