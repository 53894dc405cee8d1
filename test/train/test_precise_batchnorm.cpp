// Precise BatchNorm: the running statistics become the plain average over the given batches,
// whatever they were before; nothing else of the network changes, no random number is drawn, and
// SavedBatchNormStats puts the old statistics back exactly.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <vector>

#include "nn/pwclo_net.h"
#include "test_util.h"
#include "train/precise_batchnorm.h"

using namespace pcl_pwclo;
using pcl_pwclo::nn::ModelConfig;
using pcl_pwclo::nn::PwcloNet;

namespace {
constexpr int kN = 256;

BatchTensors randomBatch(std::uint64_t seed) {
  torch::manual_seed(seed);
  BatchTensors t;
  t.pc1 = torch::randn({2, kN, 3}) * torch::tensor({10.f, 10.f, 1.f});
  t.pc2 = t.pc1 + torch::tensor({0.5f, 0.f, 0.f});
  return t;
}

std::vector<torch::Tensor> runningMeans(PwcloNet& net) {
  std::vector<torch::Tensor> out;
  for (const auto& m : net->modules(true))
    if (auto* bn = dynamic_cast<torch::nn::BatchNorm1dImpl*>(m.get())) out.push_back(bn->running_mean.clone());
  return out;
}

std::vector<torch::Tensor> recalibrated(PwcloNet& net, const std::vector<BatchTensors>& batches) {
  std::size_t k = 0;
  recalibrateBatchNorm(
      net, [&] { return batches[k++]; }, batches.size(), false);
  return runningMeans(net);
}
}  // namespace

TEST(PreciseBatchNorm, StatisticsAreThePlainAverageOfTheBatchesAndForgetTheOldOnes) {
  torch::manual_seed(3);
  PwcloNet net(ModelConfig::reduced(kN));
  const BatchTensors a = randomBatch(11), b = randomBatch(12);
  const auto only_a = recalibrated(net, {a});
  const auto only_b = recalibrated(net, {b});
  // Running statistics as training leaves them (momentum 0.5, other inputs): forgotten.
  net->train();
  {
    torch::NoGradGuard ng;
    net->forward(torch::randn({2, kN, 3}) * 30, torch::randn({2, kN, 3}) * 30);
  }
  net->eval();
  const auto both = recalibrated(net, {a, b});
  ASSERT_FALSE(both.empty());
  ASSERT_EQ(both.size(), only_a.size());
  for (std::size_t i = 0; i < both.size(); ++i) {
    // In training mode each layer normalises with its batch's own statistics, so a layer's input,
    // and its batch mean, does not depend on the running statistics: two batches average exactly.
    EXPECT_TRUE(torch::allclose(both[i], (only_a[i] + only_b[i]) / 2, 1e-5, 1e-6)) << "BatchNorm layer " << i;
  }
  EXPECT_FALSE(net->is_training()) << "the mode the network was in";
}

TEST(PreciseBatchNorm, ChangesNoWeightDrawsNoRandomNumberAndTheOldStatisticsComeBack) {
  torch::manual_seed(4);
  PwcloNet net(ModelConfig::reduced(kN));
  net->train();
  {
    torch::NoGradGuard ng;
    net->forward(torch::randn({2, kN, 3}) * 10, torch::randn({2, kN, 3}) * 10);
  }
  std::vector<torch::Tensor> weights;
  for (const auto& p : net->parameters()) weights.push_back(p.clone());
  const auto before = runningMeans(net);

  const BatchTensors a = randomBatch(21);
  torch::manual_seed(99);
  const torch::Tensor expected_draw = torch::rand({4});
  torch::manual_seed(99);
  SavedBatchNormStats saved(*net);
  std::size_t calls = 0;
  recalibrateBatchNorm(
      net,
      [&] {
        ++calls;
        return a;
      },
      3, false);
  EXPECT_EQ(calls, 3u);
  EXPECT_TRUE(torch::equal(torch::rand({4}), expected_draw)) << "Dropout must be off: no random number drawn";
  EXPECT_TRUE(net->is_training());
  const auto after = runningMeans(net);
  bool changed = false;
  for (std::size_t i = 0; i < after.size(); ++i) changed = changed || !torch::equal(after[i], before[i]);
  EXPECT_TRUE(changed);
  const auto params = net->parameters();
  for (std::size_t i = 0; i < params.size(); ++i) EXPECT_TRUE(torch::equal(params[i], weights[i])) << "parameter " << i;

  saved.restore();
  const auto restored = runningMeans(net);
  for (std::size_t i = 0; i < restored.size(); ++i) EXPECT_TRUE(torch::equal(restored[i], before[i])) << "layer " << i;
  EXPECT_PWCLO_ERROR(recalibrateBatchNorm(
                         net, [&] { return a; }, 0, false),
                     "at least one batch");
}
