// The siamese point feature pyramid (PWCLO-Net Sec. 3.2, Fig. 2; docs/spec/network-spec.md §1.2):
// four set-conv levels l0..l3, each farthest-point-samples its level's points from the level
// below and pools the features of their k nearest neighbours. PC1 and PC2 go through the same
// weights one cloud at a time (separate BatchNorm statistics per pass, docs/spec/network-spec.md §1.1).
#pragma once

#include <torch/torch.h>

#include <array>

#include "nn/set_conv.h"
#include "pcl_pwclo/nn/config.h"

namespace pcl_pwclo::nn {

/// One cloud through the feature pyramid: levels l0..l3.
struct Pyramid {
  std::array<torch::Tensor, 4> xyz;       ///< [B, n_l, 3]
  std::array<torch::Tensor, 4> features;  ///< [B, n_l, C_l]
  /// Level l's FPS indices into level l-1 (l0's into the input cloud) [B, n_l]; E^3 reuses l3's.
  std::array<torch::Tensor, 4> centre_idx;
  torch::Tensor l3_group_idx;  ///< l3's kNN grouping in l2
};

/// The pyramid's four set-conv levels for `config` (l0 reads xyz only), built in the order l0..l3
/// (the order of their random initialisation). The network registers them as set_conv_l0..3.
std::array<SetConv, 4> makePyramidLevels(const ModelConfig& config);

/// One cloud xyz [B, N, 3] through the levels (module holders: copies share the modules).
Pyramid encodePyramid(std::array<SetConv, 4> levels, const torch::Tensor& xyz);

/// A per-point value of the input cloud [B, N] carried to every pyramid level by the FPS indices
/// (level l: [B, n_l]), e.g. pwclo_synth's moving-object labels for the mask supervision.
std::array<torch::Tensor, 4> carryToLevels(const Pyramid& pyramid, const torch::Tensor& per_point);

}  // namespace pcl_pwclo::nn
