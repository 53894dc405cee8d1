// Embedding mask (PWCLO-Net Sec. 3.4, Eqs. 6-7): per-point mask logits M from [F1, E] by a shared
// MLP (Eq. 6; docs/spec/network-spec.md §1.4 "flow_predictor"), and the mask-weighted pooling of
// the embedding: W = softmax of M over the points, per channel; s = sum_i W_i * E_i (Eq. 7).
#pragma once

#include <torch/torch.h>

namespace pwclo::nn {

/// Eq. 7: embedding E [B, N, C], mask logits M [B, N, C] -> pooled [B, C]. An undefined mask
/// (the "no mask" ablation of Table 3) pools with uniform weights.
torch::Tensor embeddingMaskPool(const torch::Tensor& embedding, const torch::Tensor& mask_logits);

}  // namespace pwclo::nn
