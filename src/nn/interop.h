// Conversions between pcl_pwclo's plain types and libtorch's, shared by inference and training.
#pragma once

#include <torch/torch.h>

#include <string>

#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo::nn {

/// "cpu", "cuda" or "cuda:N" as a torch::Device; throws pcl_pwclo::Error for an unknown name or a CUDA
/// request where libtorch has no CUDA or no device is visible.
torch::Device parseDevice(const std::string& name);

/// Row `b` of a pose batch q [B, 4] (w-first, normalised here) and t [B, 3] as a 4x4 transform.
SE3 poseFromTensors(const torch::Tensor& q, const torch::Tensor& t, std::int64_t b = 0);

}  // namespace pcl_pwclo::nn
