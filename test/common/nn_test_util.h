// Inputs shared by the network's test suites (test/nn): a random cloud shaped like a LiDAR scan's
// extent (10 m horizontally, 1 m vertically), reproducible from its seed.
#pragma once

#include <torch/torch.h>

namespace pcl_pwclo::test_util {

/// [B, N, 3] float points, N(0, 1) scaled by (10, 10, 1) m, after torch::manual_seed(seed).
inline torch::Tensor cloud(int64_t B, int64_t N, int seed) {
  torch::manual_seed(seed);
  return torch::randn({B, N, 3}) * torch::tensor({10.f, 10.f, 1.f});
}

}  // namespace pcl_pwclo::test_util
