// pwclo_synth: synthetic HDL-64E LiDAR sequences with exact ground truth, in the KITTI layout.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "pcl_pwclo/core/error.h"
#include "pcl_pwclo/core/synth/sequence_writer.h"

int main(int argc, char** argv) {
  namespace synth = pwclo::synth;
  CLI::App app{
      "pwclo_synth - write a synthetic LiDAR sequence in the KITTI odometry layout.\n\n"
      "Simulates a Velodyne HDL-64E (64 beams in two blocks, ~2083 azimuth steps, 120 m, 2 cm noise,\n"
      "drop-outs, reflectance in [0, 1]) 1.73 m above the road on a car driving through a procedural\n"
      "street scene (facades, curbs, poles, signs, trees, bushes, walls, fences, parked cars) with\n"
      "moving cars and cyclists. Writes\n"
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
      "With --trajectory the car follows a KITTI pose file's horizontal path and heading (converted\n"
      "to the LiDAR frame with sequence 00's Tr); height, pitch and roll follow the synthetic road so\n"
      "that the sensor stays 1.73 m above it, and the preset chooses the scenery and traffic.\n\n"
      "Examples:\n"
      "  pwclo_synth --out data/synth --sequence 00 --frames 500 --preset urban --seed 1\n"
      "  pwclo_synth --out data/synth --sequence 01 --frames 1100 --preset highway --seed 2 --threads 2\n"
      "  pwclo_synth --out data/synth --sequence 05 --trajectory data/kitti_gt_poses/05.txt --seed 5\n"
      "  pwclo_synth --out /tmp/static --frames 20 --no-moving-objects --overwrite\n"};
  synth::SequenceOptions opt;
  synth::WorldOptions& w = opt.world;
  std::size_t frames = 0;
  std::string layout = "two-block";
  bool no_moving = false, quiet = false;
  app.add_option("--out", opt.root, "dataset root to write into (created when missing)")->required();
  app.add_option("--sequence", opt.sequence, "sequence folder name, KITTI style 00..21")->capture_default_str();
  auto* frames_opt = app.add_option("--frames", frames, "number of frames (default with --trajectory: all its poses)");
  app.add_option("--preset", w.preset, "urban, country, highway or corridor")->capture_default_str();
  app.add_option("--seed", w.seed, "random seed: everything (scene, motion, noise) follows from it")->capture_default_str();
  app.add_option("--threads", opt.threads, "worker threads over frames (0: all cores); the files do not depend on it")
      ->capture_default_str();
  app.add_flag("--overwrite", opt.overwrite, "replace an existing sequence folder and pose file");
  app.add_option("--trajectory", w.trajectory_file, "drive along this KITTI camera-frame pose file")->check(CLI::ExistingFile);
  app.add_option("--trajectory-start", w.trajectory_start, "first pose of --trajectory to use")->capture_default_str();
  app.add_flag("--rolling-shutter", w.sensor.rolling_shutter,
               "fire each column at its own time and compensate the ego motion (moving objects stay smeared)");
  app.add_flag("--no-moving-objects", no_moving, "a static world: no moving cars or cyclists");
  app.add_option("--beams", layout, "elevation layout: two-block (the real HDL-64E) or uniform")
      ->check(CLI::IsMember({"two-block", "uniform"}))->capture_default_str();
  app.add_option("--jitter-deg", w.sensor.jitter_deg, "per-laser elevation jitter, uniform +-")->capture_default_str();
  app.add_option("--azimuth-steps", w.sensor.azimuth_steps, "firings per laser per revolution")->capture_default_str();
  app.add_option("--range-noise", w.sensor.range_noise_m, "range noise sigma along the ray, metres")->capture_default_str();
  app.add_option("--dropout", w.sensor.dropout, "random drop-out probability per ray")->capture_default_str();
  app.add_option("--max-range", w.sensor.max_range_m, "maximum range for bright targets, metres")->capture_default_str();
  app.add_flag("--quiet", quiet, "no progress line");
  CLI11_PARSE(app, argc, argv);
  try {
    if (frames_opt->count() > 0 && frames == 0) {
      throw pwclo::Error("--frames 0: nothing to generate; give at least 1 frame");
    }
    if (frames_opt->count() == 0 && w.trajectory_file.empty()) {
      throw pwclo::Error("--frames is required (unless --trajectory gives the poses); e.g. --frames 500");
    }
    w.frames = frames;
    w.moving_objects = !no_moving;
    w.sensor.layout = layout == "uniform" ? synth::BeamLayout::Uniform : synth::BeamLayout::TwoBlock;
    opt.progress = !quiet;
    const synth::SequenceSummary s = synth::writeSyntheticSequence(opt);
    std::printf("wrote %s/sequences/%s: %zu frames, %.1f m, %.0f points/scan, %zu static + %zu moving objects, "
                "%.1f s (%.0f ms/frame)\n",
                opt.root.c_str(), opt.sequence.c_str(), s.frames, s.path_length_m,
                static_cast<double>(s.points) / static_cast<double>(s.frames), s.static_bodies, s.moving_bodies,
                s.seconds, 1000.0 * s.seconds / static_cast<double>(s.frames));
  } catch (const pwclo::Error& e) {
    std::cerr << "pwclo_synth: error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
