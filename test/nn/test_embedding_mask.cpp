// The hierarchical embedding mask (nn/embedding_mask.h, PWCLO-Net Eqs. 6, 7, 11) against values
// computed by hand and against the MLPs applied to the concatenations the equations name.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "nn/embedding_mask.h"

using namespace pcl_pwclo::nn;

TEST(EmbeddingMask, PoolIsTheSoftmaxWeightedSumOverPoints) {
  // One batch, three points, two channels; softmax over the points per channel (Eq. 7).
  const auto e = torch::tensor({1.f, 10.f, 2.f, 20.f, 3.f, 30.f}).view({1, 3, 2});
  const auto m = torch::tensor({0.f, 1.f, std::log(2.f), 1.f, std::log(3.f), 1.f}).view({1, 3, 2});
  const auto s = embeddingMaskPool(e, m);
  // channel 0: weights 1/6, 2/6, 3/6 -> (1 + 4 + 9) / 6; channel 1: uniform -> 20.
  EXPECT_NEAR(s[0][0].item<float>(), 14.0 / 6.0, 1e-5);
  EXPECT_NEAR(s[0][1].item<float>(), 20.0, 1e-5);
  // The "no mask" ablation pools with uniform weights: the mean.
  const auto u = embeddingMaskPool(e, torch::Tensor());
  EXPECT_NEAR(u[0][0].item<float>(), 2.0, 1e-6);
  EXPECT_NEAR(u[0][1].item<float>(), 20.0, 1e-5);
}

TEST(EmbeddingMask, InitialAndRefinedMasksAreTheMlpOfTheirInputs) {
  torch::manual_seed(11);
  SharedMlp eq6(SharedMlpOptions(5 + 4, {6, 4}));
  SharedMlp eq11(SharedMlpOptions(4 + 4 + 5, {6, 4}));
  eq6->eval();
  eq11->eval();
  const auto f1 = torch::randn({2, 7, 5}), e = torch::randn({2, 7, 4}), up = torch::randn({2, 7, 4});
  EXPECT_TRUE(torch::allclose(initialMask(eq6, f1, e), eq6->forward(torch::cat({f1, e}, -1))));           // Eq. 6
  EXPECT_TRUE(torch::allclose(refineMask(eq11, up, e, f1), eq11->forward(torch::cat({up, e, f1}, -1))));  // Eq. 11
  EXPECT_EQ(refineMask(eq11, up, e, f1).sizes(), (std::vector<int64_t>{2, 7, 4}));
  // Without a refinement MLP (the release at l0) the up-convolved mask passes through.
  EXPECT_TRUE(torch::equal(refineMask(SharedMlp{nullptr}, up, e, f1), up));
  SharedMlp independent(SharedMlpOptions(4 + 5, {4}));
  independent->eval();
  EXPECT_TRUE(torch::allclose(independentMask(independent, e, f1), independent->forward(torch::cat({e, f1}, -1))));
}
