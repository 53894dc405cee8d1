#include "pcl_pwclo/metrics/input.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/file_io.h"
#include "pcl_pwclo/util/logging.h"

namespace pcl_pwclo {
namespace fs = std::filesystem;

namespace {

std::string formatValue(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

bool allDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::vector<std::string> splitCommas(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    items.push_back(item);
  }
  if (!text.empty() && text.back() == ',') items.push_back("");
  return items;
}

std::string twoDigits(long n) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%02ld", n);
  return buf;
}

}  // namespace

std::vector<SE3> checkRotations(std::vector<SE3> poses, const std::string& path, const OrthonormalityPolicy& policy) {
  std::size_t fixed = 0, worst_row = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const double err = orthonormalityError(Mat3(poses[i].topLeftCorner<3, 3>()));
    if (err > policy.reject_above) {
      throw Error(path + ": pose " + std::to_string(i + 1) + " (frame " + std::to_string(i) +
                  ") is not a rotation: its rotation block is off by " + formatValue(err) +
                  " (|R^T R - I| or |det R - 1|; at most " + formatValue(policy.reject_above) +
                  " is accepted); check that each line is the row-major 3x4 [R|t] of a KITTI pose");
    }
    if (err > policy.use_as_is) {
      if (policy.orthonormalise) poses[i] = orthonormalize(poses[i]);
      ++fixed;
      if (err > worst) {
        worst = err;
        worst_row = i;
      }
    }
  }
  if (fixed > 0) {
    warn(path + ": " + std::to_string(fixed) + " of " + std::to_string(poses.size()) +
         " rotations were not orthonormal (worst " + formatValue(worst) + " at frame " + std::to_string(worst_row) +
         "; more than " + formatValue(policy.use_as_is) +
         (policy.orthonormalise ? "): replaced by the nearest rotation. Orthonormalise poses before writing them"
                                : "): used as given, as the devkit does (devkit precision). Orthonormalise poses "
                                  "before writing them"));
  }
  return poses;
}

std::vector<SE3> readPosesForEvaluation(const std::string& path, const OrthonormalityPolicy& policy) {
  std::vector<SE3> poses = readPosesKitti(path);
  if (poses.empty()) {
    throw Error(path + ": no poses in the file; a KITTI pose file has one line of 12 numbers per frame");
  }
  return checkRotations(std::move(poses), path, policy);
}

void requireSameFrameCount(const std::vector<SE3>& gt, const std::string& gt_path, const std::vector<SE3>& result,
                           const std::string& result_path) {
  if (gt.size() == result.size()) return;
  throw Error(result_path + ": " + std::to_string(result.size()) + " poses, but the ground truth " + gt_path + " has " +
              std::to_string(gt.size()) +
              "; the KITTI metric needs exactly one result pose per ground-truth frame (row i = "
              "frame i): rerun the odometry over the whole sequence or check the sequence number (results of "
              "pwclo_odometry --stride N: pwclo_eval --gt-stride N)");
}

std::string groundTruthPoseDir(const std::string& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    throw Error(root +
                ": no such folder; --gt-dir is a KITTI dataset root (holding poses/NN.txt) "
                "or a folder holding NN.txt directly");
  }
  const fs::path poses = fs::path(root) / "poses";
  if (fs::is_directory(poses, ec) && !sequencesInFolder(poses.string()).empty()) return poses.string();
  if (!sequencesInFolder(root).empty()) return root;
  throw Error(root +
              ": neither poses/NN.txt nor NN.txt found; --gt-dir is a KITTI dataset root "
              "(holding poses/00.txt ...) or a folder holding 00.txt ... directly");
}

std::vector<std::string> sequencesInFolder(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".txt") continue;
    const std::string stem = entry.path().stem().string();
    if (allDigits(stem)) names.push_back(stem);
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> parseSequenceList(const std::string& text) {
  std::vector<std::string> out;
  for (const std::string& item : splitCommas(text)) {
    if (item.empty()) throw Error("--sequences '" + text + "': empty item; write e.g. 07,08,09,10 or 00-10");
    const auto dash = item.find('-');
    if (dash != std::string::npos && allDigits(item.substr(0, dash)) && allDigits(item.substr(dash + 1))) {
      const long a = std::stol(item.substr(0, dash)), b = std::stol(item.substr(dash + 1));
      if (b < a) throw Error("--sequences: range '" + item + "' runs backwards; write e.g. 00-10");
      for (long s = a; s <= b; ++s) out.push_back(twoDigits(s));
    } else if (allDigits(item) && item.size() <= 2) {
      out.push_back(twoDigits(std::stol(item)));
    } else {
      out.push_back(item);
    }
  }
  return out;
}

std::vector<double> parseLengthList(const std::string& text) {
  std::vector<double> lengths;
  for (const std::string& item : splitCommas(text)) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v) || v <= 0.0) {
      throw Error("--lengths '" + text + "': '" + item +
                  "' is not a positive length in metres; write e.g. 100,200,300,400,500,600,700,800");
    }
    lengths.push_back(v);
  }
  if (lengths.empty()) throw Error("--lengths: no length given; write e.g. 100,200,300,400,500,600,700,800");
  return lengths;
}

}  // namespace pcl_pwclo
