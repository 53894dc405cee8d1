// The attentive cost volume (nn/cost_volume.h, PWCLO-Net Sec. 3.3, Eqs. 2-5) against a reference
// written from the equations: brute-force neighbours, the concatenations built in full, the
// module's own MLPs applied to them, softmax over the neighbours per channel.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "nn/cost_volume.h"
#include "nn/ops.h"
#include "ops_reference.h"

using namespace pcl_pwclo::nn;
using pcl_pwclo::test_util::knnBruteForce;

namespace {
/// g = [p_i, q_k, q_k - p_i, |q_k - p_i|] for centres xyz1 [B, N, 3] and neighbours idx into xyz2.
torch::Tensor geometry(const torch::Tensor& xyz1, const torch::Tensor& xyz2, const torch::Tensor& idx) {
  const auto q = groupPoints(xyz2, idx), p = xyz1.unsqueeze(2).expand_as(q), d = q - p;
  return torch::cat({p, q, d, torch::sqrt(d.pow(2).sum(-1, true) + 1e-20)}, -1);
}
torch::Tensor centre(const torch::Tensor& f, int64_t K) {
  return f.unsqueeze(2).expand({f.size(0), f.size(1), K, f.size(2)});
}

torch::Tensor reference(CostVolume& cv, const torch::Tensor& xyz1, const torch::Tensor& f1, const torch::Tensor& xyz2,
                        const torch::Tensor& f2) {
  const int64_t kq = cv->options.kq(), k = cv->options.k();
  // Stage 1, point-to-patch: each PC1 point over its K_q nearest PC2 points (Eqs. 2-3).
  const auto idx_q = knnBruteForce(xyz1, xyz2, kq);
  const auto g_q = geometry(xyz1, xyz2, idx_q);
  const auto fe = cv->matching_mlp->forward(torch::cat({g_q, centre(f1, kq), groupPoints(f2, idx_q)}, -1));  // Eq. 2
  const auto u = cv->geometry_pc2->forward(g_q);
  const auto w_q = torch::softmax(cv->attention_pc2->forward(torch::cat({u, fe}, -1)), 2);
  const auto pe = (w_q * fe).sum(2);  // Eq. 3
  // Stage 2, patch-to-patch: each PC1 point over the stage-1 embeddings of its K nearest PC1 points (Eqs. 4-5).
  const auto idx_p = knnBruteForce(xyz1, xyz1, k);
  const auto v = cv->geometry_pc1->forward(geometry(xyz1, xyz1, idx_p));
  const auto pe_k = groupPoints(pe, idx_p);
  const auto w_p = torch::softmax(cv->attention_pc1->forward(torch::cat({v, centre(f1, k), pe_k}, -1)), 2);
  return (w_p * pe_k).sum(2);  // Eq. 5
}
}  // namespace

TEST(CostVolume, EqualsTheEquationsWrittenOut) {
  torch::manual_seed(17);
  CostVolume cv(CostVolumeOptions(8).kq(6).k(4).mlp1({16, 8, 8}).mlp2({16, 8}));
  torch::NoGradGuard no_grad;
  const auto xyz1 = torch::randn({2, 40, 3}) * 3.0, xyz2 = torch::randn({2, 50, 3}) * 3.0;
  const auto f1 = torch::randn({2, 40, 8}), f2 = torch::randn({2, 50, 8});
  // Eval mode: every layer is then a per-point function (training-mode BatchNorm would normalise
  // by the batch the reference does not share); the fused inference kernels run too.
  cv->eval();
  const auto out = cv->forward(xyz1, f1, xyz2, f2);
  ASSERT_EQ(out.sizes(), (std::vector<int64_t>{2, 40, 8}));
  EXPECT_TRUE(torch::allclose(out, reference(cv, xyz1, f1, xyz2, f2), 1e-4, 1e-5));
}
