// Point ops (Sec. 3.2; docs/spec/network-spec.md §1.6) against brute-force references.
#include <gtest/gtest.h>

#include <torch/torch.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "nn/fused_kernels.h"
#include "nn/ops.h"
#include "ops_reference.h"
#include "test_util.h"

using namespace pcl_pwclo::nn;
using pcl_pwclo::test_util::farthestPointSampleBruteForce;
using pcl_pwclo::test_util::knnBruteForce;

namespace {
torch::Tensor cloud(int64_t B, int64_t N, int seed, bool grid = false) {
  torch::manual_seed(seed);
  auto x = torch::randn({B, N, 3}) * 10.0;
  if (grid) x = torch::round(x);  // many exact ties
  return x;
}
}  // namespace

TEST(Ops, FpsMatchesNaive) {
  for (bool grid : {false, true}) {
    const auto xyz = cloud(2, 400, 1, grid);
    const auto fast = farthestPointSample(xyz, 64);
    const auto ref = farthestPointSampleBruteForce(xyz, 64);
    EXPECT_TRUE(torch::equal(fast, ref)) << "grid=" << grid;
    EXPECT_EQ(fast[0][0].item<int64_t>(), 0);
  }
}

// Clouds from kFpsBucketedFrom points on go through the bucketed kernel: the same picks as the
// brute force, with exact ties (a grid), duplicated points, a LiDAR-like ring cloud, and all picks.
TEST(Ops, BucketedFpsMatchesNaive) {
  ASSERT_GE(3000, kFpsBucketedFrom);
  for (int variant = 0; variant < 3; ++variant) {
    auto xyz = cloud(2, 3000, 5, variant == 1);
    if (variant == 2) {
      torch::manual_seed(6);
      const auto a = torch::rand({2, 3000}) * 6.2831853, r = 2.0 + torch::rand({2, 3000}) * 28.0;
      xyz = torch::stack({r * torch::cos(a), r * torch::sin(a), torch::rand({2, 3000}) * 4.0 - 1.5}, -1);
      xyz.slice(1, 1500, 2000).copy_(xyz.slice(1, 0, 500));  // 500 points twice
    }
    const auto fast = farthestPointSample(xyz, 700);
    EXPECT_TRUE(torch::equal(fast, farthestPointSampleBruteForce(xyz, 700))) << "variant " << variant;
    EXPECT_TRUE(torch::equal(fast, farthestPointSampleDense(xyz, 700))) << "variant " << variant;
  }
  const auto xyz = cloud(1, 1100, 7);  // distinct points: every point once
  const auto picks = farthestPointSample(xyz, 1100);
  EXPECT_TRUE(torch::equal(std::get<0>(picks.sort(1))[0], torch::arange(1100)));
  EXPECT_TRUE(torch::equal(picks, farthestPointSampleBruteForce(xyz, 1100)));
}

TEST(Ops, FpsAllPointsIsAPermutation) {
  const auto xyz = cloud(1, 50, 2);
  auto idx = std::get<0>(farthestPointSample(xyz, 50).sort(1));
  EXPECT_TRUE(torch::equal(idx[0], torch::arange(50)));
}

TEST(Ops, KnnMatchesBruteForce) {
  for (bool grid : {false, true}) {
    const auto ref = cloud(2, 700, 3, grid);
    const auto query = cloud(2, 150, 4, grid) * 1.5;  // some far outside the reference
    for (int64_t k : {1, 4, 16, 32}) {
      torch::Tensor d_fast, d_ref;
      const auto fast = knn(query, ref, k, &d_fast);
      const auto slow = knnBruteForce(query, ref, k, &d_ref);
      EXPECT_TRUE(torch::equal(fast, slow)) << "k=" << k << " grid=" << grid;
      EXPECT_TRUE(torch::equal(d_fast, d_ref)) << "k=" << k;
    }
  }
}

TEST(Ops, KnnSelfIncludesCentre) {
  const auto xyz = cloud(1, 300, 5);
  const auto idx = knn(xyz, xyz, 4);
  EXPECT_TRUE(torch::equal(idx.select(2, 0)[0], torch::arange(300)));
}

TEST(Ops, KnnTooManyNeighboursThrows) {
  const auto xyz = cloud(1, 10, 6);
  EXPECT_PWCLO_ERROR(knn(xyz, xyz, 11), "k = 11");
}

TEST(Ops, GatherAndGroup) {
  const auto pts = torch::arange(2 * 5 * 2, torch::kFloat).view({2, 5, 2});
  const auto idx = torch::tensor({{4, 0}, {1, 1}}, torch::kLong);
  const auto g = gatherPoints(pts, idx);
  EXPECT_TRUE(torch::equal(g[0][0], pts[0][4]));
  EXPECT_TRUE(torch::equal(g[1][1], pts[1][1]));
  const auto grp = groupPoints(pts, idx.view({2, 1, 2}));
  EXPECT_EQ(grp.sizes(), (std::vector<int64_t>{2, 1, 2, 2}));
  EXPECT_TRUE(torch::equal(grp[1][0][0], pts[1][1]));
}

TEST(Ops, GroupIsDifferentiable) {
  auto pts = torch::randn({1, 6, 3}, torch::requires_grad());
  const auto idx = torch::tensor({{{0, 0, 5}}}, torch::kLong);
  groupPoints(pts, idx).sum().backward();
  EXPECT_FLOAT_EQ(pts.grad()[0][0][0].item<float>(), 2.f);
  EXPECT_FLOAT_EQ(pts.grad()[0][1][0].item<float>(), 0.f);
}

TEST(Ops, CudaMatchesCpu) {
  if (!torch::cuda::is_available()) GTEST_SKIP() << "no CUDA device";
  const auto xyz = cloud(2, 2000, 7);
  EXPECT_TRUE(torch::equal(farthestPointSample(xyz.cuda(), 256).cpu(), farthestPointSample(xyz, 256)));
  EXPECT_TRUE(torch::equal(knn(xyz.cuda(), xyz.cuda(), 16).cpu(), knn(xyz, xyz, 16)));
}

TEST(Ops, MaxOverNeighboursTrainsLikeTorchMax) {
  // The training path (autograd on, its own arg-max kernel) against libtorch's max over K: the same
  // values and the same gradient, also where ReLU's zeros tie (their gradient is killed either way).
  torch::manual_seed(12);
  for (const bool after_relu : {false, true}) {
    const auto base = torch::randn({2, 20, 5, 7});
    auto a = base.clone().requires_grad_(true), b = base.clone().requires_grad_(true);
    const auto in_a = after_relu ? torch::relu(a) : a * 1.0, in_b = after_relu ? torch::relu(b) : b * 1.0;
    const auto y = maxOverNeighbours(in_a), ref = std::get<0>(in_b.max(2));
    ASSERT_NE(y.grad_fn(), nullptr);
    EXPECT_NE(y.grad_fn()->name().find("MaxOverNeighbours"), std::string::npos) << y.grad_fn()->name();
    EXPECT_TRUE(torch::equal(y, ref));
    const auto g = torch::randn({2, 20, 7});
    (y * g).sum().backward();
    (ref * g).sum().backward();
    EXPECT_TRUE(torch::equal(a.grad(), b.grad())) << "after_relu " << after_relu;
    EXPECT_GT(a.grad().ne(0).sum().item<int64_t>(), 100);  // 280 maxima, fewer after ReLU
  }
  // A NaN among the neighbours is the maximum, as in libtorch's max (a diverged step stays visible).
  auto base = torch::randn({1, 2, 4, 3});
  base[0][1][2][1] = std::numeric_limits<float>::quiet_NaN();
  auto a = base.clone().requires_grad_(true), b = base.clone().requires_grad_(true);
  const auto y = maxOverNeighbours(a * 1.0), ref = std::get<0>((b * 1.0).max(2));
  EXPECT_TRUE(std::isnan(y[0][1][1].item<float>()));
  EXPECT_TRUE(torch::allclose(y, ref, 0.0, 0.0, /*equal_nan=*/true));
  y.nan_to_num(0.0).sum().backward();
  ref.nan_to_num(0.0).sum().backward();
  EXPECT_TRUE(torch::equal(a.grad(), b.grad()));
}

TEST(Ops, FusedInferenceKernelsMatchTorch) {
  torch::manual_seed(11);
  const auto src = torch::randn({2, 50, 7}), centre = torch::randn({2, 20, 7}), pair = torch::randn({2, 20, 5, 7});
  const auto idx = torch::randint(0, 50, {2, 20, 5}, torch::kLong);
  const auto logits = torch::randn({2, 20, 5, 7}) * 3.0;
  const auto ref_gar = torch::relu(centre.unsqueeze(2) + groupPoints(src, idx) + pair);
  const auto ref_gar2 = torch::relu(centre.unsqueeze(2) + groupPoints(src, idx));
  const auto ref_max = std::get<0>(pair.max(2));
  const auto ref_att = (torch::softmax(logits, 2) * pair).sum(2);
  const auto ref_att_idx = (torch::softmax(logits, 2) * groupPoints(src, idx)).sum(2);
  torch::NoGradGuard ng;  // the fused kernels run only without autograd
  EXPECT_TRUE(torch::allclose(gatherAddRelu(src, idx, centre, pair), ref_gar, 1e-6, 1e-6));
  EXPECT_TRUE(torch::allclose(gatherAddRelu(src, idx, centre, {}), ref_gar2, 1e-6, 1e-6));
  // A one-channel pair part as an outer product formed in the kernel: the GEMM's values, to the bit.
  const auto scale = torch::rand({2, 20, 5, 1}), weight = torch::randn({7});
  const auto outer = torch::matmul(scale, weight.view({1, 7}));
  EXPECT_TRUE(torch::equal(gatherAddRelu(src, idx, centre, {}, scale, weight), gatherAddRelu(src, idx, centre, outer)));
  EXPECT_TRUE(torch::allclose(gatherAddRelu(src, idx, centre, pair, scale, weight),
                              torch::relu(centre.unsqueeze(2) + groupPoints(src, idx) + pair + outer), 1e-6, 1e-6));
  EXPECT_TRUE(torch::equal(maxOverNeighbours(pair), ref_max));
  EXPECT_TRUE(torch::allclose(attentionPool(logits, pair), ref_att, 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(attentionPool(logits, src, idx), ref_att_idx, 1e-5, 1e-6));
}

// The training path of the attentive pooling (Eqs. 3 and 5; autograd on: libtorch's softmax over
// the neighbour axis, then the weighted sum) against the fused inference kernel on the same random
// inputs: the values agree to float rounding (measured max difference 1.2e-7 on values of size ~1,
// tolerance 1e-6), and its gradients (in double, where the fallback runs too) against central
// finite differences of sum(g * pool): measured agreement 3e-11 to 4e-11, tolerance 1e-9 (the
// step 1e-5 leaves a truncation error ~1e-10 and a rounding error ~1e-11).
TEST(Ops, AttentionPoolsTrainingPathMatchesTheFusedKernelAndFiniteDifferences) {
  torch::manual_seed(12);
  const auto logits = torch::randn({2, 6, 5, 4}) * 3.0, pair = torch::randn({2, 6, 5, 4});
  const auto src = torch::randn({2, 9, 4});
  const auto idx = torch::randint(0, 9, {2, 6, 5}, torch::kLong);
  for (const bool gathered : {false, true}) {
    const auto values = gathered ? src : pair;
    const auto idx_or_none = gathered ? idx : torch::Tensor();
    torch::Tensor fused;
    {
      torch::NoGradGuard ng;
      fused = attentionPool(logits, values, idx_or_none);
    }
    const auto l = logits.clone().requires_grad_(true), v = values.clone().requires_grad_(true);
    const auto trained = attentionPool(l, v, idx_or_none);
    ASSERT_NE(trained.grad_fn(), nullptr) << "the training path keeps the graph";
    const double diff = (trained.detach() - fused).abs().max().item<double>();
    std::printf("[ measured ] gathered %d: training path vs fused kernel %.2e\n", int(gathered), diff);
    EXPECT_LT(diff, 1e-6) << "gathered " << gathered;

    const auto ld = logits.to(torch::kDouble).requires_grad_(true), vd = values.to(torch::kDouble).requires_grad_(true);
    const auto g = torch::randn({2, 6, 4}, torch::kDouble);
    auto objective = [&](const torch::Tensor& a, const torch::Tensor& b) {
      return (attentionPool(a, b, idx_or_none) * g).sum();
    };
    objective(ld, vd).backward();
    const double h = 1e-5;
    double worst = 0.0;
    torch::NoGradGuard ng;  // the finite differences in double: the fallback again, not the float kernel
    for (const bool wrt_logits : {true, false}) {
      const auto& x = wrt_logits ? ld : vd;
      const auto grad = (wrt_logits ? ld.grad() : vd.grad()).reshape({-1});
      const int64_t n = x.numel();
      for (int64_t i = 0; i < n; i += 3) {
        auto plus = x.detach().clone(), minus = x.detach().clone();
        plus.view({-1})[i] += h;
        minus.view({-1})[i] -= h;
        const double fd = wrt_logits ? (objective(plus, vd.detach()) - objective(minus, vd.detach())).item<double>()
                                     : (objective(ld.detach(), plus) - objective(ld.detach(), minus)).item<double>();
        worst = std::max(worst, std::abs(fd / (2 * h) - grad[i].item<double>()));
      }
    }
    std::printf("[ measured ] gathered %d: gradient vs finite differences %.2e\n", int(gathered), worst);
    EXPECT_LT(worst, 1e-9) << "gathered " << gathered;
  }
}
