// pwclo_synth's per-point labels: round trip and bad files.
#include <gtest/gtest.h>

#include "pcl_pwclo/dataset/labels.h"
#include "test_util.h"

using pcl_pwclo::readLabels;
using pcl_pwclo::writeLabels;

TEST(SynthLabels, RoundTripAndPath) {
  pcl_pwclo::test_util::TempDir dir;
  const std::vector<std::uint32_t> labels{0, 1, 100, 101, 4000000000u};
  writeLabels(dir.file("a.label"), labels);
  EXPECT_EQ(readLabels(dir.file("a.label")), labels);
  EXPECT_EQ(readLabels(dir.file("a.label"), 5), labels);
  EXPECT_EQ(pcl_pwclo::labelPath("/d", "07", 12), "/d/sequences/07/labels/000012.label");
  EXPECT_TRUE(pcl_pwclo::isMovingLabel(100));
  EXPECT_FALSE(pcl_pwclo::isMovingLabel(1));
  EXPECT_FALSE(pcl_pwclo::isMovingLabel(0));
}

TEST(SynthLabels, BadFilesNameThePathAndTheProblem) {
  pcl_pwclo::test_util::TempDir dir;
  pcl_pwclo::test_util::writeText(dir.file("odd.label"), "abcdefg");  // 7 bytes
  EXPECT_PWCLO_ERROR(readLabels(dir.file("odd.label")), "not a multiple of 4");
  writeLabels(dir.file("three.label"), {0, 0, 0});
  EXPECT_PWCLO_ERROR(readLabels(dir.file("three.label"), 4), "holds 3 labels but its scan has 4 points");
  EXPECT_PWCLO_ERROR(readLabels(dir.file("missing.label")), "missing.label");
}
