// Set conv (PWCLO-Net Sec. 3.2, Eq. 1): farthest point sampling of centres, kNN grouping, a shared
// MLP on each neighbour's [x_k - x_i, f_k, f_i^c], max-pooling over the K neighbours.
// Inputs per mode (docs/spec/network-spec.md, preface and §1.0): paper [offset, f_k, f_i^c];
// paper-no-centre [offset, f_k]; release [offset, x_k] (the released code drops the features).
// Without features: offset alone.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "nn/mlp.h"
#include "pcl_pwclo/nn/config.h"

namespace pcl_pwclo::nn {

struct SetConvOptions {
  SetConvOptions(int64_t npoint, int64_t k, int64_t in_features, std::vector<int> mlp)
      : npoint_(npoint), k_(k), in_features_(in_features), mlp_(std::move(mlp)) {}
  TORCH_ARG(int64_t, npoint) = 2048;
  TORCH_ARG(int64_t, k) = 32;
  TORCH_ARG(int64_t, in_features) = 0;  ///< C of the level below (0: raw points)
  TORCH_ARG(std::vector<int>, mlp) = std::vector<int>({8, 8, 16});
  TORCH_ARG(Mode, mode) = Mode::Paper;
  TORCH_ARG(double, bn_eps) = 1e-3;
  TORCH_ARG(double, bn_momentum) = 0.5;
};

/// Result of a set conv: the sampled centres, their features, and the sampling indices.
struct SetConvOutput {
  torch::Tensor xyz;         ///< [B, M, 3]
  torch::Tensor features;    ///< [B, M, C_out]
  torch::Tensor centre_idx;  ///< [B, M] indices into the input cloud
  torch::Tensor group_idx;   ///< [B, M, K] the kNN grouping (E^3 reuses l3's)
};

struct SetConvImpl : torch::nn::Module {
  explicit SetConvImpl(const SetConvOptions& options);
  /// xyz [B, N, 3], features [B, N, C] (undefined for raw points). `centre_idx` [B, M] reuses a
  /// sampling (E^3 shares the 64 centres of the pyramid's l3); `group_idx` [B, M, K] a grouping.
  SetConvOutput forward(const torch::Tensor& xyz, const torch::Tensor& features, torch::Tensor centre_idx = {},
                        torch::Tensor group_idx = {});
  int64_t inChannels() const;

  SetConvOptions options;
  SharedMlp mlp{nullptr};
};
TORCH_MODULE(SetConv);

}  // namespace pcl_pwclo::nn
