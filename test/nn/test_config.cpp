// The Table 3 ablations by name (pwclo_train --ablate): each name sets its own switch and no
// other, survives the model file's config text, and an unknown name is a clear error.
#include <gtest/gtest.h>

#include "pcl_pwclo/nn/config.h"
#include "test_util.h"

using pcl_pwclo::nn::ModelConfig;

namespace {
/// The five switches, in ModelConfig's order.
std::array<bool, 5> switches(const ModelConfig& c) {
  return {c.ablate_no_mask, c.ablate_independent_masks, c.ablate_no_pose_warping, c.ablate_no_warp_refinement,
          c.ablate_first_embedding_last_level};
}
}  // namespace

TEST(Ablation, EachNameSetsItsSwitchOnlyAndIsStored) {
  const char* names[5] = {"no-mask", "independent-masks", "no-pose-warping", "no-warp-refinement",
                          "first-embedding-last-level"};
  for (int i = 0; i < 5; ++i) {
    SCOPED_TRACE(names[i]);
    ModelConfig c = ModelConfig::reduced(2048);
    pcl_pwclo::nn::applyAblation(c, names[i]);
    std::array<bool, 5> expected{};
    expected[std::size_t(i)] = true;
    EXPECT_EQ(switches(c), expected);
    c.validate();
    EXPECT_EQ(switches(ModelConfig::deserialize(c.serialize(), "test")), expected);
  }
  // Underscores (the ModelConfig field names) name the same switch; two names stack.
  ModelConfig c;
  pcl_pwclo::nn::applyAblation(c, "no_pose_warping");
  pcl_pwclo::nn::applyAblation(c, "no-mask");
  EXPECT_EQ(switches(c), (std::array<bool, 5>{true, false, true, false, false}));
  EXPECT_EQ(c.numOutputLevels(), 4);
  pcl_pwclo::nn::applyAblation(c, "no-warp-refinement");
  EXPECT_EQ(c.numOutputLevels(), 1);
}

TEST(Ablation, AnUnknownNameListsTheNames) {
  ModelConfig c;
  EXPECT_PWCLO_ERROR(pcl_pwclo::nn::applyAblation(c, "no-attention"),
                     "unknown ablation 'no-attention' (the paper's Table 3); use no-mask, independent-masks");
  EXPECT_EQ(switches(c), (std::array<bool, 5>{}));
}

// The level ground cut is the preprocessing the weights expect: stored in the config text only
// when set (older files read as false) and left out of the key that a checkpoint or --init model
// must share with its run.
TEST(LevelGroundCut, IsStoredOnlyWhenSetAndLeftOutOfTheNetworkKey) {
  ModelConfig plain = ModelConfig::reduced(2048);
  EXPECT_EQ(plain.serialize().find("level_ground_cut"), std::string::npos);
  EXPECT_FALSE(ModelConfig::deserialize(plain.serialize(), "old").level_ground_cut);
  ModelConfig level = plain;
  level.level_ground_cut = true;
  EXPECT_NE(level.serialize().find("level_ground_cut=1\n"), std::string::npos);
  EXPECT_TRUE(ModelConfig::deserialize(level.serialize(), "new").level_ground_cut);
  EXPECT_NE(level.serialize(), plain.serialize());
  EXPECT_EQ(level.networkKey(), plain.networkKey());
  ModelConfig other = plain;
  other.ablate_no_mask = true;
  EXPECT_NE(other.networkKey(), plain.networkKey());
}
