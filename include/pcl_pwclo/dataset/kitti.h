// The KITTI odometry dataset layout: velodyne scans, calib.txt, times.txt and poses, read and
// written exactly as the benchmark defines them (docs/design.md, "Frames and conventions").
//
//   ROOT/sequences/NN/velodyne/NNNNNN.bin   float32 x y z reflectance, sensor frame
//   ROOT/sequences/NN/calib.txt             P0: P1: P2: P3: Tr:  (12 numbers each)
//   ROOT/sequences/NN/times.txt             one time per line, seconds
//   ROOT/poses/NN.txt                       camera-frame poses, 12 numbers per line
#pragma once

#include <array>
#include <string>
#include <vector>

#include "pcl_pwclo/dataset/scan.h"
#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo {

// ---- scans -----------------------------------------------------------------------------------

/// Reads a KITTI velodyne .bin (little-endian float32 x y z reflectance). Throws pcl_pwclo::Error for
/// a missing file or a size that is not a multiple of 16 bytes.
Scan readVelodyneBin(const std::string& path);
/// Parses the bytes of a .bin file; `path` names it in errors.
Scan parseVelodyneBin(const std::string& bytes, const std::string& path);
/// Writes a scan as a KITTI velodyne .bin (atomically).
void writeVelodyneBin(const std::string& path, const Scan& scan);

// ---- calib.txt -------------------------------------------------------------------------------

struct Calibration {
  std::array<Eigen::Matrix<double, 3, 4>, 4> P;  ///< P0..P3 projection matrices
  SE3 Tr = SE3::Identity();                      ///< velodyne -> cam0
};
/// Reads calib.txt. P0..P3 are optional (zero when absent); Tr is required.
Calibration readCalibration(const std::string& path);
/// Parses calib.txt text; `path` names it in errors.
Calibration parseCalibration(const std::string& text, const std::string& path);
void writeCalibration(const std::string& path, const Calibration& calib);
/// The calibration of KITTI odometry sequence 00 (P0..P3 and Tr, as in its calib.txt).
Calibration kittiSequence00Calibration();

// ---- times.txt -------------------------------------------------------------------------------

std::vector<double> readTimes(const std::string& path);
std::vector<double> parseTimes(const std::string& text, const std::string& path);
void writeTimes(const std::string& path, const std::vector<double>& times);

// ---- poses -----------------------------------------------------------------------------------

/// Reads a KITTI pose file: one pose per line, 12 numbers (row-major [R|t]). Blank lines are
/// ignored; any other line without exactly 12 finite numbers is an error naming path:line.
std::vector<SE3> readPosesKitti(const std::string& path);
/// Parses the text of a KITTI pose file; `path` names it in errors.
std::vector<SE3> parsePosesKitti(const std::string& text, const std::string& path);
/// Writes poses in KITTI format with 17 significant digits (double round trip is exact).
void writePosesKitti(const std::string& path, const std::vector<SE3>& poses);
/// Writes poses in TUM format: "timestamp tx ty tz qx qy qz qw", one line per pose.
void writePosesTum(const std::string& path, const std::vector<SE3>& poses, const std::vector<double>& times);
/// Reads a TUM trajectory (8 numbers a line); the timestamps go to `times` when given.
std::vector<SE3> readPosesTum(const std::string& path, std::vector<double>* times = nullptr);
std::vector<SE3> parsePosesTum(const std::string& text, const std::string& path, std::vector<double>* times = nullptr);

/// Length of the path through the poses' translations, in metres.
double pathLength(const std::vector<SE3>& poses);

// ---- a sequence in KITTI layout --------------------------------------------------------------

/// A sequence source: scans in order, with or without ground truth.
class ScanSequence {
 public:
  virtual ~ScanSequence() = default;
  virtual std::size_t size() const = 0;
  virtual Scan scan(std::size_t i) const = 0;
  /// Where scan i comes from (for messages).
  virtual std::string scanPath(std::size_t i) const = 0;
  virtual bool hasGroundTruth() const { return false; }
};

/// One sequence of a dataset in KITTI odometry layout.
class KittiSequence : public ScanSequence {
 public:
  /// Opens ROOT/sequences/NN. Ground truth (ROOT/poses/NN.txt) is loaded when present; then its
  /// pose count must equal the number of scans. `sequence` is "00".."21" (or any folder name).
  KittiSequence(const std::string& root, const std::string& sequence);

  std::size_t size() const override { return scan_paths_.size(); }
  Scan scan(std::size_t i) const override;
  std::string scanPath(std::size_t i) const override;
  bool hasGroundTruth() const override { return !poses_cam_.empty(); }

  const std::string& root() const { return root_; }
  const std::string& sequence() const { return sequence_; }
  const Calibration& calibration() const { return calib_; }
  /// times.txt (empty when the file is absent).
  const std::vector<double>& times() const { return times_; }

  /// Pose of frame i in the camera frame (ground truth). Throws without ground truth.
  const SE3& poseCamera(std::size_t i) const;
  /// Pose of frame i in the LiDAR frame: Tr^-1 * P_cam(i) * Tr.
  SE3 poseLidar(std::size_t i) const;
  /// Relative ground truth of the pair (i-1, i) in the LiDAR frame: the transform that maps scan
  /// i into scan i-1's frame, T = P_lidar(i-1)^-1 * P_lidar(i). Identity for i = 0.
  SE3 relativeLidar(std::size_t i) const;
  const std::vector<SE3>& posesCamera() const { return poses_cam_; }

 private:
  std::string root_, sequence_, dir_;
  std::vector<std::string> scan_paths_;
  Calibration calib_;
  std::vector<double> times_;
  std::vector<SE3> poses_cam_;
};

/// The path of a sequence's velodyne folder: ROOT/sequences/NN/velodyne.
std::string kittiVelodyneDir(const std::string& root, const std::string& sequence);
/// The path of frame i's scan: ROOT/sequences/NN/velodyne/%06d.bin.
std::string kittiScanPath(const std::string& root, const std::string& sequence, std::size_t i);

}  // namespace pcl_pwclo
