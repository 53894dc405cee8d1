// The fused kernels of the set convolutions, the attentive cost volume and the embedding mask
// (Secs. 3.2-3.5 of the paper): one pass over CPU float tensors in inference (NoGradGuard), the
// composed torch ops they replace otherwise (grad mode, CUDA, other types), with the same values.
// maxOverNeighbours also has a one-pass autograd function of its own for CPU training.
#pragma once

#include <torch/torch.h>

namespace pcl_pwclo::nn {

/// Fused inference kernels (no autograd; CPU float; used in eval mode under NoGradGuard, where
/// they give the same values as the composed torch ops they replace):
/// relu(source[idx] + centre + pair [+ pair_scale * pair_weight]): source [B, N, C], idx [B, M, K],
/// centre [B, M, C] or [1, 1, C], pair [B, M, K, C] or undefined, and optionally an outer product
/// pair_scale [B, M, K, 1] x pair_weight [C] (a one-channel pair part's product, formed on the fly)
/// -> [B, M, K, C].
torch::Tensor gatherAddRelu(const torch::Tensor& source, const torch::Tensor& idx, const torch::Tensor& centre,
                            const torch::Tensor& pair, const torch::Tensor& pair_scale = {},
                            const torch::Tensor& pair_weight = {});
/// max over the K axis of [B, M, K, C] -> [B, M, C].
torch::Tensor maxOverNeighbours(const torch::Tensor& x);
/// sum_k softmax_k(logits)[b, m, k, c] * values[b, m, k, c]; values either [B, M, K, C], or
/// [B, N, C] gathered at idx [B, M, K]. -> [B, M, C] (Eqs. 3 and 5).
torch::Tensor attentionPool(const torch::Tensor& logits, const torch::Tensor& values, const torch::Tensor& idx = {});

}  // namespace pcl_pwclo::nn
