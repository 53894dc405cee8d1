// Writes one synthetic sequence in the KITTI odometry layout (docs/synthetic-data.md, "Output"):
//
//   ROOT/sequences/NN/velodyne/NNNNNN.bin   float32 x y z reflectance, sensor frame
//   ROOT/sequences/NN/labels/NNNNNN.label   uint32 per point: 0 static, 1 ground, 100 + k moving object k
//   ROOT/sequences/NN/calib.txt             KITTI sequence 00's P0..P3 and Tr
//   ROOT/sequences/NN/times.txt             0.1 s apart
//   ROOT/sequences/NN/synth.txt             seed, preset and every generator parameter
//   ROOT/poses/NN.txt                       camera-frame ground truth, Tr * T_lidar * Tr^-1
//
// The sequence is written into a hidden staging folder beside its destination and moved into
// place only when complete, so a failure leaves nothing half-written.
#pragma once

#include <string>

#include "pcl_pwclo/synth/world_options.h"

namespace pcl_pwclo::synth {

class World;  // src/synth/world.h

struct SequenceOptions {
  std::string root;  ///< dataset root (created when missing)
  std::string sequence = "00";
  bool overwrite = false;  ///< replace an existing sequence folder and pose file
  int threads = 0;         ///< worker threads over frames (0: all cores); never changes the bytes
  bool progress = true;    ///< a progress line on stderr
  WorldOptions world;
};

struct SequenceSummary {
  std::size_t frames = 0, points = 0;
  double path_length_m = 0.0, seconds = 0.0;
  std::size_t static_bodies = 0, moving_bodies = 0;
};

/// Generates and writes the sequence; throws pcl_pwclo::Error (naming the path or value and the fix)
/// for bad options, an existing sequence without `overwrite`, or an unwritable root.
SequenceSummary writeSyntheticSequence(const SequenceOptions& options);

/// The text of synth.txt for a world (the parameters that determine the files).
std::string describeWorld(const World& world, const std::string& sequence);

}  // namespace pcl_pwclo::synth
