// Pose head (PWCLO-Net Sec. 3.4, Eq. 8; docs/spec/network-spec.md §1.4 steps 3-6): pooled
// embedding -> FC 64 -> 256, two independent dropouts (0.5, train mode only), q = FC 256 -> 4
// normalised, t = FC 256 -> 3. No nonlinearity between the pooled vector and the outputs; no
// BatchNorm.
#pragma once

#include <torch/torch.h>

#include "nn/quaternion.h"  // normalizeQuat

namespace pcl_pwclo::nn {

struct PoseHeadOptions {
  TORCH_ARG(int64_t, in_channels) = 64;
  TORCH_ARG(int64_t, hidden) = 256;
  TORCH_ARG(double, dropout) = 0.5;
};

struct PoseHeadImpl : torch::nn::Module {
  explicit PoseHeadImpl(const PoseHeadOptions& options = {});
  /// embedding [B, N, C], mask logits [B, N, C] (undefined: uniform) -> (q [B, 4] unit w-first, t [B, 3]).
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& embedding, const torch::Tensor& mask_logits);

  PoseHeadOptions options;
  torch::nn::Linear fc{nullptr};  ///< l*_big
  torch::nn::Dropout dropout_q{nullptr}, dropout_t{nullptr};
  torch::nn::Linear q_head{nullptr};  ///< l*_q_det
  torch::nn::Linear t_head{nullptr};  ///< l*_t_det
};
TORCH_MODULE(PoseHead);

}  // namespace pcl_pwclo::nn
