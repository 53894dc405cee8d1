// Paths and outputs that fail (issue 9): paths with spaces and unicode (read and write), an output
// folder that cannot be written, a full output (a file-size limit, RLIMIT_FSIZE, as a full disk
// behaves: write() fails with EFBIG), and an output path that is a folder. Every failure is a
// pcl_pwclo::Error naming the path; no half-written result and no temporary stays, and a file that
// was there before is left as it was (writeFileAtomic: temporary file, then rename).
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/util/file_io.h"
#include "test_util.h"

namespace fs = std::filesystem;
using pcl_pwclo::SE3;

namespace {
std::vector<SE3> somePoses(std::size_t n) {
  std::vector<SE3> poses(n, SE3::Identity());
  for (std::size_t i = 0; i < n; ++i) poses[i](0, 3) = 0.5 * double(i);
  return poses;
}
std::string readAll(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}
/// The names in a folder (to prove that no temporary stayed).
std::vector<std::string> namesIn(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}
}  // namespace

// Spaces, UTF-8 (accents, CJK, an emoji) and a leading dash in folder and file names: every
// writer and reader round-trips (the library passes paths to the OS as bytes).
TEST(OutputFailures, PathsWithSpacesAndUnicodeRoundTrip) {
  pcl_pwclo::test_util::TempDir dir;
  const std::string folder = dir.file("my runs/s\xC3\xA9quence 00 \xE8\xB7\xAF\xE5\xBE\x84 \xF0\x9F\x9A\x97");
  const auto poses = somePoses(5);
  pcl_pwclo::writePosesKitti(folder + "/-poses 00.txt", poses);
  const auto back = pcl_pwclo::readPosesKitti(folder + "/-poses 00.txt");
  ASSERT_EQ(back.size(), 5u);
  EXPECT_EQ(back[4](0, 3), 2.0);
  pcl_pwclo::writeTimes(folder + "/t\xC3\xAFmes.txt", {0.0, 0.1});
  EXPECT_EQ(pcl_pwclo::readTimes(folder + "/t\xC3\xAFmes.txt").size(), 2u);
  pcl_pwclo::writeCalibration(folder + "/calib \xE2\x80\x94 copy.txt", pcl_pwclo::kittiSequence00Calibration());
  EXPECT_NEAR(pcl_pwclo::readCalibration(folder + "/calib \xE2\x80\x94 copy.txt").Tr(2, 0), 9.999738645903e-01, 1e-12);
  pcl_pwclo::Scan scan(3, 4);
  scan << 1, 2, 3, 0.5f, 4, 5, 6, 0.25f, 7, 8, 9, 0;
  pcl_pwclo::writeVelodyneBin(folder + "/000000 \xC3\xA4.bin", scan);
  EXPECT_EQ(pcl_pwclo::readVelodyneBin(folder + "/000000 \xC3\xA4.bin"), scan);
  // A missing file under such a path: the error names it byte for byte.
  EXPECT_PWCLO_ERROR(pcl_pwclo::readPosesKitti(folder + "/n\xC3\xB6ne.txt"), "n\xC3\xB6ne.txt: file not found");
}

// A folder nobody may write to. chmod does not stop root, so the test also writes below a
// regular file (ENOTDIR) and into /proc (read-only for everyone): clear errors, nothing left.
TEST(OutputFailures, UnwritableOutputFolder) {
  pcl_pwclo::test_util::TempDir dir;
  pcl_pwclo::test_util::writeText(dir.file("a file"), "x");
  EXPECT_PWCLO_ERROR(pcl_pwclo::writePosesKitti(dir.file("a file/poses.txt"), somePoses(3)),
                     "cannot create the folder");
  EXPECT_PWCLO_ERROR(pcl_pwclo::writePosesKitti("/proc/pwclo-test/poses.txt", somePoses(3)),
                     "/proc/pwclo-test/poses.txt");
  EXPECT_PWCLO_ERROR(pcl_pwclo::writePosesKitti("/proc/self/poses.txt", somePoses(3)),
                     "/proc/self/poses.txt: cannot write");
  EXPECT_EQ(namesIn(dir.path()), std::vector<std::string>{"a file"});
  if (::geteuid() != 0) {
    const std::string ro = dir.file("read-only");
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_PWCLO_ERROR(pcl_pwclo::writePosesKitti(ro + "/poses.txt", somePoses(3)), "choose a writable output folder");
    fs::permissions(ro, fs::perms::owner_all);
    EXPECT_TRUE(namesIn(ro).empty());
  }
}

// A full output: with RLIMIT_FSIZE at 4 KiB (SIGXFSZ ignored) a 1000-pose file (~400 KB) cannot
// be written. The error says so; the earlier file of that name keeps its bytes; no temporary.
TEST(OutputFailures, FullOutputLeavesNoHalfWrittenFile) {
  pcl_pwclo::test_util::TempDir dir;
  const std::string path = dir.file("poses.txt");
  pcl_pwclo::writePosesKitti(path, somePoses(2));
  const std::string before = readAll(path);
  ASSERT_GT(before.size(), 100u);

  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    pcl_pwclo::writePosesKitti(path, somePoses(1000));
  } catch (const pcl_pwclo::Error& e) {
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);

  EXPECT_NE(message.find(path + ": write failed (File too large"), std::string::npos) << message;
  EXPECT_NE(message.find("an existing file was left as it was"), std::string::npos) << message;
  EXPECT_EQ(readAll(path), before);
  EXPECT_EQ(namesIn(dir.path()), std::vector<std::string>{"poses.txt"});
  // And with the limit gone the same write works.
  pcl_pwclo::writePosesKitti(path, somePoses(1000));
  EXPECT_EQ(pcl_pwclo::readPosesKitti(path).size(), 1000u);
}

// A writer that throws half-way (a caller's callback, or a formatting error): the target keeps
// its old bytes and the temporary is removed. An output path that is a folder: an error.
TEST(OutputFailures, FailingWriterAndFolderTarget) {
  pcl_pwclo::test_util::TempDir dir;
  const std::string path = dir.file("out.txt");
  pcl_pwclo::test_util::writeText(path, "old");
  EXPECT_THROW(pcl_pwclo::writeFileAtomic(path,
                                          [](std::ostream& o) {
                                            o << std::string(100000, 'x');
                                            throw std::runtime_error("stop");
                                          }),
               std::runtime_error);
  EXPECT_EQ(readAll(path), "old");
  EXPECT_EQ(namesIn(dir.path()), std::vector<std::string>{"out.txt"});
  fs::create_directories(dir.file("folder"));
  EXPECT_PWCLO_ERROR(pcl_pwclo::writePosesKitti(dir.file("folder"), somePoses(2)),
                     "cannot move the finished file into place");
  EXPECT_EQ(namesIn(dir.path()), (std::vector<std::string>{"folder", "out.txt"}));
  EXPECT_TRUE(namesIn(dir.file("folder")).empty());
}
