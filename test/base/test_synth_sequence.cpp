// pwclo_synth's output: the KITTI layout read back, ground truth through Tr, determinism over
// seeds and thread counts, and bad input (clear errors, nothing half-written).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/synth/sequence_writer.h"
#include "pcl_pwclo/util/file_io.h"
#include "synth/world.h"
#include "test_util.h"

namespace fs = std::filesystem;
namespace synth = pcl_pwclo::synth;
using pcl_pwclo::SE3;

namespace {

synth::SequenceOptions small(const std::string& root, std::size_t frames = 4, std::uint64_t seed = 1) {
  synth::SequenceOptions o;
  o.root = root;
  o.sequence = "00";
  o.progress = false;
  o.world.frames = frames;
  o.world.seed = seed;
  return o;
}

/// Runs pwclo_synth with arguments; returns the exit code, stderr in `err`.
int runTool(const std::string& args, std::string* err = nullptr) {
  const std::string err_file = (fs::temp_directory_path() / ("pwclo_synth_err_" + std::to_string(::getpid()))).string();
  const std::string cmd = std::string(PWCLO_TOOLS_DIR) + "/pwclo_synth " + args + " --quiet > /dev/null 2> " + err_file;
  const int rc = std::system(cmd.c_str());
  if (err) *err = pcl_pwclo::readFileBytes(err_file);
  fs::remove(err_file);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/// Every file under a folder, relative path -> bytes.
std::map<std::string, std::string> readTree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = pcl_pwclo::readFileBytes(e.path().string());
  }
  return files;
}

/// True when nothing of sequence 00 exists under root (no folder, no staging folder, no poses).
bool nothingWritten(const fs::path& root) {
  if (fs::exists(root / "sequences" / "00") || fs::exists(root / "poses" / "00.txt")) return false;
  if (fs::exists(root / "sequences")) {
    for (const auto& e : fs::directory_iterator(root / "sequences")) {
      if (e.path().filename().string().find("partial") != std::string::npos) return false;
    }
  }
  return true;
}

}  // namespace

TEST(SynthSequence, WritesTheKittiLayoutThatTheReaderReadsBack) {
  pcl_pwclo::test_util::TempDir tmp;
  const auto summary = synth::writeSyntheticSequence(small(tmp.path(), 5));
  EXPECT_EQ(summary.frames, 5u);
  const fs::path seq = fs::path(tmp.path()) / "sequences" / "00";
  for (const char* f : {"calib.txt", "times.txt", "synth.txt"}) EXPECT_TRUE(fs::exists(seq / f)) << f;
  EXPECT_TRUE(fs::exists(fs::path(tmp.path()) / "poses" / "00.txt"));

  const pcl_pwclo::KittiSequence kitti(tmp.path(), "00");
  ASSERT_EQ(kitti.size(), 5u);
  ASSERT_TRUE(kitti.hasGroundTruth());
  ASSERT_EQ(kitti.times().size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_NEAR(kitti.times()[i], 0.1 * static_cast<double>(i), 1e-9);
    const pcl_pwclo::Scan scan = kitti.scan(i);
    EXPECT_GT(scan.rows(), 90000);
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.label", i);
    EXPECT_EQ(fs::file_size(seq / "labels" / name), static_cast<std::uintmax_t>(scan.rows()) * 4u);
  }
  // calib.txt carries KITTI sequence 00's matrices.
  const pcl_pwclo::Calibration expected = pcl_pwclo::kittiSequence00Calibration();
  EXPECT_TRUE(kitti.calibration().Tr.isApprox(expected.Tr, 1e-12));
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(kitti.calibration().P[k].isApprox(expected.P[k], 1e-12));
  // The first pose is the identity.
  EXPECT_TRUE(kitti.poseCamera(0).isApprox(SE3::Identity(), 1e-15));
}

TEST(SynthSequence, CameraPosesAreTheLidarTrajectoryThroughTr) {
  pcl_pwclo::test_util::TempDir tmp;
  synth::SequenceOptions o = small(tmp.path(), 6, 9);
  synth::writeSyntheticSequence(o);
  const synth::World world(o.world);
  const std::vector<SE3> lidar = world.lidarPoses();
  const pcl_pwclo::KittiSequence kitti(tmp.path(), "00");
  const SE3 Tr = pcl_pwclo::kittiSequence00Calibration().Tr;
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_TRUE(kitti.poseLidar(i).isApprox(lidar[i], 1e-9)) << i;
    EXPECT_TRUE(kitti.poseCamera(i).isApprox(Tr * lidar[i] * Tr.inverse(), 1e-9)) << i;
    // ... and the LiDAR poses are the sensor's world poses relative to frame 0.
    const SE3 rel = world.ego().frame(0).inverse() * world.ego().frame(i);
    EXPECT_TRUE(lidar[i].isApprox(rel, 1e-9)) << i;
  }
  // The car drives forward (LiDAR x), so the camera moves along its z.
  EXPECT_GT(kitti.poseCamera(5)(2, 3), 1.0);
}

TEST(SynthSequence, SameSeedGivesIdenticalBytesOnAnyThreadCountAnotherSeedDiffers) {
  pcl_pwclo::test_util::TempDir a, b, c;
  synth::SequenceOptions o = small(a.path(), 4, 21);
  o.threads = 1;
  synth::writeSyntheticSequence(o);
  o.root = b.path();
  o.threads = 3;
  synth::writeSyntheticSequence(o);
  const auto ta = readTree(a.path()), tb = readTree(b.path());
  ASSERT_EQ(ta.size(), 4u * 2u + 4u);  // bins, labels, calib, times, synth, poses
  EXPECT_TRUE(ta == tb);
  o.root = c.path();
  o.world.seed = 22;
  synth::writeSyntheticSequence(o);
  const auto tc = readTree(c.path());
  for (const char* f : {"sequences/00/velodyne/000000.bin", "sequences/00/velodyne/000003.bin", "poses/00.txt"}) {
    EXPECT_NE(ta.at(f), tc.at(f)) << f;
  }
  EXPECT_EQ(ta.at("sequences/00/calib.txt"), tc.at("sequences/00/calib.txt"));
}

TEST(SynthSequence, RefusesAnExistingSequenceUnlessOverwrite) {
  pcl_pwclo::test_util::TempDir tmp;
  synth::SequenceOptions o = small(tmp.path(), 2);
  synth::writeSyntheticSequence(o);
  const auto before = readTree(tmp.path());
  o.world.seed = 2;
  EXPECT_PWCLO_ERROR(synth::writeSyntheticSequence(o), "--overwrite");
  EXPECT_TRUE(readTree(tmp.path()) == before);
  o.overwrite = true;
  synth::writeSyntheticSequence(o);
  const auto after = readTree(tmp.path());
  EXPECT_EQ(after.size(), before.size());
  EXPECT_NE(after.at("sequences/00/velodyne/000000.bin"), before.at("sequences/00/velodyne/000000.bin"));
}

TEST(SynthSequence, BadInputGivesClearErrorsAndWritesNothing) {
  pcl_pwclo::test_util::TempDir tmp;
  synth::SequenceOptions o = small(tmp.path());
  o.world.frames = 0;
  EXPECT_PWCLO_ERROR(synth::writeSyntheticSequence(o), "at least 1");
  EXPECT_TRUE(nothingWritten(tmp.path()));

  o = small(tmp.path());
  o.world.preset = "moon";
  EXPECT_PWCLO_ERROR(synth::writeSyntheticSequence(o), "urban, country, highway");
  EXPECT_TRUE(nothingWritten(tmp.path()));

  const std::string bad = tmp.file("bad_poses.txt");
  pcl_pwclo::test_util::writeText(bad, "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n");
  o = small(tmp.path());
  o.world.trajectory_file = bad;
  EXPECT_PWCLO_ERROR(synth::writeSyntheticSequence(o), "bad_poses.txt:2");
  EXPECT_TRUE(nothingWritten(tmp.path()));

  o = small(tmp.path());
  o.world.trajectory_file = pcl_pwclo::test_util::dataDir() + "/kitti_gt_poses/04.txt";
  o.world.frames = 1000;  // 04 holds 271 poses
  EXPECT_PWCLO_ERROR(synth::writeSyntheticSequence(o), "at most 271");
  EXPECT_TRUE(nothingWritten(tmp.path()));

  // An output root that cannot be a folder (it lies under a regular file).
  pcl_pwclo::test_util::writeText(tmp.file("plain_file"), "x");
  o = small(tmp.file("plain_file") + "/root");
  EXPECT_PWCLO_ERROR(synth::writeSyntheticSequence(o), "choose a writable folder");
  EXPECT_TRUE(fs::is_regular_file(tmp.file("plain_file")));

  o = small(tmp.path());
  o.sequence = "../x";
  EXPECT_PWCLO_ERROR(synth::writeSyntheticSequence(o), "sequence");
}

TEST(SynthTool, HelpIsCompleteAndBadInputExitsNonZeroWithAClearMessage) {
  pcl_pwclo::test_util::TempDir tmp;
  std::string err;
  const std::string help_file = tmp.file("help.txt");
  ASSERT_EQ(std::system((std::string(PWCLO_TOOLS_DIR) + "/pwclo_synth --help > " + help_file).c_str()), 0);
  const std::string help = pcl_pwclo::readFileBytes(help_file);
  for (const char* opt : {"--out", "--sequence", "--frames", "--preset", "--seed", "--threads", "--overwrite",
                          "--trajectory", "--rolling-shutter", "--no-moving-objects", "Examples"}) {
    EXPECT_NE(help.find(opt), std::string::npos) << opt;
  }
  const std::string out = " --out " + tmp.file("root") + " --azimuth-steps 300";  // small scans: fast
  EXPECT_EQ(runTool(out + " --frames 0", &err), 1);
  EXPECT_NE(err.find("--frames 0"), std::string::npos) << err;
  EXPECT_EQ(runTool(out + " --frames 2 --preset moon", &err), 1);
  EXPECT_NE(err.find("unknown preset 'moon'"), std::string::npos) << err;
  EXPECT_NE(runTool(out, &err), 0);
  EXPECT_NE(err.find("--frames"), std::string::npos) << err;
  pcl_pwclo::test_util::writeText(tmp.file("traj.txt"), "not a pose\n");
  EXPECT_EQ(runTool(out + " --trajectory " + tmp.file("traj.txt"), &err), 1);
  EXPECT_NE(err.find("traj.txt:1"), std::string::npos) << err;
  EXPECT_TRUE(nothingWritten(tmp.file("root")));

  EXPECT_EQ(runTool(out + " --frames 2 --threads 2", &err), 0) << err;
  EXPECT_EQ(runTool(out + " --frames 2", &err), 1);
  EXPECT_NE(err.find("already exists; pass --overwrite"), std::string::npos) << err;
  EXPECT_EQ(runTool(out + " --frames 3 --overwrite", &err), 0) << err;
  EXPECT_EQ(pcl_pwclo::KittiSequence(tmp.file("root"), "00").size(), 3u);
}

TEST(SynthTool, SensorAndMountOptionsReachTheFilesAndBadValuesAreNamed) {
  pcl_pwclo::test_util::TempDir tmp;
  std::string err;
  const std::string help_file = tmp.file("help.txt");
  ASSERT_EQ(std::system((std::string(PWCLO_TOOLS_DIR) + "/pwclo_synth --help > " + help_file).c_str()), 0);
  const std::string help = pcl_pwclo::readFileBytes(help_file);
  for (const char* word : {"--sensor", "--mount-height", "--mount-pitch", "--min-range", "parking", "hdl32", "vlp16",
                           "vlp32c", "os1-64", "os1-128"}) {
    EXPECT_NE(help.find(word), std::string::npos) << word;
  }
  const std::string out = " --out " + tmp.file("root") + " --frames 2 --azimuth-steps 300";
  EXPECT_EQ(runTool(out + " --sensor hdl65", &err), 1);
  EXPECT_NE(err.find("unknown sensor 'hdl65'; choose one of hdl64"), std::string::npos) << err;
  EXPECT_EQ(runTool(out + " --mount-height -1", &err), 1);
  EXPECT_NE(err.find("mount height -1 m"), std::string::npos) << err;
  EXPECT_EQ(runTool(out + " --mount-pitch 60", &err), 1);
  EXPECT_NE(err.find("mount pitch 60 deg"), std::string::npos) << err;
  EXPECT_EQ(runTool(out + " --sensor vlp16 --beams uniform", &err), 1);
  EXPECT_NE(err.find("--beams uniform: only for --sensor hdl64"), std::string::npos) << err;
  EXPECT_TRUE(nothingWritten(tmp.file("root")));

  ASSERT_EQ(runTool(out + " --sensor vlp16 --preset parking --mount-height 0.6 --mount-pitch 2", &err), 0) << err;
  const std::string synth_txt = pcl_pwclo::readFileBytes(tmp.file("root") + "/sequences/00/synth.txt");
  for (const char* line : {"sensor = vlp16\n", "beam_layout = table\n", "beams = 16\n", "preset = parking\n",
                           "sensor_height_m = 0.6\n", "mount_pitch_deg = 2\n", "azimuth_steps = 300\n"}) {
    EXPECT_NE(synth_txt.find(line), std::string::npos) << line << synth_txt;
  }
  const pcl_pwclo::KittiSequence seq(tmp.file("root"), "00");
  ASSERT_EQ(seq.size(), 2u);
  const pcl_pwclo::Scan scan = seq.scan(0);
  EXPECT_GT(scan.rows(), 1000);
  EXPECT_LE(scan.rows(), 16 * 300);
}
