// Attentive cost volume (PWCLO-Net Sec. 3.3, Eqs. 2-5; docs/spec/network-spec.md §1.3), from
// HALFlow: stage 1, point-to-patch: each PC1 point p_i attends over its K_q nearest PC2 points
// (Eqs. 2-3); stage 2, patch-to-patch: each p_i attends over the stage-1 embeddings of its K
// nearest PC1 points (Eqs. 4-5). Attention softmaxes run over the neighbour axis, per channel.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "nn/mlp.h"

namespace pcl_pwclo::nn {

struct CostVolumeOptions {
  explicit CostVolumeOptions(int64_t features) : features_(features) {}
  TORCH_ARG(int64_t, features);  ///< C1 = C2, the pyramid feature width of the level
  TORCH_ARG(int64_t, kq) = 6;    ///< neighbours in PC2 (32 for the initial cost volume)
  TORCH_ARG(int64_t, k) = 4;     ///< neighbours within PC1
  TORCH_ARG(std::vector<int>, mlp1) = std::vector<int>({128, 64, 64});
  TORCH_ARG(std::vector<int>, mlp2) = std::vector<int>({128, 64});
  TORCH_ARG(double, bn_eps) = 1e-3;
  TORCH_ARG(double, bn_momentum) = 0.5;
};

struct CostVolumeImpl : torch::nn::Module {
  explicit CostVolumeImpl(const CostVolumeOptions& options);
  /// xyz1 [B, N, 3] (warped) PC1 points, f1 [B, N, C] their features; xyz2, f2 PC2's.
  /// Returns the embedding [B, N, mlp2.back()].
  torch::Tensor forward(const torch::Tensor& xyz1, const torch::Tensor& f1, const torch::Tensor& xyz2,
                        const torch::Tensor& f2);

  CostVolumeOptions options;
  SharedMlp matching_mlp{nullptr};   ///< Eq. 2: fe = MLP([g, f_i, f2_k])        (CV_0..2)
  SharedMlp geometry_pc2{nullptr};   ///< u = FC(g)                               (CV_xyz)
  SharedMlp attention_pc2{nullptr};  ///< Eq. 3: logits = MLP([u, fe])            (sum_CV)
  SharedMlp geometry_pc1{nullptr};   ///< v = FC(g')                              (sum_xyz_encoding)
  SharedMlp attention_pc1{nullptr};  ///< Eq. 5: logits = MLP([v, f_i, pe_m])     (sum_cost_volume)
};
TORCH_MODULE(CostVolume);

}  // namespace pcl_pwclo::nn
