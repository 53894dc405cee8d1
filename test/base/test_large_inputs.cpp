// Large text inputs (issue 9): a KITTI pose file of millions of lines is parsed in one pass with
// memory = the file's bytes + the poses (128 B each), no per-line copies; an endless device gets
// an error after kMaxStreamBytes instead of all the memory. PWCLO_POSE_LINES sets the line count
// (default 1,000,000 to keep the suite fast; docs/robustness.md has the 10,000,000-line figures:
//   PWCLO_POSE_LINES=10000000 build/test/test_large_inputs).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/util/file_io.h"
#include "test_util.h"

namespace {

std::size_t poseLines() {
  const char* v = std::getenv("PWCLO_POSE_LINES");
  return v ? static_cast<std::size_t>(std::strtoull(v, nullptr, 10)) : 1'000'000;
}
}  // namespace

TEST(LargeInputs, PoseFileOfMillionsOfLines) {
  const std::size_t n = poseLines();
  pcl_pwclo::test_util::TempDir dir;
  const std::string path = dir.file("poses.txt");
  const std::string line = "1 0 0 0.5 0 1 0 -2.25 0 0 1 3.125\n";  // 34 bytes
  {
    std::ofstream out(path, std::ios::binary);
    std::string block;
    for (int k = 0; k < 10000; ++k) block += line;
    for (std::size_t i = 0; i < n / 10000; ++i) out << block;
    for (std::size_t i = 0; i < n % 10000; ++i) out << line;
  }
  const double file_mib = double(n * line.size()) / (1 << 20);
  pcl_pwclo::test_util::resetPeakMemory();
  const double base = pcl_pwclo::test_util::peakMemoryMiB();
  const auto t0 = std::chrono::steady_clock::now();
  const auto poses = pcl_pwclo::readPosesKitti(path);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double used = pcl_pwclo::test_util::peakMemoryMiB() - base;
  ASSERT_EQ(poses.size(), n);
  EXPECT_EQ(poses.back()(1, 3), -2.25);
  EXPECT_EQ(poses.back()(2, 3), 3.125);
  const double poses_mib = double(n * sizeof(pcl_pwclo::SE3)) / (1 << 20);
  RecordProperty("seconds", std::to_string(seconds));
  RecordProperty("peak_MiB", std::to_string(used));
  std::printf("%zu lines (%.0f MiB): %.2f s, peak +%.0f MiB (file %.0f + poses %.0f)\n", n, file_mib, seconds, used,
              file_mib, poses_mib);
  // The bound: the file's bytes + the poses + 25 % (allocator, sanitizer shadow) + 32 MiB.
  EXPECT_LT(used, 1.25 * (file_mib + poses_mib) + 32);
}

// An endless source (a character device) stops at kMaxStreamBytes with an error that says why.
TEST(LargeInputs, EndlessDeviceIsAnErrorNotAllTheMemory) {
  EXPECT_PWCLO_ERROR(pcl_pwclo::readPosesKitti("/dev/zero"), "/dev/zero: not a regular file and longer than 256 MiB");
  // An empty device is an empty file.
  EXPECT_TRUE(pcl_pwclo::readPosesKitti("/dev/null").empty());
}
