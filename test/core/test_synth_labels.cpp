// pwclo_synth's per-point labels: round trip and bad files.
#include <gtest/gtest.h>

#include "pcl_pwclo/dataset/labels.h"
#include "test_util.h"

using pwclo::readLabels;
using pwclo::writeLabels;

TEST(SynthLabels, RoundTripAndPath) {
  pwclo_test::TempDir dir;
  const std::vector<std::uint32_t> labels{0, 1, 100, 101, 4000000000u};
  writeLabels(dir.file("a.label"), labels);
  EXPECT_EQ(readLabels(dir.file("a.label")), labels);
  EXPECT_EQ(readLabels(dir.file("a.label"), 5), labels);
  EXPECT_EQ(pwclo::labelPath("/d", "07", 12), "/d/sequences/07/labels/000012.label");
  EXPECT_TRUE(pwclo::isMovingLabel(100));
  EXPECT_FALSE(pwclo::isMovingLabel(1));
  EXPECT_FALSE(pwclo::isMovingLabel(0));
}

TEST(SynthLabels, BadFilesNameThePathAndTheProblem) {
  pwclo_test::TempDir dir;
  pwclo_test::writeText(dir.file("odd.label"), "abcdefg");  // 7 bytes
  EXPECT_PWCLO_ERROR(readLabels(dir.file("odd.label")), "not a multiple of 4");
  writeLabels(dir.file("three.label"), {0, 0, 0});
  EXPECT_PWCLO_ERROR(readLabels(dir.file("three.label"), 4), "holds 3 labels but its scan has 4 points");
  EXPECT_PWCLO_ERROR(readLabels(dir.file("missing.label")), "missing.label");
}
