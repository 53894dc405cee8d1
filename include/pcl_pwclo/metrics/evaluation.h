// One evaluation: methods (result folders) x sequences against the ground truth, with the KITTI
// metric's records and its three labelled averages, ATE and per-frame errors, and the time per
// frame pair where the folders hold pwclo_odometry's timings. What pwclo_eval prints, writes and
// plots is computed here.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "pcl_pwclo/metrics/input.h"
#include "pcl_pwclo/metrics/kitti_metric.h"
#include "pcl_pwclo/metrics/timing.h"
#include "pcl_pwclo/metrics/trajectory.h"

namespace pcl_pwclo {

/// One method on one sequence.
struct SequenceEvaluation {
  std::string sequence;  ///< "07"
  std::size_t frames = 0;
  double path_length_m = 0.0;          ///< ground-truth path length
  std::vector<SegmentRecord> records;  ///< every (start frame, length) record
  ErrorMean mean;                      ///< per-sequence mean (no value when no record exists)
  std::vector<ErrorMean> per_length;   ///< per options.lengths_m entry (>= 3 records, else none)
  double ate_m = 0.0;                  ///< RMSE after a rigid alignment
  std::vector<FrameError> frame_errors;
  std::vector<Vec3> gt_positions, result_positions;  ///< for the trajectory plots
};

/// One method (a result folder) on every evaluated sequence.
struct MethodEvaluation {
  std::string name;  ///< the result folder's name
  std::string result_dir;
  std::vector<SequenceEvaluation> sequences;
  ErrorMean mean_of_sequences;               ///< arithmetic mean of the per-sequence values (paper)
  ErrorMean pooled;                          ///< mean over every record of every sequence (devkit)
  std::vector<ErrorMean> pooled_per_length;  ///< per length, over all sequences' records
  std::optional<MethodTiming> timing;        ///< from NN_timings.csv / NN_summary.txt (none: not there)
};

struct Evaluation {
  MetricOptions options;
  std::string gt_dir;  ///< the folder holding the ground truth NN.txt
  std::vector<std::string> sequences;
  std::vector<MethodEvaluation> methods;
};

/// Evaluates one result trajectory against its ground truth (same size, checked by the caller).
SequenceEvaluation evaluateSequence(const std::string& sequence, const std::vector<SE3>& gt,
                                    const std::vector<SE3>& result, const MetricOptions& options);

/// Fills the averages of a method from its sequences.
void computeAverages(MethodEvaluation& method, const MetricOptions& options);

/// Reads `gt_root` (see groundTruthPoseDir()) and every result folder, and evaluates each method
/// on `sequences` (empty: the sequences for which the first result folder has an NN.txt), with
/// the folders' timings (readMethodTiming). Every input is read and checked before anything is
/// computed; errors name the file and the fix. In devkit precision the poses are evaluated as
/// given (policy.orthonormalise is taken as false), as the devkit does.
Evaluation evaluateFolders(const std::string& gt_root, const std::vector<std::string>& result_dirs,
                           std::vector<std::string> sequences, const MetricOptions& options,
                           const OrthonormalityPolicy& policy = {});

/// The name of a method: the result folder's last component ("results/pwclo/" -> "pwclo").
std::string methodName(const std::string& result_dir);

}  // namespace pcl_pwclo
