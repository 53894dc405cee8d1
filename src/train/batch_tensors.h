// A batch of training pairs as the network's input tensors and ground truth.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "pcl_pwclo/dataset/pair_dataset.h"

namespace pcl_pwclo {

/// [B, N, 3] float tensors and the [B, 4] / [B, 3] ground truth of a batch.
struct BatchTensors {
  torch::Tensor pc1, pc2, q_gt, t_gt;
  torch::Tensor moving1;  ///< [B, N] PairSample::moving1 (undefined when the samples carry none)
};

/// Copies `batch` (every sample with the same N) into tensors on `device`.
BatchTensors toTensors(const std::vector<PairSample>& batch, const torch::Device& device);

}  // namespace pcl_pwclo
