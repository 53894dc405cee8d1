// Helpers shared by the test suites: temporary folders, the data folder, capturing warnings.
#pragma once

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/logging.h"

namespace pcl_pwclo::test_util {

/// The repository's data/ folder (real KITTI ground truth and the like).
inline std::string dataDir() {
  return PWCLO_DATA_DIR;
}

/// A fresh folder under the test binary dir, removed when the object dies.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "_" + info->name() : "tmp";
    path_ = std::filesystem::path(PWCLO_TEST_BINARY_DIR) / "tmp" /
            (name + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string path() const { return path_.string(); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline void writeText(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

/// Collects warnings while alive.
class WarningCapture {
 public:
  WarningCapture() {
    previous_ = pcl_pwclo::setWarningSink([this](const std::string& m) { messages.push_back(m); });
  }
  ~WarningCapture() { pcl_pwclo::setWarningSink(previous_); }
  std::vector<std::string> messages;

 private:
  pcl_pwclo::WarningSink previous_;
};

/// Peak resident memory since the last resetPeakMemory(), in MiB (/proc/self/status VmHWM).
inline double peakMemoryMiB() {
  std::ifstream in("/proc/self/status");
  std::string key;
  double kb = -1;
  while (in >> key) {
    if (key == "VmHWM:") {
      in >> kb;
      break;
    }
  }
  return kb / 1024.0;
}
/// Linux: writing "5" to clear_refs resets VmHWM to the current RSS.
inline void resetPeakMemory() {
  std::ofstream("/proc/self/clear_refs") << "5";
}

}  // namespace pcl_pwclo::test_util

/// Expects `statement` to throw pcl_pwclo::Error whose message contains `substring`.
#define EXPECT_PWCLO_ERROR(statement, substring)                                                      \
  do {                                                                                                \
    try {                                                                                             \
      statement;                                                                                      \
      ADD_FAILURE() << "expected pcl_pwclo::Error containing '" << (substring) << "'";                \
    } catch (const pcl_pwclo::Error& e) {                                                             \
      EXPECT_NE(std::string(e.what()).find(substring), std::string::npos) << "message: " << e.what(); \
    }                                                                                                 \
  } while (0)
