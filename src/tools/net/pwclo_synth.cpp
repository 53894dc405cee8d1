// pwclo_synth: synthetic LiDAR sequences (HDL-64E by default, or another Velodyne or Ouster) with
// exact ground truth, in the KITTI layout.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <string>

#include "pcl_pwclo/synth/sensor_catalog.h"
#include "pcl_pwclo/synth/sequence_writer.h"
#include "pcl_pwclo/util/error.h"
#include "tools/tool_main.h"

namespace {

namespace synth = pcl_pwclo::synth;

/// One line per --sensor: its beams, vertical field of view, columns and ranges (from the catalogue).
std::string sensorTable() {
  std::string table;
  char line[200];
  for (const std::string& name : synth::sensorNames()) {
    const synth::SensorSpec& spec = synth::sensorByName(name);
    const std::vector<double> el = synth::nominalElevationsDeg(spec.config);
    std::snprintf(line, sizeof line,
                  "  %-8s %-30s %3zu beams %+6.2f..%+6.2f deg, %4d columns, %.1f-%.0f m, noise %.0f cm\n", name.c_str(),
                  spec.model.c_str(), el.size(), el.front(), el.back(), spec.config.azimuth_steps,
                  spec.config.min_range_m, spec.config.max_range_m, 100.0 * spec.config.range_noise_m);
    table += line;
  }
  return table;
}

std::string description() {
  return "pwclo_synth - write a synthetic LiDAR sequence in the KITTI odometry layout.\n\n"
         "Simulates a spinning LiDAR at 10 Hz (default: the Velodyne HDL-64E, 64 beams in two blocks,\n"
         "~2083 azimuth steps, 120 m, 2 cm noise, drop-outs, reflectance in [0, 1]) mounted 1.73 m above\n"
         "the road on a car driving through a procedural scene (facades, curbs, poles, signs, trees,\n"
         "bushes, walls, fences, parked cars; or a parking lot) with moving cars, cyclists and\n"
         "pedestrians. Writes\n"
         "  ROOT/sequences/NN/velodyne/NNNNNN.bin  float32 x y z reflectance (sensor frame)\n"
         "  ROOT/sequences/NN/labels/NNNNNN.label  uint32 per point: 0 static, 1 ground, 100+k moving object k\n"
         "  ROOT/sequences/NN/calib.txt, times.txt (KITTI sequence 00's calibration; 0.1 s apart)\n"
         "  ROOT/sequences/NN/synth.txt            seed, preset and parameters\n"
         "  ROOT/poses/NN.txt                      camera-frame ground truth (Tr * T_lidar * Tr^-1)\n"
         "The same seed and options give byte-identical files on any thread count.\n\n"
         "Presets (ego motion and scenery):\n"
         "  urban    0.6-1.1 m/frame, corners up to ~4 deg/frame, stops; buildings, parked cars, cyclists\n"
         "  country  1.1-1.5 m/frame, wide curves; trees, fences, walls, hedges, houses\n"
         "  highway  2-3 m/frame; median barrier, guard rails, noise barriers, gantries, overtaking cars\n"
         "  corridor 1.1-1.5 m/frame between two smooth walls: deliberately degenerate along the road\n"
         "  parking  0.15-0.3 m/frame along 6 m aisles: perpendicular parked cars, pillars, walls, islands,\n"
         "           pedestrians walking and crossing; most returns within a few metres\n"
         "Sensors (--sensor; figures from the makers' datasheets, docs/synthetic-data.md):\n" +
         sensorTable() +
         "--mount-height, --mount-yaw, --mount-pitch and --mount-roll place the sensor (default 1.73 m, 0 deg:\n"
         "the KITTI mount); the poses are those of the turned sensor, and its points are in its own frame.\n"
         "With --trajectory the car follows a KITTI pose file's horizontal path and heading (converted\n"
         "to the LiDAR frame with sequence 00's Tr); height, pitch and roll follow the synthetic road so\n"
         "that the sensor stays at its mount height above it, and the preset chooses the scenery and traffic.\n\n"
         "Examples:\n"
         "  pwclo_synth --out data/synth --sequence 00 --frames 500 --preset urban --seed 1\n"
         "  pwclo_synth --out data/synth --sequence 01 --frames 1100 --preset highway --seed 2 --threads 2\n"
         "  pwclo_synth --out data/synth --sequence 05 --trajectory data/kitti_gt_poses/05.txt --seed 5\n"
         "  pwclo_synth --out /tmp/static --frames 20 --no-moving-objects --overwrite\n"
         "  pwclo_synth --out data/crowded --sequence 00 --frames 100 --preset urban --seed 5 --traffic-scale 3\n"
         "  pwclo_synth --out data/synth --sequence 11 --frames 600 --preset parking --sensor vlp16 --mount-height "
         "0.6\n";
}

/// What the command line gives: the generator's options and the sensor figures that replace the
/// catalogue's (each applied only when given).
struct SynthArgs {
  synth::SequenceOptions opt;
  std::size_t frames = 0;
  std::string layout = "two-block", sensor = "hdl64";
  double mount_height = synth::SensorConfig{}.height_m, mount_pitch = 0.0, mount_yaw = 0.0, mount_roll = 0.0;
  double jitter = 0.0, range_noise = 0.0, dropout = 0.0, max_range = 0.0, min_range = 0.0;
  int azimuth_steps = 0;
  bool no_moving = false, quiet = false, rolling_shutter = false, rolling_shutter_raw = false;
  CLI::Option *frames_opt = nullptr, *beams_opt = nullptr, *jitter_opt = nullptr, *steps_opt = nullptr,
              *noise_opt = nullptr, *dropout_opt = nullptr, *max_range_opt = nullptr, *min_range_opt = nullptr;
};

/// Where it writes, how much, and the preset, seed and path of the drive.
void addSequenceOptions(CLI::App& app, SynthArgs& a) {
  synth::WorldOptions& w = a.opt.world;
  app.add_option("--out", a.opt.root, "dataset root to write into (created when missing)")->required();
  app.add_option("--sequence", a.opt.sequence, "sequence folder name, KITTI style 00..21")->capture_default_str();
  a.frames_opt = app.add_option("--frames", a.frames, "number of frames (default with --trajectory: all its poses)");
  app.add_option("--preset", w.preset, "urban, country, highway, corridor or parking")->capture_default_str();
  app.add_option("--seed", w.seed, "random seed: everything (scene, motion, noise) follows from it")
      ->capture_default_str();
  app.add_option("--threads", a.opt.threads, "worker threads over frames (0: all cores); the files do not depend on it")
      ->capture_default_str();
  app.add_flag("--overwrite", a.opt.overwrite, "replace an existing sequence folder and pose file");
  app.add_option("--trajectory", w.trajectory_file, "drive along this KITTI camera-frame pose file")
      ->check(CLI::ExistingFile);
  app.add_option("--trajectory-start", w.trajectory_start, "first pose of --trajectory to use")->capture_default_str();
  app.add_flag("--quiet", a.quiet, "no progress line");
}

/// What moves in the world and how the car shakes.
void addWorldOptions(CLI::App& app, SynthArgs& a) {
  synth::WorldOptions& w = a.opt.world;
  app.add_flag("--rolling-shutter", a.rolling_shutter,
               "fire each column at its own time and compensate the ego motion (moving objects stay smeared)");
  app.add_flag("--rolling-shutter-raw", a.rolling_shutter_raw,
               "as --rolling-shutter, but each point left in the sensor frame of its firing time, uncompensated, "
               "as a real sensor gives it (pwclo_odometry --map-deskew undoes it)");
  app.add_flag("--no-moving-objects", a.no_moving, "a static world: no moving cars or cyclists");
  app.add_option("--traffic-scale", w.traffic_scale,
                 "multiply the preset's moving cars, cyclists and pedestrians per km of route and its crossing cars "
                 "(0..20; crowded scenes: 3; the car ahead stays one; 1 gives the same files as without it)")
      ->capture_default_str();
  app.add_option("--vibration", w.vibration_deg,
                 "road vibration: per-frame pitch and roll offsets, independent normal, sigma in degrees (0..2; "
                 "0: none; the training sequences 23-28 use 0.3); the poses carry it")
      ->capture_default_str();
}

/// The LiDAR, its mount, and the figures of the catalogue's sensor a run may replace.
void addSensorOptions(CLI::App& app, SynthArgs& a) {
  app.add_option("--sensor", a.sensor, "the LiDAR: hdl64, hdl32, vlp16, vlp32c, os1-64 or os1-128 (see above)")
      ->capture_default_str();
  app.add_option("--mount-height", a.mount_height, "the sensor origin's height above the road, metres (0.1..10)")
      ->capture_default_str();
  app.add_option("--mount-pitch", a.mount_pitch,
                 "the sensor's tilt about its y axis, degrees, positive forward down (-45..45)")
      ->capture_default_str();
  app.add_option("--mount-yaw", a.mount_yaw,
                 "the sensor's turn about its z axis, degrees (-180..180): 180 points its x axis backwards, 90 to "
                 "the left")
      ->capture_default_str();
  app.add_option("--mount-roll", a.mount_roll,
                 "the sensor's tilt about its x axis, degrees, positive left side down (-45..45)")
      ->capture_default_str();
  a.beams_opt =
      app.add_option("--beams", a.layout, "hdl64 only: elevation layout two-block (the real HDL-64E) or uniform")
          ->check(CLI::IsMember({"two-block", "uniform"}))
          ->capture_default_str();
  // These replace one figure of the --sensor's (the default: the sensor's own).
  a.jitter_opt = app.add_option("--jitter-deg", a.jitter, "per-laser elevation jitter, uniform +- (default 0.05)");
  a.steps_opt =
      app.add_option("--azimuth-steps", a.azimuth_steps, "firings per laser per revolution (default: the sensor's)");
  a.noise_opt =
      app.add_option("--range-noise", a.range_noise, "range noise sigma along the ray, metres (default: the sensor's)");
  a.dropout_opt = app.add_option("--dropout", a.dropout, "random drop-out probability per ray (default 0.07)");
  a.max_range_opt =
      app.add_option("--max-range", a.max_range, "maximum range for bright targets, metres (default: the sensor's)");
  a.min_range_opt =
      app.add_option("--min-range", a.min_range, "closer returns are discarded, metres (default: the sensor's)");
}

/// The catalogue's sensor with the figures given on the command line in place of its own.
synth::SensorConfig configuredSensor(const SynthArgs& a) {
  const synth::SensorSpec& spec = synth::sensorByName(a.sensor);
  synth::SensorConfig sensor = spec.config;
  if (a.beams_opt->count() > 0) {
    if (!spec.config.elevations_deg.empty()) {
      throw pcl_pwclo::Error("--beams " + a.layout + ": only for --sensor hdl64; " + a.sensor +
                             " has its maker's elevation table");
    }
    sensor.layout = a.layout == "uniform" ? synth::BeamLayout::Uniform : synth::BeamLayout::TwoBlock;
  }
  if (a.jitter_opt->count() > 0) sensor.jitter_deg = a.jitter;
  if (a.steps_opt->count() > 0) sensor.azimuth_steps = a.azimuth_steps;
  if (a.noise_opt->count() > 0) sensor.range_noise_m = a.range_noise;
  if (a.dropout_opt->count() > 0) sensor.dropout = a.dropout;
  if (a.max_range_opt->count() > 0) sensor.max_range_m = a.max_range;
  if (a.min_range_opt->count() > 0) sensor.min_range_m = a.min_range;
  sensor.height_m = a.mount_height;
  sensor.mount_pitch_deg = a.mount_pitch;
  sensor.mount_yaw_deg = a.mount_yaw;
  sensor.mount_roll_deg = a.mount_roll;
  sensor.rolling_shutter = a.rolling_shutter || a.rolling_shutter_raw;
  sensor.rolling_shutter_raw = a.rolling_shutter_raw;
  return sensor;
}

int generate(SynthArgs& a) {
  synth::WorldOptions& w = a.opt.world;
  if (a.frames_opt->count() > 0 && a.frames == 0) {
    throw pcl_pwclo::Error("--frames 0: nothing to generate; give at least 1 frame");
  }
  if (a.frames_opt->count() == 0 && w.trajectory_file.empty()) {
    throw pcl_pwclo::Error("--frames is required (unless --trajectory gives the poses); e.g. --frames 500");
  }
  w.frames = a.frames;
  w.moving_objects = !a.no_moving;
  w.sensor = configuredSensor(a);
  a.opt.progress = !a.quiet;
  const synth::SequenceSummary s = synth::writeSyntheticSequence(a.opt);
  std::printf(
      "wrote %s/sequences/%s: %zu frames, %.1f m, %.0f points/scan, %zu static + %zu moving objects, "
      "%.1f s (%.0f ms/frame)\n",
      a.opt.root.c_str(), a.opt.sequence.c_str(), s.frames, s.path_length_m,
      static_cast<double>(s.points) / static_cast<double>(s.frames), s.static_bodies, s.moving_bodies, s.seconds,
      1000.0 * s.seconds / static_cast<double>(s.frames));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{description()};
  SynthArgs args;
  addSequenceOptions(app, args);
  addWorldOptions(app, args);
  addSensorOptions(app, args);
  CLI11_PARSE(app, argc, argv);
  return pcl_pwclo::tools::runTool("pwclo_synth", [&]() -> int { return generate(args); });
}
