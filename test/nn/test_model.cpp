// PWCLO-Net modules and the whole network: parameter counts (docs/spec/network-spec.md,
// appendix), shapes, gradients, the exact speed-ups, determinism. Each part of the paper has its own
// suite beside this one: test_pyramid, test_cost_volume, test_embedding_mask, test_warp_refinement,
// test_quaternion, test_loss.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <map>

#include "nn/ops.h"
#include "nn/pwclo_net.h"
#include "nn_test_util.h"
#include "pcl_pwclo/util/geometry.h"
#include "test_util.h"

using namespace pcl_pwclo::nn;
using pcl_pwclo::test_util::cloud;

namespace {
std::map<std::string, int64_t> counts(const PwcloNet& net) {
  std::map<std::string, int64_t> m;
  for (const auto& [k, v] : net->parameterCounts()) m[k] = v;
  return m;
}
}  // namespace

TEST(Model, ReleaseParameterCountsMatchTheCheckpoint) {
  ModelConfig c;
  c.mode = Mode::Release;
  PwcloNet net(c);
  EXPECT_EQ(net->numParameters(), 768718);
  auto m = counts(net);
  EXPECT_EQ(m["set_conv_l0"], 336);
  EXPECT_EQ(m["set_conv_l1"], 1056);
  EXPECT_EQ(m["set_conv_l2"], 3648);
  EXPECT_EQ(m["set_conv_l3"], 13440);
  EXPECT_EQ(m["cost_volume_initial"], 90880);
  EXPECT_EQ(m["set_conv_embedding_l3"], 13824);
  EXPECT_EQ(m["mask_l3"], 33344);
  EXPECT_EQ(m["pose_head_l3"], 16640 + 1028 + 771);
  EXPECT_EQ(m["refine_l2.cost_volume"], 90880);
  EXPECT_EQ(m["refine_l1.cost_volume"], 78592);
  EXPECT_EQ(m["refine_l0.cost_volume"], 72448);
  EXPECT_EQ(m["refine_l2.embedding"], 33344);
  EXPECT_EQ(m["refine_l1.embedding"], 29248);
  EXPECT_EQ(m["refine_l0.embedding"], 27200);
  EXPECT_EQ(m["refine_l2.mask"], 33344);
  EXPECT_EQ(m["refine_l1.mask"], 29248);
  EXPECT_EQ(m.count("refine_l0.mask"), 0u);
  for (const char* l : {"refine_l2", "refine_l1", "refine_l0"}) {
    EXPECT_EQ(m[std::string(l) + ".pose_head"], 18439);
  }
  EXPECT_EQ(m["refine_l2.upconv_embedding"], 25728);
  EXPECT_EQ(m["refine_l2.upconv_mask"], 25728);
  EXPECT_EQ(m["refine_l1.upconv_embedding"], 23680);
  EXPECT_EQ(m["refine_l1.upconv_mask"], 23680);
  EXPECT_EQ(m["refine_l0.upconv_embedding"], 22656);
  EXPECT_EQ(m["refine_l0.upconv_mask"], 22656);
  EXPECT_EQ(m["loss"], 2);
  EXPECT_EQ(net->numParameters() - m["cost_volume_initial"], 677838);
}

TEST(Model, PaperParameterCount) {
  PwcloNet net(ModelConfig{});
  EXPECT_EQ(net->numParameters(), 822310);
  auto m = counts(net);
  EXPECT_EQ(m["set_conv_l0"], 312);              // offset alone (3 channels)
  EXPECT_EQ(m["set_conv_embedding_l3"], 29824);  // [offset, e_k, e_i^c] = 131 channels
  EXPECT_EQ(m["refine_l0.mask"], 27200);         // mask refined at the output level too
}

TEST(Model, AblationsBuildAndRun) {
  for (int a = 0; a < 5; ++a) {
    auto c = ModelConfig::reduced(256);
    c.ablate_no_mask = a == 0;
    c.ablate_independent_masks = a == 1;
    c.ablate_no_pose_warping = a == 2;
    c.ablate_no_warp_refinement = a == 3;
    c.ablate_first_embedding_last_level = a == 4;
    PwcloNet net(c);
    net->eval();
    torch::NoGradGuard ng;
    const auto out = net->forward(cloud(1, 256, 1), cloud(1, 256, 2));
    EXPECT_EQ(out.q().sizes(), (std::vector<int64_t>{1, 4})) << "ablation " << a;
    EXPECT_EQ(out.finest(), a == 3 ? 3 : 0);
  }
}

TEST(Model, OutputShapesAndUnitQuaternions) {
  for (Mode mode : {Mode::Paper, Mode::PaperNoCentre, Mode::Release}) {
    auto c = ModelConfig::reduced(512, mode);
    PwcloNet net(c);
    const auto out = net->forward(cloud(2, 512, 3), cloud(2, 512, 4));
    for (int l = 0; l < 4; ++l) {
      const auto& s = out.levels[l];
      EXPECT_EQ(s.xyz.sizes(), (std::vector<int64_t>{2, c.levels[l].npoint, 3}));
      EXPECT_EQ(s.embedding.sizes(), (std::vector<int64_t>{2, c.levels[l].npoint, 64}));
      EXPECT_EQ(s.mask.sizes(), (std::vector<int64_t>{2, c.levels[l].npoint, 64}));
      EXPECT_EQ(s.q.sizes(), (std::vector<int64_t>{2, 4}));
      EXPECT_EQ(s.t.sizes(), (std::vector<int64_t>{2, 3}));
      EXPECT_TRUE(torch::allclose(s.q.norm(2, -1), torch::ones({2}), 1e-5, 1e-5));
    }
  }
}

TEST(Model, PaperBackwardReachesEveryParameter) {
  auto c = ModelConfig::reduced(256);
  PwcloNet net(c);
  const auto out = net->forward(cloud(2, 256, 6), cloud(2, 256, 7));
  auto gt_q = torch::tensor({1.f, 0.f, 0.f, 0.f}).repeat({2, 1});
  auto gt_t = torch::full({2, 3}, 10.f);  // far from every output: no gradient cancels across the batch
  net->loss->forward(out, gt_q, gt_t).total.backward();
  for (const auto& p : net->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << p.key();
  }
}

TEST(Model, ReleaseInitialCostVolumeGetsNoGradient) {
  auto c = ModelConfig::reduced(256, Mode::Release);
  PwcloNet net(c);
  const auto out = net->forward(cloud(2, 256, 8), cloud(2, 256, 9));
  // A translation target far from every output (10 m): the L1 terms of both pairs pull the same way,
  // so no bias gradient can cancel to exactly 0 across the batch (with t_gt = 0 the two pairs'
  // signs cancelled now and then, failing the test for a random initialisation).
  net->loss->forward(out, torch::tensor({1.f, 0.f, 0.f, 0.f}).repeat({2, 1}), torch::full({2, 3}, 10.f))
      .total.backward();
  for (const auto& p : net->named_parameters()) {
    const bool dead = p.key().rfind("cost_volume_initial.", 0) == 0;
    const bool has = p.value().grad().defined() && p.value().grad().abs().sum().item<double>() > 0.0;
    EXPECT_EQ(has, !dead) << p.key();
  }
}

TEST(Model, SpeedUpsGiveThePlainOutputs) {
  for (Mode mode : {Mode::Paper, Mode::Release}) {
    auto c = ModelConfig::reduced(512, mode);
    PwcloNet net(c);
    // Move the BN statistics away from their initial values first.
    net->train();
    for (int i = 0; i < 2; ++i) net->forward(cloud(2, 512, 10 + i), cloud(2, 512, 20 + i));
    net->eval();
    torch::NoGradGuard ng;
    const auto a = cloud(1, 512, 30), b = cloud(1, 512, 31);
    setFastPaths(*net, false, false);
    const auto plain = net->forward(a, b);
    setFastPaths(*net, true, true);
    const auto fast = net->forward(a, b);
    for (int l = 0; l < 4; ++l) {
      EXPECT_TRUE(torch::allclose(plain.levels[l].embedding, fast.levels[l].embedding, 1e-4, 1e-4)) << l;
      EXPECT_TRUE(torch::allclose(plain.levels[l].q, fast.levels[l].q, 1e-5, 1e-5)) << l;
      EXPECT_TRUE(torch::allclose(plain.levels[l].t, fast.levels[l].t, 1e-4, 1e-5)) << l;
    }
    // Training mode: the split form is exact there too (BN not folded).
    net->train();
    torch::manual_seed(1);
    setFastPaths(*net, false, false);
    const auto e_plain = net->encode(a).features[3];
    setFastPaths(*net, true, true);
    const auto e_fast = net->encode(a).features[3];
    EXPECT_TRUE(torch::allclose(e_plain, e_fast, 1e-4, 1e-4));
  }
}

TEST(Model, EvalIsDeterministic) {
  PwcloNet net(ModelConfig::reduced(256));
  net->eval();
  torch::NoGradGuard ng;
  const auto a = cloud(1, 256, 40), b = cloud(1, 256, 41);
  const auto o1 = net->forward(a, b);
  const auto o2 = net->forward(a, b);
  EXPECT_TRUE(torch::equal(o1.q(), o2.q()));
  EXPECT_TRUE(torch::equal(o1.t(), o2.t()));
}

TEST(Model, BatchNormMomentumAndDropoutSwitches) {
  PwcloNet net(ModelConfig::reduced(256));
  setBatchNormMomentum(*net, 0.01);
  int n = 0;
  for (const auto& m : net->modules(false))
    if (auto* bn = m->as<torch::nn::BatchNorm1dImpl>()) {
      EXPECT_DOUBLE_EQ(*bn->options.momentum(), 0.01);
      EXPECT_DOUBLE_EQ(bn->options.eps(), 1e-3);
      ++n;
    }
  EXPECT_GT(n, 50);
  // Dropout acts in train mode only: two train passes differ, eval passes do not.
  const auto a = cloud(1, 256, 50), b = cloud(1, 256, 51);
  net->train();
  torch::NoGradGuard ng;
  const auto t1 = net->forward(a, b).t(), t2 = net->forward(a, b).t();
  EXPECT_FALSE(torch::allclose(t1, t2));
}
