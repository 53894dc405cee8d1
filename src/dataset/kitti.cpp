#include "pcl_pwclo/dataset/kitti.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/file_io.h"

namespace pcl_pwclo {
namespace fs = std::filesystem;

namespace {

// Full precision for doubles: 17 significant digits round-trip exactly.
void writeNumber(std::ostream& out, double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.16e", v);
  out << buf;
}

void writeRow12(std::ostream& out, const double* v) {
  for (int k = 0; k < 12; ++k) {
    if (k) out << ' ';
    writeNumber(out, v[k]);
  }
  out << '\n';
}

SE3 se3FromRow12(const std::vector<double>& v, std::size_t offset = 0) {
  SE3 T = SE3::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = v[offset + 4 * r + c];
  return T;
}

// The lines of a text, one at a time into a reused buffer (std::getline's rules: split at '\n',
// a last line without '\n' counts). No copy of the whole text as lines: a 10-million-line pose
// file costs its bytes plus the poses (docs/robustness.md).
class Lines {
 public:
  explicit Lines(const std::string& text) : text_(text) {}
  bool next() {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = std::min(text_.find('\n', pos_), text_.size());
    line_.assign(text_, pos_, end - pos_);
    pos_ = end + 1;
    ++number_;
    return true;
  }
  const std::string& line() const { return line_; }
  std::size_t number() const { return number_; }  ///< 1-based, for path:line messages

 private:
  const std::string& text_;
  std::size_t pos_ = 0, number_ = 0;
  std::string line_;
};

std::size_t countLines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
}

bool isBlank(const std::string& line) {
  return line.find_first_not_of(" \t\r\n") == std::string::npos;
}

bool allFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

}  // namespace

// ---- scans -----------------------------------------------------------------------------------

Scan readVelodyneBin(const std::string& path) {
  return parseVelodyneBin(readFileBytes(path), path);
}

Scan parseVelodyneBin(const std::string& bytes, const std::string& path) {
  constexpr std::size_t kRecord = 4 * sizeof(float);
  if (bytes.size() % kRecord != 0) {
    throw Error(path + ": size " + std::to_string(bytes.size()) +
                " bytes is not a multiple of 16 (KITTI .bin = float32 x y z reflectance per "
                "point); the file is truncated or not a velodyne scan");
  }
  Scan scan(static_cast<Eigen::Index>(bytes.size() / kRecord), 4);
  if (!bytes.empty()) std::memcpy(scan.data(), bytes.data(), bytes.size());
  return scan;
}

void writeVelodyneBin(const std::string& path, const Scan& scan) {
  writeFileAtomic(
      path,
      [&](std::ostream& out) {
        out.write(reinterpret_cast<const char*>(scan.data()),
                  static_cast<std::streamsize>(scan.size() * sizeof(float)));
      },
      /*binary=*/true);
}

// ---- calib.txt -------------------------------------------------------------------------------

Calibration readCalibration(const std::string& path) {
  return parseCalibration(readFileBytes(path), path);
}

Calibration parseCalibration(const std::string& text, const std::string& path) {
  Lines lines(text);
  Calibration calib;
  for (auto& P : calib.P) P.setZero();
  bool have_tr = false;
  std::vector<double> values;
  while (lines.next()) {
    const std::string& line = lines.line();
    const std::size_t n = lines.number() - 1;
    if (isBlank(line)) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) {
      throw Error(where(path, n + 1) + ": expected 'KEY: 12 numbers' (KEY one of P0 P1 P2 P3 Tr)");
    }
    std::string key = line.substr(0, colon);
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    if (!parseNumbers(line.substr(colon + 1), values) || values.size() != 12 || !allFinite(values)) {
      throw Error(where(path, n + 1) + ": '" + key + ":' needs 12 finite numbers (a row-major 3x4 matrix)");
    }
    if (key == "Tr" || key == "Tr_velo_to_cam") {
      calib.Tr = se3FromRow12(values);
      have_tr = true;
    } else if (key.size() == 2 && key[0] == 'P' && key[1] >= '0' && key[1] <= '3') {
      auto& P = calib.P[static_cast<std::size_t>(key[1] - '0')];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) P(r, c) = values[4 * r + c];
    }
    // Other keys (Tr_imu_to_velo, ...) are allowed and ignored.
  }
  if (!have_tr) {
    throw Error(path +
                ": no 'Tr:' line (the velodyne -> camera 0 transform); every KITTI "
                "odometry calib.txt has one: add it, or copy the calib.txt of the sequence");
  }
  return calib;
}

void writeCalibration(const std::string& path, const Calibration& calib) {
  writeFileAtomic(path, [&](std::ostream& out) {
    char buf[32];
    auto row = [&](const char* key, const auto& M) {
      out << key << ':';
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) {
          std::snprintf(buf, sizeof buf, " %.12e", M(r, c));
          out << buf;
        }
      out << '\n';
    };
    const char* keys[4] = {"P0", "P1", "P2", "P3"};
    for (int i = 0; i < 4; ++i) row(keys[i], calib.P[static_cast<std::size_t>(i)]);
    row("Tr", calib.Tr);
  });
}

Calibration kittiSequence00Calibration() {
  Calibration c;
  for (auto& P : c.P) {
    P << 7.188560000000e+02, 0.0, 6.071928000000e+02, 0.0, 0.0, 7.188560000000e+02, 1.852157000000e+02, 0.0, 0.0, 0.0,
        1.0, 0.0;
  }
  c.P[1](0, 3) = -3.861448000000e+02;
  c.P[2](0, 3) = 4.538225000000e+01;
  c.P[2](1, 3) = -1.130887000000e-01;
  c.P[2](2, 3) = 3.779761000000e-03;
  c.P[3](0, 3) = -3.372877000000e+02;
  c.P[3](1, 3) = 2.369057000000e+00;
  c.P[3](2, 3) = 4.915215000000e-03;
  c.Tr << 4.276802385584e-04, -9.999672484946e-01, -8.084491683471e-03, -1.198459927713e-02, -7.210626507497e-03,
      8.081198471645e-03, -9.999413164504e-01, -5.403984729748e-02, 9.999738645903e-01, 4.859485810390e-04,
      -7.206933692422e-03, -2.921968648686e-01, 0.0, 0.0, 0.0, 1.0;
  return c;
}

// ---- times.txt -------------------------------------------------------------------------------

std::vector<double> readTimes(const std::string& path) {
  return parseTimes(readFileBytes(path), path);
}

std::vector<double> parseTimes(const std::string& text, const std::string& path) {
  Lines lines(text);
  std::vector<double> times, values;
  times.reserve(countLines(text));
  while (lines.next()) {
    const std::string& line = lines.line();
    if (isBlank(line)) continue;
    if (!parseNumbers(line, values) || values.size() != 1 || !std::isfinite(values[0])) {
      throw Error(where(path, lines.number()) + ": expected one finite time in seconds per line, got '" + line + "'");
    }
    times.push_back(values[0]);
  }
  return times;
}

void writeTimes(const std::string& path, const std::vector<double>& times) {
  writeFileAtomic(path, [&](std::ostream& out) {
    char buf[40];
    for (double t : times) {
      std::snprintf(buf, sizeof buf, "%.6e\n", t);
      out << buf;
    }
  });
}

// ---- poses -----------------------------------------------------------------------------------

std::vector<SE3> readPosesKitti(const std::string& path) {
  return parsePosesKitti(readFileBytes(path), path);
}

std::vector<SE3> parsePosesKitti(const std::string& text, const std::string& path) {
  Lines lines(text);
  std::vector<SE3> poses;
  poses.reserve(countLines(text));  // one allocation, no doubling
  std::vector<double> values;
  while (lines.next()) {
    const std::size_t n = lines.number() - 1;
    if (isBlank(lines.line())) continue;
    if (!parseNumbers(lines.line(), values)) {
      throw Error(where(path, n + 1) +
                  ": not a list of numbers; a KITTI pose line holds the 12 "
                  "numbers of a row-major 3x4 [R|t]");
    }
    if (values.size() != 12) {
      throw Error(where(path, n + 1) + ": " + std::to_string(values.size()) +
                  " numbers, a KITTI pose line needs exactly 12 (row-major 3x4 [R|t])");
    }
    if (!allFinite(values)) {
      throw Error(where(path, n + 1) + ": NaN or Inf in the pose; fix the line or regenerate the file");
    }
    poses.push_back(se3FromRow12(values));
  }
  return poses;
}

void writePosesKitti(const std::string& path, const std::vector<SE3>& poses) {
  writeFileAtomic(path, [&](std::ostream& out) {
    double row[12];
    for (const SE3& T : poses) {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) row[4 * r + c] = T(r, c);
      writeRow12(out, row);
    }
  });
}

void writePosesTum(const std::string& path, const std::vector<SE3>& poses, const std::vector<double>& times) {
  if (times.size() != poses.size()) {
    throw Error(path + ": " + std::to_string(poses.size()) + " poses but " + std::to_string(times.size()) +
                " timestamps; TUM needs one time per pose");
  }
  writeFileAtomic(path, [&](std::ostream& out) {
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const Quat q = rotationToQuat(orthonormalize(Mat3(poses[i].topLeftCorner<3, 3>())));
      const Vec3 t = poses[i].topRightCorner<3, 1>();
      const double v[8] = {times[i], t.x(), t.y(), t.z(), q[1], q[2], q[3], q[0]};
      for (int k = 0; k < 8; ++k) {
        if (k) out << ' ';
        writeNumber(out, v[k]);
      }
      out << '\n';
    }
  });
}

std::vector<SE3> readPosesTum(const std::string& path, std::vector<double>* times) {
  return parsePosesTum(readFileBytes(path), path, times);
}

std::vector<SE3> parsePosesTum(const std::string& text, const std::string& path, std::vector<double>* times) {
  Lines lines(text);
  std::vector<SE3> poses;
  if (times) times->clear();
  std::vector<double> v;
  while (lines.next()) {
    const std::string& line = lines.line();
    const std::size_t n = lines.number() - 1;
    if (isBlank(line) || line.find_first_not_of(" \t") == line.find('#')) continue;
    if (!parseNumbers(line, v) || v.size() != 8 || !allFinite(v)) {
      throw Error(where(path, n + 1) + ": a TUM line needs 8 finite numbers: timestamp tx ty tz qx qy qz qw");
    }
    const Quat q(v[7], v[4], v[5], v[6]);
    if (!(q.norm() > 1e-12)) throw Error(where(path, n + 1) + ": zero quaternion; qx qy qz qw must be a rotation");
    poses.push_back(makeSE3(q, Vec3(v[1], v[2], v[3])));
    if (times) times->push_back(v[0]);
  }
  return poses;
}

double pathLength(const std::vector<SE3>& poses) {
  double length = 0.0;
  for (std::size_t i = 1; i < poses.size(); ++i) {
    length += (poses[i].topRightCorner<3, 1>() - poses[i - 1].topRightCorner<3, 1>()).norm();
  }
  return length;
}

// ---- KittiSequence ---------------------------------------------------------------------------

std::string kittiVelodyneDir(const std::string& root, const std::string& sequence) {
  return (fs::path(root) / "sequences" / sequence / "velodyne").string();
}

std::string kittiScanPath(const std::string& root, const std::string& sequence, std::size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu.bin", i);
  return (fs::path(kittiVelodyneDir(root, sequence)) / name).string();
}

KittiSequence::KittiSequence(const std::string& root, const std::string& sequence)
    : root_(root), sequence_(sequence), dir_((fs::path(root) / "sequences" / sequence).string()) {
  std::error_code ec;
  const std::string velodyne = kittiVelodyneDir(root, sequence);
  if (!fs::is_directory(velodyne, ec)) {
    throw Error(velodyne + ": no such folder; a KITTI dataset root holds sequences/" + sequence +
                "/velodyne/NNNNNN.bin (check --dataset and --sequence)");
  }
  for (const auto& entry : fs::directory_iterator(velodyne, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".bin") {
      scan_paths_.push_back(entry.path().string());
    }
  }
  std::sort(scan_paths_.begin(), scan_paths_.end());
  if (scan_paths_.empty()) throw Error(velodyne + ": no .bin scans in the folder");

  calib_ = readCalibration((fs::path(dir_) / "calib.txt").string());
  const std::string times_path = (fs::path(dir_) / "times.txt").string();
  if (fs::exists(times_path, ec)) {
    times_ = readTimes(times_path);
    if (times_.size() != scan_paths_.size()) {
      throw Error(times_path + ": " + std::to_string(times_.size()) + " times for " +
                  std::to_string(scan_paths_.size()) + " scans in " + velodyne +
                  "; the files belong to different sequences or one is incomplete");
    }
  }
  const std::string poses_path = (fs::path(root) / "poses" / (sequence + ".txt")).string();
  if (fs::exists(poses_path, ec)) {
    poses_cam_ = readPosesKitti(poses_path);
    if (poses_cam_.size() != scan_paths_.size()) {
      throw Error(poses_path + ": " + std::to_string(poses_cam_.size()) + " poses for " +
                  std::to_string(scan_paths_.size()) + " scans in " + velodyne +
                  "; the pose file belongs to another sequence or one of them is incomplete");
    }
  }
}

Scan KittiSequence::scan(std::size_t i) const {
  return readVelodyneBin(scanPath(i));
}

std::string KittiSequence::scanPath(std::size_t i) const {
  if (i >= scan_paths_.size()) {
    throw Error(dir_ + ": frame " + std::to_string(i) + " out of range (the sequence has " +
                std::to_string(scan_paths_.size()) + " scans)");
  }
  return scan_paths_[i];
}

const SE3& KittiSequence::poseCamera(std::size_t i) const {
  if (!hasGroundTruth()) {
    throw Error(root_ + "/poses/" + sequence_ + ".txt: no ground truth for sequence " + sequence_ +
                " (KITTI has poses for 00-10 only)");
  }
  if (i >= poses_cam_.size()) throw Error(dir_ + ": frame " + std::to_string(i) + " out of range");
  return poses_cam_[i];
}

SE3 KittiSequence::poseLidar(std::size_t i) const {
  return cameraToLidar(poseCamera(i), calib_.Tr);
}

SE3 KittiSequence::relativeLidar(std::size_t i) const {
  if (i == 0) return SE3::Identity();
  return relative(poseLidar(i - 1), poseLidar(i));
}

}  // namespace pcl_pwclo
