// Mask supervision with known moving points (src/nn/mask_supervision.h): the loss
// against hand-computed values, its gradient's direction, and the labels' path through the pyramid.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "nn/mask_supervision.h"
#include "nn/pwclo_net.h"

using namespace pcl_pwclo::nn;

TEST(MaskSupervision, HandComputedSoftmaxWeight) {
  // One channel, logits [0, ln 2, 0]: W = [1/4, 1/2, 1/4]; the moving middle point holds 1/2, so
  // the static weight is 1/2 and the loss ln 2.
  const auto logits = torch::tensor({0.0f, std::log(2.0f), 0.0f}).view({1, 3, 1});
  const auto moving = torch::tensor({0.0f, 1.0f, 0.0f}).view({1, 3});
  EXPECT_NEAR(maskSupervisionLoss(logits, moving).item<double>(), std::log(2.0), 1e-6);
}

TEST(MaskSupervision, UniformMaskCostsLogOfTheStaticShare) {
  // Uniform logits over 10 points, 3 moving: -log(7/10) in every channel and sample.
  const auto logits = torch::full({2, 10, 4}, 0.3f);
  auto moving = torch::zeros({2, 10});
  moving.index_put_({torch::indexing::Slice(), torch::indexing::Slice(0, 3)}, 1.0f);
  EXPECT_NEAR(maskSupervisionLoss(logits, moving).item<double>(), -std::log(0.7), 1e-6);
}

TEST(MaskSupervision, ZeroWhenTheMaskIgnoresMovingPointsOrNoneMove) {
  auto logits = torch::zeros({1, 6, 2});
  auto moving = torch::zeros({1, 6});
  EXPECT_NEAR(maskSupervisionLoss(logits, moving).item<double>(), 0.0, 1e-7);  // nothing moves
  moving[0][1] = 1.0f;
  logits.index_put_({0, 1}, -60.0f);  // the moving point's weight e^-60 of the others'
  EXPECT_NEAR(maskSupervisionLoss(logits, moving).item<double>(), 0.0, 1e-6);
  EXPECT_TRUE(std::isfinite(maskSupervisionLoss(logits, moving).item<double>()));
}

TEST(MaskSupervision, AllMovingSamplesContributeNothing) {
  // Sample 0 as in the hand-computed case (ln 2), sample 1 all moving: the mean over samples with
  // a static point is ln 2.
  auto logits = torch::zeros({2, 3, 1});
  logits[0][1][0] = std::log(2.0f);
  auto moving = torch::ones({2, 3});
  moving[0][0] = 0.0f;
  moving[0][2] = 0.0f;
  EXPECT_NEAR(maskSupervisionLoss(logits, moving).item<double>(), std::log(2.0), 1e-6);
}

TEST(MaskSupervision, GradientLowersMovingLogitsAndRaisesStaticOnes) {
  auto logits = torch::randn({1, 8, 3}).set_requires_grad(true);
  auto moving = torch::zeros({1, 8});
  moving[0][2] = 1.0f;
  moving[0][5] = 1.0f;
  maskSupervisionLoss(logits, moving).backward();
  const auto g = logits.grad();
  for (int i = 0; i < 8; ++i)
    for (int c = 0; c < 3; ++c) {
      // Gradient descent moves along -g: moving logits down (g > 0), static ones up (g < 0).
      if (moving[0][i].item<float>() > 0.5f)
        EXPECT_GT(g[0][i][c].item<float>(), 0.0f) << i;
      else
        EXPECT_LT(g[0][i][c].item<float>(), 0.0f) << i;
    }
}

TEST(MaskSupervision, MismatchedShapesAreAnError) {
  EXPECT_THROW(maskSupervisionLoss(torch::zeros({1, 5, 2}), torch::zeros({1, 4})), std::exception);
  EXPECT_THROW(maskSupervisionLoss(torch::zeros({5, 2}), torch::zeros({1, 5})), std::exception);
}

TEST(MaskSupervision, LabelsFollowThePyramidsSampling) {
  // Carrying each input point's own index through the pyramid must name, at every level, the input
  // point that the level's xyz was sampled from.
  torch::manual_seed(3);
  PwcloNet net(ModelConfig::reduced(256));
  net->eval();
  torch::NoGradGuard no_grad;
  const auto xyz = torch::randn({2, 256, 3}) * torch::tensor({10.f, 10.f, 1.f});
  const Pyramid p = net->encode(xyz);
  const auto index = torch::arange(256, torch::kFloat).unsqueeze(0).expand({2, 256}).contiguous();
  const auto carried = carryToLevels(p, index);
  for (int l = 0; l < 4; ++l) {
    const auto idx = carried[l].to(torch::kLong);
    ASSERT_EQ(idx.sizes(), p.xyz[l].sizes().slice(0, 2));
    const auto picked = torch::gather(xyz, 1, idx.unsqueeze(-1).expand({-1, -1, 3}));
    EXPECT_TRUE(torch::equal(picked, p.xyz[l])) << "level " << l;
  }
}

TEST(MaskSupervision, SumsTheLevelsThatHaveAMask) {
  torch::manual_seed(5);
  PwcloNet net(ModelConfig::reduced(256));
  net->train();
  const auto pc1 = torch::randn({2, 256, 3}) * 5.0;
  const auto pc2 = torch::randn({2, 256, 3}) * 5.0;
  const auto moving = (pc1.select(2, 0) > 3.0).to(torch::kFloat);  // about 27 % of the points
  const Pyramid p1 = net->encode(pc1);
  const PwcloOutput out = net->forward(p1, net->encode(pc2));
  const auto carried = carryToLevels(p1, moving);
  double expected = 0.0;
  int levels = 0;
  for (int l = 0; l < 4; ++l) {
    if (!out.levels[l].mask.defined()) continue;
    expected += maskSupervisionLoss(out.levels[l].mask, carried[l]).item<double>();
    ++levels;
  }
  EXPECT_EQ(levels, 4);  // paper mode: M^3 (Eq. 6) and the refined M^2, M^1, M^0 (Eq. 11)
  EXPECT_NEAR(maskSupervisionLoss(out, p1, moving).item<double>(), expected, 1e-5);
  EXPECT_GT(expected, 0.0);
}
