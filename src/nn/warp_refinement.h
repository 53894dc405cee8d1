// Pose warp-refinement (PWCLO-Net Sec. 3.5, Eqs. 9-13; docs/spec/network-spec.md §1.5), one
// module per level l = 2, 1, 0: warp PC1 by the coarse pose (Eq. 9), a residual attentive cost
// volume, set up-conv of the coarse embedding and mask, embedding refinement (Eq. 10), mask
// refinement (Eq. 11), a residual pose (dq, dt) (Eq. 12) and its composition with the coarse pose
// (Eq. 13).
#pragma once

#include <torch/torch.h>

#include "nn/cost_volume.h"
#include "nn/mlp.h"
#include "nn/pose_head.h"
#include "nn/set_upconv.h"
#include "nn/stage_times.h"
#include "pcl_pwclo/nn/config.h"

namespace pcl_pwclo::nn {

/// Eq. 9: p' = q [0, p] q^-1 + t for points [B, N, 3], q [B, 4], t [B, 3].
torch::Tensor warpPoints(const torch::Tensor& points, const torch::Tensor& q, const torch::Tensor& t);

/// One level's state passed to the next finer level.
struct LevelState {
  torch::Tensor xyz;        ///< PC1's un-warped points of the level [B, N, 3]
  torch::Tensor embedding;  ///< E^l [B, N, 64]
  torch::Tensor mask;       ///< M^l logits [B, N, 64] (undefined without mask)
  torch::Tensor q, t;       ///< pose of the level [B, 4], [B, 3]
};

struct WarpRefinementImpl : torch::nn::Module {
  /// `level` in {0, 1, 2}; `features` = C1 of that pyramid level.
  WarpRefinementImpl(const ModelConfig& config, int level, int64_t features);
  /// PC1 and PC2 points/features of level l, and the coarse level's state.
  LevelState forward(const torch::Tensor& xyz1, const torch::Tensor& f1, const torch::Tensor& xyz2,
                     const torch::Tensor& f2, const LevelState& coarse);

  ModelConfig config;
  int level;
  CostVolume cost_volume{nullptr};
  SetUpConv upconv_embedding{nullptr}, upconv_mask{nullptr};
  SharedMlp embedding{nullptr};  ///< Eq. 10 (l*_costvolume_predict)
  SharedMlp mask{nullptr};       ///< Eq. 11 (l*_w_predict); absent at l0 in release mode
  PoseHead pose_head{nullptr};   ///< Eq. 12
  StageTimes* profile = nullptr;
};
TORCH_MODULE(WarpRefinement);

}  // namespace pcl_pwclo::nn
