#include "synth/world.h"

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/util/error.h"
#include "synth/seeding.h"

namespace pcl_pwclo::synth {

std::vector<SE3> readTrajectoryLidar(const std::string& path, std::size_t start, std::size_t frames) {
  const std::vector<SE3> cam = readPosesKitti(path);
  if (cam.size() < 2) {
    throw Error(path + ": " + std::to_string(cam.size()) +
                " poses; a trajectory needs at least 2 (a KITTI pose file, 12 numbers a line)");
  }
  if (start + 2 > cam.size()) {
    throw Error(path + ": start frame " + std::to_string(start) + " leaves fewer than 2 of its " +
                std::to_string(cam.size()) + " poses; choose a smaller start");
  }
  const std::size_t n = frames == 0 ? cam.size() - start : frames;
  if (start + n > cam.size()) {
    throw Error(path + ": " + std::to_string(n) + " frames asked from frame " + std::to_string(start) +
                " but the file holds " + std::to_string(cam.size()) + " poses; ask for at most " +
                std::to_string(cam.size() - start) + " frames");
  }
  const SE3 Tr = kittiSequence00Calibration().Tr;
  const SE3 first_inv = inverse(orthonormalize(cameraToLidar(cam[start], Tr)));
  std::vector<SE3> lidar;
  for (std::size_t i = start; i < start + n; ++i) {
    lidar.push_back(compose(first_inv, orthonormalize(cameraToLidar(cam[i], Tr))));
  }
  return lidar;
}

World::World(const WorldOptions& options) : options_(options), preset_(&presetByName(options.preset)) {
  const Preset& p = *preset_;
  if (options.trajectory_file.empty() && options.frames == 0) {
    throw Error("frames: 0 frames asked; give at least 1 (e.g. --frames 100)");
  }
  if (!(options.traffic_scale >= 0.0 && options.traffic_scale <= 20.0)) {
    throw Error("traffic scale " + std::to_string(options.traffic_scale) +
                ": give a factor in 0..20 (1: the preset's traffic, 3: three times the moving objects per km)");
  }
  if (!(options.vibration_deg >= 0.0 && options.vibration_deg <= 2.0)) {
    throw Error("vibration " + std::to_string(options.vibration_deg) +
                " deg: give a standard deviation of the per-frame pitch and roll in 0..2 degrees (0: none, the "
                "default; 0.3: a rough road)");
  }
  const double period = options.sensor.period_s;
  Rng sensor_rng(streamSeed(options.seed, kSensorStream));
  sensor_ = std::make_unique<SensorModel>(options.sensor, sensor_rng);

  // Route and planar drive.
  Rng route_rng(streamSeed(options.seed, kRouteStream));
  if (options.trajectory_file.empty()) {
    plan_ = std::make_unique<DrivePlan>(planPresetDrive(p, options.frames, period, route_rng));
  } else {
    const auto poses = readTrajectoryLidar(options.trajectory_file, options.trajectory_start, options.frames);
    plan_ = std::make_unique<DrivePlan>(planDriveAlong(poses, p, period, route_rng));
  }
  // Road raster and ground.
  raster_ = std::make_unique<RoadRaster>();
  raster_->addLane(plan_->route.main);
  for (const auto& street : plan_->route.side_streets) raster_->addLane(street);
  GroundConfig gc;
  gc.road_half_width_m = p.roadHalfWidth();
  gc.curb_height_m = p.curb_height_m;
  gc.sidewalk_m = p.sidewalk_m;
  ground_ = std::make_unique<Ground>(Terrain(streamSeed(options.seed, kTerrainStream)), *raster_, gc);
  // The sensor on the ground, then the scene around the route.
  Rng body_rng(streamSeed(options.seed, kBodyMotionStream));
  constexpr double kRad = 3.14159265358979323846 / 180.0;
  const MountAngles mount{options.sensor.mount_yaw_deg * kRad, options.sensor.mount_pitch_deg * kRad,
                          options.sensor.mount_roll_deg * kRad};
  ego_ = std::make_unique<EgoTrajectory>(
      placeOnGround(*plan_, *ground_, options.sensor.height_m, body_rng, mount, options.vibration_deg * kRad));
  scene_ = std::make_unique<Scene>(*plan_, *ground_);
  Rng scene_rng(streamSeed(options.seed, kSceneStream));
  SceneOptions so;
  so.moving_objects = options.moving_objects;
  so.traffic_scale = options.traffic_scale;
  populateScene(*scene_, *raster_, p, so, scene_rng);
  caster_ = std::make_unique<RayCaster>(*scene_, *sensor_);
}

World::~World() = default;

ScanOutput World::scan(std::size_t i) const {
  Rng rng(streamSeed(options_.seed, kFrameStream, i));
  return caster_->scan(*ego_, i, rng);
}

std::vector<SE3> World::cameraPoses() const {
  const SE3 Tr = kittiSequence00Calibration().Tr;
  std::vector<SE3> cam;
  for (const SE3& T : lidarPoses()) cam.push_back(lidarToCamera(T, Tr));
  return cam;
}

}  // namespace pcl_pwclo::synth
