// The hierarchical embedding mask (PWCLO-Net Sec. 3.4-3.5; docs/spec/network-spec.md §1.4-1.5),
// every equation of it in one place:
//   Eq. 6   the coarse mask at l3: M^3 = MLP([F1^3, E^3])                       initialMask
//   Eq. 7   the mask-weighted pooling of the embedding: W = softmax over the points of M, per
//           channel; s = sum_i W_i * E_i                                         embeddingMaskPool
//   Eq. 11  the mask refined at l = 2, 1, 0 from the up-convolved coarser mask:
//           M^l = MLP([up(M^{l+1}), E^l, F1^l])                                 refineMask
// and Table 3's "independent masks" ablation, M^l = MLP([E^l, F1^l])           independentMask.
// The MLPs are modules of their levels (PwcloNetImpl::mask_l3, WarpRefinementImpl::mask); the pose
// from the pooled embedding (Eq. 8) is nn/pose_head.h, the embedding refinement (Eq. 10) and the
// up-convolution nn/warp_refinement.h.
#pragma once

#include <torch/torch.h>

#include "nn/mlp.h"

namespace pcl_pwclo::nn {

/// Eq. 6: mask logits [B, N, C] from PC1's features F1 [B, N, C1] and the embedding E [B, N, C].
torch::Tensor initialMask(SharedMlp mlp, const torch::Tensor& f1, const torch::Tensor& embedding);

/// Eq. 7: embedding E [B, N, C], mask logits M [B, N, C] -> pooled [B, C]. An undefined mask
/// (the "no mask" ablation of Table 3) pools with uniform weights.
torch::Tensor embeddingMaskPool(const torch::Tensor& embedding, const torch::Tensor& mask_logits);

/// Eq. 11: the refined mask logits from the up-convolved coarse mask up(M^{l+1}) [B, N, C], the
/// level's embedding E^l and features F1^l. An empty `mlp` (the release has none at l0) passes
/// up(M^{l+1}) through.
torch::Tensor refineMask(SharedMlp mlp, const torch::Tensor& up_mask, const torch::Tensor& embedding,
                         const torch::Tensor& f1);

/// Table 3, "independent masks": each level's mask from its own embedding and features alone.
torch::Tensor independentMask(SharedMlp mlp, const torch::Tensor& embedding, const torch::Tensor& f1);

}  // namespace pcl_pwclo::nn
