// PWCLO-Net (Wang et al., "PWCLO-Net: Deep LiDAR Odometry in 3D Point Clouds Using Hierarchical
// Embedding Mask Optimization", CVPR 2021), Fig. 2: siamese point feature pyramid (Sec. 3.2),
// initial attentive cost volume (Sec. 3.3), embedding mask and coarse pose at l3 (Sec. 3.4), pose
// warp-refinement at l2, l1, l0 (Sec. 3.5). PC1 = source (scan j), PC2 = target (scan j-1); the
// pose (q, t) warps PC1 into PC2's frame: p' = q p q^-1 + t.
#pragma once

#include <torch/torch.h>

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "nn/cost_volume.h"
#include "nn/loss.h"
#include "nn/mlp.h"
#include "nn/pose_head.h"
#include "nn/pyramid.h"
#include "nn/set_conv.h"
#include "nn/warp_refinement.h"
#include "pcl_pwclo/nn/config.h"

namespace pcl_pwclo::nn {

/// The network's outputs, indexed by level (0 = the output level, 3 = the coarse level).
struct PwcloOutput {
  std::array<LevelState, 4> levels;                              ///< without warp-refinement only levels[3] is set
  int finest() const;                                            ///< index of the finest level that is set
  const torch::Tensor& q() const { return levels[finest()].q; }  ///< the prediction [B, 4]
  const torch::Tensor& t() const { return levels[finest()].t; }  ///< [B, 3]
};

struct PwcloNetImpl : torch::nn::Module {
  explicit PwcloNetImpl(const ModelConfig& config = {});

  /// The siamese encoder: one cloud [B, N, 3] at a time (separate BN statistics per pass,
  /// docs/spec/network-spec.md §1.1).
  Pyramid encode(const torch::Tensor& xyz);
  /// Cost volumes, masks and poses from the two pyramids (PC1 = source, PC2 = target).
  PwcloOutput forward(const Pyramid& pc1, const Pyramid& pc2);
  /// encode(pc1), encode(pc2), forward.
  PwcloOutput forward(const torch::Tensor& pc1, const torch::Tensor& pc2);

  /// Trainable parameters per module ("set_conv_l0", ..., "refine_l2.cost_volume", "loss").
  std::vector<std::pair<std::string, int64_t>> parameterCounts() const;
  int64_t numParameters() const;

  ModelConfig config;
  std::array<SetConv, 4> set_conv{SetConv{nullptr}, SetConv{nullptr}, SetConv{nullptr}, SetConv{nullptr}};
  CostVolume cost_volume_initial{nullptr};  ///< flow_embedding_2 (dead in release mode)
  SetConv set_conv_embedding_l3{nullptr};   ///< layer3_flow: E^3 from the initial embedding
  SharedMlp mask_l3{nullptr};               ///< Eq. 6: M^3 = MLP([F1^3, E^3])
  PoseHead pose_head_l3{nullptr};           ///< Eqs. 7-8
  std::array<WarpRefinement, 3> refine{WarpRefinement{nullptr}, WarpRefinement{nullptr}, WarpRefinement{nullptr}};
  PwcloLoss loss{nullptr};  ///< the learnable s_x, s_q of Eq. 15
  /// When set, encode() and forward() add their stage times here (benchmarks).
  void setProfile(StageTimes* times);
  StageTimes* profile = nullptr;
};
TORCH_MODULE(PwcloNet);

}  // namespace pcl_pwclo::nn
