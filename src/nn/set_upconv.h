// Set up-conv (PWCLO-Net Sec. 3.5, following FlowNet3D; docs/spec/network-spec.md §1.5 step 3):
// each fine point takes its K = 8 nearest coarse points, runs MLP1 on [f_coarse_k, x_k - x_i],
// max-pools, concatenates its own pyramid feature and runs MLP2. Used for the embedding E and
// (as logits) the mask M.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "nn/mlp.h"

namespace pcl_pwclo::nn {

struct SetUpConvOptions {
  SetUpConvOptions(int64_t coarse_features, int64_t fine_features)
      : coarse_features_(coarse_features), fine_features_(fine_features) {}
  TORCH_ARG(int64_t, coarse_features);  ///< 64 (E or M of the coarser level)
  TORCH_ARG(int64_t, fine_features);    ///< C1 of the fine level's pyramid feature
  TORCH_ARG(int64_t, k) = 8;
  TORCH_ARG(std::vector<int>, mlp1) = std::vector<int>({128, 64});
  TORCH_ARG(std::vector<int>, mlp2) = std::vector<int>({64});
  TORCH_ARG(double, bn_eps) = 1e-3;
  TORCH_ARG(double, bn_momentum) = 0.5;
};

struct SetUpConvImpl : torch::nn::Module {
  explicit SetUpConvImpl(const SetUpConvOptions& options);
  /// fine_xyz [B, N, 3], coarse_xyz [B, M, 3] (both un-warped), coarse_features [B, M, C],
  /// fine_features [B, N, C1]; `idx` [B, N, k] reuses a grouping (the E and M up-convs share it).
  torch::Tensor forward(const torch::Tensor& fine_xyz, const torch::Tensor& coarse_xyz,
                        const torch::Tensor& coarse_features, const torch::Tensor& fine_features,
                        torch::Tensor idx = {});

  SetUpConvOptions options;
  SharedMlp mlp1{nullptr}, mlp2{nullptr};
};
TORCH_MODULE(SetUpConv);

}  // namespace pcl_pwclo::nn
