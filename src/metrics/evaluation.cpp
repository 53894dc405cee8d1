#include "pcl_pwclo/metrics/evaluation.h"

#include <algorithm>
#include <filesystem>
#include <utility>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/logging.h"

namespace pcl_pwclo {
namespace fs = std::filesystem;

namespace {

std::vector<Vec3> positionsOf(const std::vector<SE3>& poses) {
  std::vector<Vec3> p;
  p.reserve(poses.size());
  for (const SE3& T : poses) p.push_back(T.topRightCorner<3, 1>());
  return p;
}

std::string poseFile(const std::string& dir, const std::string& sequence) {
  return (fs::path(dir) / (sequence + ".txt")).string();
}

}  // namespace

std::string methodName(const std::string& result_dir) {
  fs::path p = fs::path(result_dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // "dir/" -> "dir"
  std::string name = p.filename().string();
  if (name.empty() || name == "." || name == "..") name = fs::absolute(p).lexically_normal().filename().string();
  return name;
}

SequenceEvaluation evaluateSequence(const std::string& sequence, const std::vector<SE3>& gt,
                                    const std::vector<SE3>& result, const MetricOptions& options) {
  SequenceEvaluation s;
  s.sequence = sequence;
  s.frames = gt.size();
  s.path_length_m = pathLength(gt);
  s.records = segmentErrors(gt, result, options);
  s.mean = meanOfRecords(s.records, options.precision);
  for (double L : options.lengths_m) s.per_length.push_back(meanOfLength(s.records, L, options.precision));
  s.frame_errors = frameErrors(gt, result);
  s.ate_m = absoluteTrajectoryError(gt, result);
  s.gt_positions = positionsOf(gt);
  s.result_positions = positionsOf(result);
  return s;
}

void computeAverages(MethodEvaluation& method, const MetricOptions& options) {
  std::vector<ErrorMean> per_sequence;
  std::vector<SegmentRecord> all;  // the devkit's total_err: sequences concatenated in order
  for (const SequenceEvaluation& s : method.sequences) {
    per_sequence.push_back(s.mean);
    all.insert(all.end(), s.records.begin(), s.records.end());
  }
  method.mean_of_sequences = meanOfSequences(per_sequence);
  method.pooled = meanOfRecords(all, options.precision);
  method.pooled.sequences = method.mean_of_sequences.sequences;
  method.pooled_per_length.clear();
  for (double L : options.lengths_m) method.pooled_per_length.push_back(meanOfLength(all, L, options.precision));
}

namespace {

using Poses = std::vector<SE3>;

/// Every result folder exists.
void checkResultFolders(const std::vector<std::string>& result_dirs) {
  std::error_code ec;
  for (const std::string& dir : result_dirs) {
    if (!fs::is_directory(dir, ec)) {
      throw Error(dir +
                  ": no such result folder; --result-dir is a folder holding NN.txt (one "
                  "KITTI pose file per sequence)");
    }
  }
}

/// The sequences to evaluate: those given, or else those of the first result folder.
std::vector<std::string> sequencesToEvaluate(const std::vector<std::string>& result_dirs,
                                             std::vector<std::string> sequences) {
  if (sequences.empty()) {
    sequences = sequencesInFolder(result_dirs.front());
    if (sequences.empty()) {
      throw Error(result_dirs.front() +
                  ": no NN.txt result files in the folder; write one KITTI "
                  "pose file per sequence (07.txt ...) or choose the sequences with --sequences");
    }
  }
  return sequences;
}

/// The ground-truth poses of each sequence (every gt_stride-th one).
std::vector<Poses> readGroundTruth(const std::string& gt_dir, const std::vector<std::string>& sequences,
                                   const MetricOptions& options, const OrthonormalityPolicy& read_policy) {
  std::error_code ec;
  std::vector<Poses> gt;
  for (const std::string& seq : sequences) {
    const std::string path = poseFile(gt_dir, seq);
    if (!fs::exists(path, ec)) {
      throw Error(path + ": no ground truth for sequence " + seq +
                  " (KITTI has ground truth for 00-10 only); choose other --sequences");
    }
    gt.push_back(readPosesForEvaluation(path, read_policy));
    if (options.gt_stride > 1) {  // every gt_stride-th pose, as pwclo_odometry --stride reads the scans
      Poses kept;
      for (std::size_t i = 0; i < gt.back().size(); i += options.gt_stride) kept.push_back(gt.back()[i]);
      gt.back() = std::move(kept);
    }
  }
  return gt;
}

/// The result poses of each method and sequence, each as many as the ground truth's.
std::vector<std::vector<Poses>> readResults(const std::vector<std::string>& result_dirs,
                                            const std::vector<std::string>& sequences, const std::string& gt_dir,
                                            const std::vector<Poses>& gt, const OrthonormalityPolicy& read_policy) {
  std::error_code ec;
  std::vector<std::vector<Poses>> results(result_dirs.size());
  for (std::size_t m = 0; m < result_dirs.size(); ++m) {
    for (std::size_t k = 0; k < sequences.size(); ++k) {
      const std::string path = poseFile(result_dirs[m], sequences[k]);
      if (!fs::exists(path, ec)) {
        throw Error(path + ": missing: method '" + methodName(result_dirs[m]) + "' has no result for sequence " +
                    sequences[k] + "; add the file or evaluate fewer sequences with --sequences");
      }
      results[m].push_back(readPosesForEvaluation(path, read_policy));
      requireSameFrameCount(gt[k], poseFile(gt_dir, sequences[k]), results[m][k], path);
    }
  }
  return results;
}

/// Methods are named after their folders; two folders of the same name keep their paths instead.
std::vector<std::string> methodNames(const std::vector<std::string>& result_dirs) {
  std::vector<std::string> folder_names, names;
  for (const std::string& dir : result_dirs) folder_names.push_back(methodName(dir));
  for (std::size_t m = 0; m < result_dirs.size(); ++m) {
    const bool unique = std::count(folder_names.begin(), folder_names.end(), folder_names[m]) == 1;
    names.push_back(unique ? folder_names[m] : fs::path(result_dirs[m]).lexically_normal().string());
  }
  return names;
}

/// Evaluates one method's results on every sequence; warns (when `warn_empty`) of a sequence
/// too short for any record.
MethodEvaluation evaluateMethod(const std::string& name, const std::string& result_dir,
                                const std::vector<std::string>& sequences, const std::vector<Poses>& gt,
                                const std::vector<Poses>& results, const MetricOptions& options, bool warn_empty) {
  MethodEvaluation method;
  method.name = name;
  method.result_dir = result_dir;
  for (std::size_t k = 0; k < sequences.size(); ++k) {
    method.sequences.push_back(evaluateSequence(sequences[k], gt[k], results[k], options));
    const SequenceEvaluation& s = method.sequences.back();
    if (warn_empty && !s.mean.hasValue()) {
      warn("sequence " + s.sequence + ": its ground-truth path (" + std::to_string(s.path_length_m) +
           " m) is not longer than the shortest segment length, so it has no record: it has no "
           "t_rel/r_rel and is left out of the means (use shorter --lengths for short sequences)");
    }
  }
  computeAverages(method, options);
  return method;
}

}  // namespace

Evaluation evaluateFolders(const std::string& gt_root, const std::vector<std::string>& result_dirs,
                           std::vector<std::string> sequences, const MetricOptions& options,
                           const OrthonormalityPolicy& policy) {
  options.validate();
  if (result_dirs.empty()) throw Error("no result folder given; pass --result-dir DIR (DIR holds NN.txt)");
  Evaluation ev;
  ev.options = options;
  ev.gt_dir = groundTruthPoseDir(gt_root);
  checkResultFolders(result_dirs);
  sequences = sequencesToEvaluate(result_dirs, std::move(sequences));
  ev.sequences = sequences;
  // The devkit evaluates the numbers of the files as they are (metrics/devkit.h).
  OrthonormalityPolicy read_policy = policy;
  if (options.precision == MetricPrecision::kDevkitFloat32) read_policy.orthonormalise = false;

  // Read and check everything first, so that a bad file stops the run before any output.
  const std::vector<Poses> gt = readGroundTruth(ev.gt_dir, sequences, options, read_policy);
  const std::vector<std::vector<Poses>> results = readResults(result_dirs, sequences, ev.gt_dir, gt, read_policy);
  std::vector<std::optional<MethodTiming>> timings;
  for (const std::string& dir : result_dirs) timings.push_back(readMethodTiming(dir, sequences));

  const std::vector<std::string> names = methodNames(result_dirs);
  for (std::size_t m = 0; m < result_dirs.size(); ++m) {
    // (the warnings once, with the first method)
    MethodEvaluation method = evaluateMethod(names[m], result_dirs[m], sequences, gt, results[m], options, m == 0);
    method.timing = std::move(timings[m]);
    ev.methods.push_back(std::move(method));
  }
  return ev;
}

}  // namespace pcl_pwclo
