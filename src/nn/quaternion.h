// Quaternion operations on tensors, w-first [w, x, y, z], Hamilton product (README,
// "Conventions"), batched over the leading axes: the algebra of the pose head's q (Eq. 8), the
// warp (Eq. 9) and the composition of poses (Eq. 13), as the released code computes them
// (docs/spec/network-spec.md §1.4 step 5, §1.5).
#pragma once

#include <torch/torch.h>

namespace pcl_pwclo::nn {

/// Hamilton product a * b of w-first quaternions [..., 4].
torch::Tensor quatMultiply(const torch::Tensor& a, const torch::Tensor& b);
/// conj(q) / (|q|^2 + 1e-10) (the released code's inv_q).
torch::Tensor quatInverse(const torch::Tensor& q);
/// Rotates points [B, N, 3] by q [B, 4]: the vector part of q [0, p] q^-1.
torch::Tensor quatRotate(const torch::Tensor& q, const torch::Tensor& points);
/// q / (sqrt(sum q^2 + 1e-10) + 1e-10), as the released code (docs/spec/network-spec.md §1.4 step 5).
torch::Tensor normalizeQuat(const torch::Tensor& q);

}  // namespace pcl_pwclo::nn
