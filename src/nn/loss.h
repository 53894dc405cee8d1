// Training loss (PWCLO-Net Sec. 3.6, Eqs. 14-15; docs/spec/network-spec.md §2): per level
// l = L_t exp(-s_x) + s_x + L_q exp(-s_q) + s_q with L_t the element-wise L1 (mean over batch and
// components) and L_q the L2 norm of the quaternion difference (mean over batch); learnable
// s_x = 0.0, s_q = -2.5 shared by the levels; total = 1.6 l3 + 0.8 l2 + 0.4 l1 + 0.2 l0.
#pragma once

#include <torch/torch.h>

#include <array>

namespace pcl_pwclo::nn {

struct PwcloOutput;

struct PwcloLossOptions {
  TORCH_ARG(double, s_x_init) = 0.0;
  TORCH_ARG(double, s_q_init) = -2.5;
  /// alpha per level l = 0..3 (output to coarsest).
  TORCH_ARG(std::vector<double>, level_weights) = std::vector<double>({0.2, 0.4, 0.8, 1.6});
};

struct LossTerms {
  torch::Tensor total;
  std::array<torch::Tensor, 4> level;  ///< l_l per level (undefined where the level is absent)
  std::array<torch::Tensor, 4> l_t, l_q;
};

struct PwcloLossImpl : torch::nn::Module {
  explicit PwcloLossImpl(const PwcloLossOptions& options = {});
  /// q_gt [B, 4] (w-first), t_gt [B, 3], the pose T_{PC2 <- PC1}.
  LossTerms forward(const PwcloOutput& out, const torch::Tensor& q_gt, const torch::Tensor& t_gt);
  /// Eq. 14 for one level.
  std::array<torch::Tensor, 3> levelLoss(const torch::Tensor& q, const torch::Tensor& t, const torch::Tensor& q_gt,
                                         const torch::Tensor& t_gt);

  PwcloLossOptions options;
  torch::Tensor s_x, s_q;
};
TORCH_MODULE(PwcloLoss);

}  // namespace pcl_pwclo::nn
