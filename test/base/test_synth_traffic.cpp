// pwclo_synth --traffic-scale (WorldOptions::traffic_scale, issue 14 item 3b: scenes crowded with
// moving traffic): 1 leaves every file byte-identical (test_synth_default_bytes' checksums), X
// multiplies the moving bodies of the preset's traffic, bad values are refused.
#include <gtest/gtest.h>

#include <string>

#include "synth/world.h"
#include "synth_world.h"
#include "test_util.h"

namespace synth = pcl_pwclo::synth;

namespace {

std::size_t movingBodies(const std::string& preset, double scale, std::uint64_t seed) {
  synth::WorldOptions o = pcl_pwclo::test_util::worldOptions(preset, 100, seed);
  o.traffic_scale = scale;
  return synth::World(o).scene().movingBodies().size();
}

}  // namespace

TEST(SynthTraffic, ScaleOneIsTheDefaultWorld) {
  // The same scan, labels and poses with traffic_scale left at its default and set to 1.0.
  synth::WorldOptions a = pcl_pwclo::test_util::worldOptions("urban", 2, 11), b = a;
  b.traffic_scale = 1.0;
  const synth::World wa(a), wb(b);
  EXPECT_EQ(wa.scene().movingBodies().size(), wb.scene().movingBodies().size());
  for (std::size_t i = 0; i < 2; ++i) {
    const synth::ScanOutput sa = wa.scan(i), sb = wb.scan(i);
    ASSERT_EQ(sa.scan.rows(), sb.scan.rows());
    EXPECT_TRUE(sa.scan == sb.scan) << "frame " << i;
    EXPECT_EQ(sa.labels, sb.labels) << "frame " << i;
  }
}

TEST(SynthTraffic, ScaleMultipliesTheMovingBodies) {
  // 100 frames, seeds 851 and 852 (those of docs/benchmarks.md's regime tables), measured: x3 gives
  // urban 13 -> 21 moving bodies (1.6x: the car ahead, the one behind and the first car of each
  // stream do not scale, and urban streams are short) and highway 29 -> 89 (3.1x); x0 leaves at
  // most the car ahead.
  struct Case {
    std::string preset;
    std::uint64_t seed;
    std::size_t at0, at1, at3;
  };
  for (const Case& c : {Case{"urban", 851, 1, 13, 21}, Case{"highway", 852, 0, 29, 89}}) {
    EXPECT_EQ(movingBodies(c.preset, 0.0, c.seed), c.at0) << c.preset;
    EXPECT_EQ(movingBodies(c.preset, 1.0, c.seed), c.at1) << c.preset;
    EXPECT_EQ(movingBodies(c.preset, 3.0, c.seed), c.at3) << c.preset;
  }
  // A fractional scale lies between: 1.5 gives more than 1 and fewer than 3.
  const std::size_t mid = movingBodies("highway", 1.5, 852);
  EXPECT_GT(mid, 29u);
  EXPECT_LT(mid, 89u);
}

TEST(SynthTraffic, BadScalesAreRefused) {
  for (double bad : {-1.0, 21.0, std::nan("")}) {
    synth::WorldOptions o = pcl_pwclo::test_util::worldOptions("urban", 2, 1);
    o.traffic_scale = bad;
    EXPECT_PWCLO_ERROR(synth::World{o}, "give a factor in 0..20");
  }
}
