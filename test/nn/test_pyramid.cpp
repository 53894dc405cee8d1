// The siamese point feature pyramid (nn/pyramid.h, PWCLO-Net Sec. 3.2): every level's points are
// the brute-force farthest point sample of the level below, its features have the level's width,
// per-point values follow the points to every level, and both clouds share the weights.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "nn/ops.h"
#include "nn/pwclo_net.h"
#include "nn/pyramid.h"
#include "nn_test_util.h"
#include "ops_reference.h"

using namespace pcl_pwclo::nn;
using pcl_pwclo::test_util::cloud;
using pcl_pwclo::test_util::farthestPointSampleBruteForce;

TEST(Pyramid, LevelsAreFarthestPointSamplesOfTheLevelBelow) {
  const auto c = ModelConfig::reduced(256);
  auto levels = makePyramidLevels(c);
  for (auto& l : levels) l->eval();
  torch::NoGradGuard no_grad;
  const auto xyz = cloud(2, 256, 4);
  const Pyramid p = encodePyramid(levels, xyz);
  torch::Tensor below = xyz;
  for (int l = 0; l < 4; ++l) {
    const int64_t n = c.levels[l].npoint;
    ASSERT_EQ(p.xyz[l].sizes(), (std::vector<int64_t>{2, n, 3}));
    EXPECT_EQ(p.features[l].sizes(), (std::vector<int64_t>{2, n, c.levels[l].mlp.back()}));
    EXPECT_TRUE(torch::equal(p.centre_idx[l], farthestPointSampleBruteForce(below, n))) << "level " << l;
    EXPECT_TRUE(torch::equal(p.xyz[l], gatherPoints(below, p.centre_idx[l]))) << "level " << l;
    below = p.xyz[l];
  }
  // carryToLevels moves a per-point value with its point: carrying x reproduces every level's x.
  const auto x = carryToLevels(p, xyz.select(2, 0).contiguous());
  for (int l = 0; l < 4; ++l) EXPECT_TRUE(torch::equal(x[l], p.xyz[l].select(2, 0))) << "level " << l;
}

TEST(Pyramid, TheNetworkEncodesBothCloudsWithTheSameLevels) {
  auto c = ModelConfig::reduced(256);
  torch::manual_seed(9);
  PwcloNet net(c);
  net->eval();
  torch::NoGradGuard no_grad;
  const auto xyz = cloud(1, 256, 5);
  const Pyramid a = net->encode(xyz), b = encodePyramid(net->set_conv, xyz);
  for (int l = 0; l < 4; ++l) EXPECT_TRUE(torch::equal(a.features[l], b.features[l])) << "level " << l;
}
