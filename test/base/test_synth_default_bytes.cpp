// The default sensor (the HDL-64E at KITTI's 1.73 m, no pitch) reproduces the scans, labels and
// poses that pwclo_synth wrote before the other sensors and the mount options existed, byte for
// byte. The reference checksums were computed with the generator at commit eac2cff (before
// --sensor, --mount-height and --mount-pitch) by this same code; a change to any default
// number, to the order of the random draws or to the ray caster's arithmetic changes them.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "pcl_pwclo/synth/sequence_writer.h"
#include "synth/world.h"
#include "synth_world.h"
#include "test_util.h"

namespace synth = pcl_pwclo::synth;

namespace {

/// FNV-1a, 64 bit, over raw bytes.
struct Fnv1a {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ULL;
  }
};

/// Expects the checksum of every frame's .bin bytes (float32 x y z reflectance), its labels and
/// the camera-frame poses (as doubles) of a world.
void expectChecksum(const synth::WorldOptions& options, std::uint64_t expected) {
  const synth::World world(options);
  Fnv1a f;
  std::size_t n = 0;
  for (std::size_t i = 0; i < world.frames(); ++i) {
    const synth::ScanOutput out = world.scan(i);
    f.add(out.scan.data(), static_cast<std::size_t>(out.scan.size()) * sizeof(float));
    f.add(out.labels.data(), out.labels.size() * sizeof(std::uint32_t));
    n += out.labels.size();
  }
  for (const pcl_pwclo::SE3& T : world.cameraPoses()) f.add(T.data(), 16 * sizeof(double));
  std::printf("%s: %zu points, checksum 0x%016llx\n", options.preset.c_str(), n, static_cast<unsigned long long>(f.h));
  EXPECT_EQ(f.h, expected) << options.preset;
}

}  // namespace

TEST(SynthDefaultBytes, UrbanDefaultSensorIsUnchanged) {
  expectChecksum(pcl_pwclo::test_util::worldOptions("urban", 3, 1), 0x9e0cdace7a08c7e8ULL);
}

TEST(SynthDefaultBytes, CountryRollingShutterUniformBeamsAreUnchanged) {
  synth::WorldOptions o = pcl_pwclo::test_util::worldOptions("country", 2, 7);
  o.sensor.rolling_shutter = true;
  o.sensor.layout = synth::BeamLayout::Uniform;
  expectChecksum(o, 0xbbed56cdcac9ed43ULL);
}

TEST(SynthDefaultBytes, HighwayAlongAKittiTrajectoryIsUnchanged) {
  synth::WorldOptions o = pcl_pwclo::test_util::worldOptions("highway", 2, 3);
  o.trajectory_file = pcl_pwclo::test_util::dataDir() + "/kitti_gt_poses/01.txt";
  o.trajectory_start = 100;
  expectChecksum(o, 0xa263da7033027be2ULL);
}

TEST(SynthDefaultBytes, WrittenSequenceFilesAreUnchanged) {
  // Every file of a written sequence but synth.txt (which describes the parameters, and so grew
  // lines for the sensor and the mount): velodyne/*.bin, labels/*.label, calib.txt, times.txt
  // and poses/00.txt.
  pcl_pwclo::test_util::TempDir dir;
  synth::SequenceOptions o;
  o.root = dir.path();
  o.threads = 1;
  o.progress = false;
  o.world.seed = 1;
  o.world.frames = 3;
  synth::writeSyntheticSequence(o);
  const std::filesystem::path seq = std::filesystem::path(dir.path()) / "sequences" / "00";
  Fnv1a f;
  const auto add = [&](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_FALSE(bytes.empty()) << p;
    f.add(bytes.data(), bytes.size());
  };
  for (const char* frame : {"000000", "000001", "000002"}) {
    add(seq / "velodyne" / (std::string(frame) + ".bin"));
    add(seq / "labels" / (std::string(frame) + ".label"));
  }
  add(seq / "calib.txt");
  add(seq / "times.txt");
  add(std::filesystem::path(dir.path()) / "poses" / "00.txt");
  std::printf("files: checksum 0x%016llx\n", static_cast<unsigned long long>(f.h));
  EXPECT_EQ(f.h, 0xbce43bead72e7ad9ULL);
}
