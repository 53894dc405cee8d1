// Pose files as the evaluation takes them: where the ground truth and the results lie, which
// sequences to evaluate, and the checks on every pose (row count, NaN, orthonormality) with the
// errors that name the file, the value and the fix.
#pragma once

#include <string>
#include <vector>

#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo {

/// Thresholds on orthonormalityError(R) (max |R^T R - I| entry, or |det R - 1|) of a pose.
struct OrthonormalityPolicy {
  /// Up to here a rotation is used as it is: the digits of a text file (KITTI's ground truth
  /// reaches 2.8e-7), which the devkit uses unchanged too.
  double use_as_is = 1e-5;
  /// Up to here the rotation is replaced by the nearest rotation (SVD), with one warning per
  /// file; beyond it the pose is not a rotation (a wrong column order, a scaled matrix) and the
  /// file is rejected.
  double reject_above = 1e-2;
  /// False: the rotations between use_as_is and reject_above are used as given (one warning per
  /// file says so), as the devkit does; evaluateFolders() sets this in devkit precision.
  bool orthonormalise = true;
};

/// Checks every rotation of `poses` (read from `path`, for the messages) under `policy`:
/// orthonormalises the close ones, or keeps them as given when !policy.orthonormalise (one
/// warning naming the count and the worst frame either way) and throws
/// pcl_pwclo::Error naming the file, the row and the error for a far one.
std::vector<SE3> checkRotations(std::vector<SE3> poses, const std::string& path,
                                const OrthonormalityPolicy& policy = {});

/// readPosesKitti() (12 finite numbers a line, errors at path:line) + checkRotations(); an empty
/// file is an error.
std::vector<SE3> readPosesForEvaluation(const std::string& path, const OrthonormalityPolicy& policy = {});

/// Throws pcl_pwclo::Error naming both files and both counts when they differ (the devkit stops too).
void requireSameFrameCount(const std::vector<SE3>& gt, const std::string& gt_path, const std::vector<SE3>& result,
                           const std::string& result_path);

/// The folder that holds the ground truth NN.txt files: ROOT/poses when ROOT is a KITTI dataset
/// root, else ROOT itself when it holds NN.txt directly (as data/kitti_gt_poses). Throws otherwise.
std::string groundTruthPoseDir(const std::string& root);

/// The sequence names NN of the files NN.txt in `dir` (names of digits only), sorted.
std::vector<std::string> sequencesInFolder(const std::string& dir);

/// Parses "07,08,09,10", "7,8", "00-10" or a mix into two-digit names ("7" -> "07"); other
/// names are kept as given. Throws pcl_pwclo::Error for an empty item or a reversed range.
std::vector<std::string> parseSequenceList(const std::string& text);

/// Parses "100,200,300" into lengths in metres (throws pcl_pwclo::Error naming a bad item).
std::vector<double> parseLengthList(const std::string& text);

}  // namespace pcl_pwclo
