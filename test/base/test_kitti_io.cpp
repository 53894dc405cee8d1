// KITTI layout I/O: write-then-read equality for every format, and every bad input's error.
#include <gtest/gtest.h>

#include <filesystem>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/dataset/scan_folder.h"
#include "pcl_pwclo/util/file_io.h"
#include "pcl_pwclo/util/random.h"
#include "test_util.h"

using namespace pcl_pwclo;
using pcl_pwclo::test_util::TempDir;
using pcl_pwclo::test_util::writeText;

namespace {
std::vector<SE3> randomTrajectory(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<SE3> poses{SE3::Identity()};
  for (std::size_t i = 1; i < n; ++i) {
    const Quat dq = quatNormalize(Quat(1.0, 0.01 * rng.normal(), 0.01 * rng.normal(), 0.01 * rng.normal()));
    poses.push_back(poses.back() * makeSE3(dq, Vec3(rng.normal(), 0.1 * rng.normal(), 1.0 + rng.uniform())));
  }
  return poses;
}

Scan randomScan(Eigen::Index n, std::uint64_t seed) {
  Rng rng(seed);
  Scan s(n, 4);
  for (Eigen::Index i = 0; i < n; ++i)
    s.row(i) << float(rng.uniform(-80, 80)), float(rng.uniform(-80, 80)), float(rng.uniform(-3, 3)),
        float(rng.uniform());
  return s;
}

// A minimal KITTI-layout dataset: n scans, calib, times and (optionally) m poses.
void writeDataset(const std::string& root, std::size_t n, std::size_t m) {
  for (std::size_t i = 0; i < n; ++i) writeVelodyneBin(kittiScanPath(root, "03", i), randomScan(100, i));
  writeCalibration(root + "/sequences/03/calib.txt", kittiSequence00Calibration());
  std::vector<double> times;
  for (std::size_t i = 0; i < n; ++i) times.push_back(0.1 * double(i));
  writeTimes(root + "/sequences/03/times.txt", times);
  if (m) writePosesKitti(root + "/poses/03.txt", randomTrajectory(m, 5));
}
}  // namespace

TEST(VelodyneBin, WriteThenReadIsIdentical) {
  TempDir dir;
  const Scan s = randomScan(1234, 1);
  writeVelodyneBin(dir.file("a.bin"), s);
  EXPECT_EQ(std::filesystem::file_size(dir.file("a.bin")), 1234u * 16u);
  const Scan r = readVelodyneBin(dir.file("a.bin"));
  ASSERT_EQ(r.rows(), 1234);
  EXPECT_TRUE((r.array() == s.array()).all());
}

TEST(VelodyneBin, ReadsFloat32LittleEndianRecords) {
  TempDir dir;
  const float values[8] = {1.5f, -2.0f, 0.25f, 0.5f, 10.0f, 20.0f, 30.0f, 1.0f};
  writeText(dir.file("two.bin"), std::string(reinterpret_cast<const char*>(values), sizeof values));
  const Scan r = readVelodyneBin(dir.file("two.bin"));
  ASSERT_EQ(r.rows(), 2);
  EXPECT_EQ(r(0, 0), 1.5f);
  EXPECT_EQ(r(0, 1), -2.0f);
  EXPECT_EQ(r(1, 2), 30.0f);
  EXPECT_EQ(r(1, 3), 1.0f);
}

TEST(VelodyneBin, BadInput) {
  TempDir dir;
  writeText(dir.file("bad.bin"), std::string(17, '\0'));
  EXPECT_PWCLO_ERROR(readVelodyneBin(dir.file("bad.bin")), "not a multiple of 16");
  EXPECT_PWCLO_ERROR(readVelodyneBin(dir.file("bad.bin")), "bad.bin");
  EXPECT_PWCLO_ERROR(readVelodyneBin(dir.file("missing.bin")), "file not found");
  writeText(dir.file("empty.bin"), "");
  EXPECT_EQ(readVelodyneBin(dir.file("empty.bin")).rows(), 0);
}

TEST(Calib, WriteThenReadAndSequence00Values) {
  TempDir dir;
  const Calibration c = kittiSequence00Calibration();
  writeCalibration(dir.file("calib.txt"), c);
  const Calibration r = readCalibration(dir.file("calib.txt"));
  EXPECT_EQ(r.Tr, c.Tr);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r.P[i], c.P[i]);
  EXPECT_DOUBLE_EQ(r.Tr(0, 1), -9.999672484946e-01);
  EXPECT_DOUBLE_EQ(r.P[2](2, 3), 3.779761000000e-03);
  // The KITTI file's exact text parses too.
  writeText(dir.file("k.txt"),
            "P0: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 0.000000000000e+00 0.000000000000e+00 "
            "7.188560000000e+02 1.852157000000e+02 0.000000000000e+00 0.000000000000e+00 0.000000000000e+00 "
            "1.000000000000e+00 0.000000000000e+00\n"
            "Tr: 4.276802385584e-04 -9.999672484946e-01 -8.084491683471e-03 -1.198459927713e-02 "
            "-7.210626507497e-03 8.081198471645e-03 -9.999413164504e-01 -5.403984729748e-02 "
            "9.999738645903e-01 4.859485810390e-04 -7.206933692422e-03 -2.921968648686e-01\n");
  EXPECT_EQ(readCalibration(dir.file("k.txt")).Tr, c.Tr);
}

TEST(Calib, BadInput) {
  TempDir dir;
  writeText(dir.file("notr.txt"), "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_PWCLO_ERROR(readCalibration(dir.file("notr.txt")), "no 'Tr:' line");
  writeText(dir.file("short.txt"), "Tr: 1 0 0 0 0 1 0 0 0 0 1\n");
  EXPECT_PWCLO_ERROR(readCalibration(dir.file("short.txt")), "short.txt:1");
  writeText(dir.file("nokey.txt"), "1 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_PWCLO_ERROR(readCalibration(dir.file("nokey.txt")), "expected 'KEY: 12 numbers'");
  EXPECT_PWCLO_ERROR(readCalibration(dir.file("none.txt")), "file not found");
}

TEST(Times, WriteThenRead) {
  TempDir dir;
  const std::vector<double> t{0.0, 0.103, 0.2071, 1234.5};
  writeTimes(dir.file("times.txt"), t);
  const auto r = readTimes(dir.file("times.txt"));
  ASSERT_EQ(r.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_DOUBLE_EQ(r[i], t[i]);
  writeText(dir.file("bad.txt"), "0.0\nabc\n");
  EXPECT_PWCLO_ERROR(readTimes(dir.file("bad.txt")), "bad.txt:2");
}

TEST(Poses, KittiWriteThenReadIsBitExact) {
  TempDir dir;
  const auto poses = randomTrajectory(200, 9);
  writePosesKitti(dir.file("00.txt"), poses);
  const auto r = readPosesKitti(dir.file("00.txt"));
  ASSERT_EQ(r.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) EXPECT_EQ(r[i], poses[i]) << "pose " << i;
}

TEST(Poses, TumWriteThenRead) {
  TempDir dir;
  const auto poses = randomTrajectory(50, 2);
  std::vector<double> times;
  for (std::size_t i = 0; i < poses.size(); ++i) times.push_back(0.1 * double(i));
  writePosesTum(dir.file("t.tum"), poses, times);
  std::vector<double> rt;
  const auto r = readPosesTum(dir.file("t.tum"), &rt);
  ASSERT_EQ(r.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_NEAR((r[i] - poses[i]).cwiseAbs().maxCoeff(), 0.0, 1e-9) << "pose " << i;
    EXPECT_DOUBLE_EQ(rt[i], times[i]);
  }
  // Field order: timestamp tx ty tz qx qy qz qw.
  writePosesTum(dir.file("one.tum"),
                {makeSE3(quatFromAxisAngle(Vec3::UnitZ(), 3.14159265358979323846 / 2), Vec3(1, 2, 3))}, {5.0});
  std::vector<double> v;
  ASSERT_TRUE(parseNumbers(pcl_pwclo::readFileBytes(dir.file("one.tum")), v));
  ASSERT_EQ(v.size(), 8u);
  EXPECT_EQ(v[0], 5.0);
  EXPECT_EQ(v[1], 1.0);
  EXPECT_NEAR(v[6], std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(v[7], std::sqrt(0.5), 1e-15);
  EXPECT_PWCLO_ERROR(writePosesTum(dir.file("x.tum"), poses, {1.0}), "timestamps");
}

TEST(Poses, BadInput) {
  TempDir dir;
  writeText(dir.file("eleven.txt"), "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n");
  EXPECT_PWCLO_ERROR(readPosesKitti(dir.file("eleven.txt")), "eleven.txt:2: 11 numbers");
  writeText(dir.file("word.txt"), "1 0 0 0 0 1 0 0 0 0 1 zero\n");
  EXPECT_PWCLO_ERROR(readPosesKitti(dir.file("word.txt")), "word.txt:1: not a list of numbers");
  writeText(dir.file("nan.txt"), "1 0 0 0 0 1 0 nan 0 0 1 0\n");
  EXPECT_PWCLO_ERROR(readPosesKitti(dir.file("nan.txt")), "NaN or Inf");
  EXPECT_PWCLO_ERROR(readPosesKitti(dir.file("missing.txt")), "file not found");
}

TEST(Poses, WriteIsAtomicIntoAMissingFolderAndFailsCleanly) {
  TempDir dir;
  writePosesKitti(dir.file("a/b/c.txt"), {SE3::Identity()});
  EXPECT_EQ(readPosesKitti(dir.file("a/b/c.txt")).size(), 1u);
  // A file where a folder must be: a clear error, nothing written.
  writeText(dir.file("blocker"), "x");
  EXPECT_PWCLO_ERROR(writePosesKitti(dir.file("blocker/p.txt"), {SE3::Identity()}), "cannot create the folder");
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(Sequence, ReadsEveryFileAndRelativePosesInLidarFrame) {
  TempDir dir;
  writeDataset(dir.path(), 6, 6);
  KittiSequence seq(dir.path(), "03");
  ASSERT_EQ(seq.size(), 6u);
  ASSERT_TRUE(seq.hasGroundTruth());
  EXPECT_EQ(seq.scan(4).rows(), 100);
  EXPECT_EQ(seq.scan(4), randomScan(100, 4));
  EXPECT_EQ(seq.times().size(), 6u);
  const auto gt = randomTrajectory(6, 5);
  const SE3 Tr = kittiSequence00Calibration().Tr;
  EXPECT_EQ(seq.relativeLidar(0), SE3::Identity());
  for (std::size_t i = 1; i < 6; ++i) {
    // T maps scan i into scan i-1: P_lidar(i-1) * T = P_lidar(i).
    const SE3 T = seq.relativeLidar(i);
    EXPECT_NEAR((seq.poseLidar(i - 1) * T - seq.poseLidar(i)).norm(), 0.0, 1e-9);
    EXPECT_NEAR((lidarToCamera(seq.poseLidar(i), Tr) - gt[i]).norm(), 0.0, 1e-9);
  }
  EXPECT_PWCLO_ERROR(seq.scan(6), "out of range");
}

TEST(Sequence, BadInput) {
  TempDir dir;
  writeDataset(dir.path(), 5, 4);
  EXPECT_PWCLO_ERROR(KittiSequence(dir.path(), "03"), "4 poses for 5 scans");
  EXPECT_PWCLO_ERROR(KittiSequence(dir.path(), "07"), "no such folder");
  TempDir nogt;
  writeDataset(nogt.path(), 3, 0);
  KittiSequence seq(nogt.path(), "03");
  EXPECT_FALSE(seq.hasGroundTruth());
  EXPECT_PWCLO_ERROR(seq.poseCamera(0), "no ground truth");
  std::filesystem::remove(nogt.path() + "/sequences/03/calib.txt");
  EXPECT_PWCLO_ERROR(KittiSequence(nogt.path(), "03"), "calib.txt: file not found");
}

TEST(ScanFolderTest, SortedBinFiles) {
  TempDir dir;
  writeVelodyneBin(dir.file("b.bin"), randomScan(3, 1));
  writeVelodyneBin(dir.file("a.bin"), randomScan(2, 2));
  writeText(dir.file("notes.txt"), "x");
  ScanFolder folder(dir.path());
  ASSERT_EQ(folder.size(), 2u);
  EXPECT_EQ(folder.scan(0).rows(), 2);
  EXPECT_EQ(folder.scan(1).rows(), 3);
  TempDir empty;
  EXPECT_PWCLO_ERROR(ScanFolder(empty.path()), "no scans");
}
