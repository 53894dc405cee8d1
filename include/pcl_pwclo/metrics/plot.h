// Plots of an evaluation with gnuplot (the tool the KITTI devkit itself uses): for each sequence
// the top-down x-z trajectories of every method against the ground truth, the errors against the
// segment length, the errors along the trajectory and the time per frame pair; plus the pooled
// errors against length.
#pragma once

#include <string>
#include <vector>

#include "pcl_pwclo/metrics/evaluation.h"

namespace pcl_pwclo {

/// True when `gnuplot` runs (found on PATH).
bool gnuplotAvailable();

/// Writes OUT/plots/: the data (data/*.dat) and one gnuplot script per figure (*.gp), always; and,
/// when gnuplot is available, the PNGs (traj_NN.png, length_NN.png, length_all.png,
/// frames_NN.png, and time_NN.png when any method has timings), each rendered to a temporary name and renamed when
/// complete. Without gnuplot (or when it fails) it warns and returns no PNG; the caller's tables are unaffected.
/// Returns the PNG paths written.
std::vector<std::string> writePlots(const std::string& out_dir, const Evaluation& ev);

}  // namespace pcl_pwclo
