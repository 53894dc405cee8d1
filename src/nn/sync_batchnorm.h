// Synchronised BatchNorm for data-parallel training (not in the paper, which trains one process
// on batches of 8): in training mode the statistics are those of the global batch, every rank's
// rows together, so that W ranks of B pairs each compute what one process computes on W B pairs:
// the same outputs, gradients and running statistics, to float tolerance (the role of PyTorch's
// torch.nn.SyncBatchNorm, whose kernels libtorch 1.13 has for CUDA only).
//
// Forward: each rank's per-channel mean and variance (torch::var_mean), shifted by the layer's
// running mean (the same on every rank) and summed over the ranks in one all-reduce of 2 C + 1
// values in double; the normalisation itself is libtorch's fused batch_norm with those statistics.
// Backward: libtorch's batch_norm backward with the statistics held fixed gives dx's direct part
// and the per-channel sums of g and g x_hat; one all-reduce of those 2 C sums gives the part that
// flows through the statistics: dx = gamma / sigma (g - sum(g) / n - x_hat sum(g x_hat) / n).
#pragma once

#include <torch/torch.h>

#include <functional>

namespace pcl_pwclo::nn {

/// Sums a tensor in place over the data-parallel ranks (e.g. `Distributed::allReduceSum`). Every
/// rank must call it the same number of times in the same order.
using CrossRankSum = std::function<void(torch::Tensor&)>;

/// Training-mode BatchNorm of x [rows, C] with the statistics of every rank's rows; updates `bn`'s
/// running mean and (unbiased) variance as torch::nn::BatchNorm1d does with its momentum. `sum`
/// must outlive the backward pass.
torch::Tensor syncBatchNorm(const torch::Tensor& x, torch::nn::BatchNorm1dImpl& bn, const CrossRankSum& sum);

}  // namespace pcl_pwclo::nn
