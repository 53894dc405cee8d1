// Brute-force references of the point operations (nn/ops.h) for the tests: the same contracts,
// O(N M) time and memory, written the naive way (a full distance matrix for the farthest point
// sampling, a full sort for the k nearest neighbours).
#pragma once

#include <torch/torch.h>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace pcl_pwclo::test_util {

namespace detail {
inline torch::Tensor hostXyz(const torch::Tensor& t) {
  return t.detach().to(torch::kCPU, torch::kFloat).contiguous();
}
inline float dist2(const float* a, const float* b) {
  const float dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
  return dx * dx + dy * dy + dz * dz;
}
}  // namespace detail

inline torch::Tensor farthestPointSampleBruteForce(const torch::Tensor& xyz_in, int64_t npoint) {
  const auto xyz = detail::hostXyz(xyz_in);
  const int64_t B = xyz.size(0), N = xyz.size(1);
  auto out = torch::empty({B, npoint}, torch::kLong);
  for (int64_t b = 0; b < B; ++b) {
    const float* pb = xyz.data_ptr<float>() + b * N * 3;
    std::vector<float> D(N * N);  // the full matrix: the naive reference
    for (int64_t i = 0; i < N; ++i)
      for (int64_t j = 0; j < N; ++j) D[i * N + j] = detail::dist2(pb + 3 * i, pb + 3 * j);
    std::vector<int64_t> picked{0};
    while (static_cast<int64_t>(picked.size()) < npoint) {
      float bestd = -1.f;
      int64_t besti = 0;
      for (int64_t j = 0; j < N; ++j) {
        float d = 1e10f;
        for (int64_t s : picked) d = std::min(d, D[s * N + j]);
        if (d > bestd) bestd = d, besti = j;
      }
      picked.push_back(besti);
    }
    for (int64_t m = 0; m < npoint; ++m) out[b][m] = picked[m];
  }
  return out;
}

inline torch::Tensor knnBruteForce(const torch::Tensor& query_in, const torch::Tensor& reference_in, int64_t k,
                                   torch::Tensor* dist2_out = nullptr) {
  const auto query = detail::hostXyz(query_in);
  const auto ref = detail::hostXyz(reference_in);
  const int64_t B = query.size(0), M = query.size(1), N = ref.size(1);
  auto idx = torch::empty({B, M, k}, torch::kLong);
  auto dd = torch::empty({B, M, k}, torch::kFloat);
  for (int64_t b = 0; b < B; ++b)
    for (int64_t m = 0; m < M; ++m) {
      const float* q = query.data_ptr<float>() + (b * M + m) * 3;
      std::vector<std::pair<float, int64_t>> all(N);
      for (int64_t j = 0; j < N; ++j) all[j] = {detail::dist2(q, ref.data_ptr<float>() + (b * N + j) * 3), j};
      std::sort(all.begin(), all.end());
      for (int64_t j = 0; j < k; ++j) {
        idx[b][m][j] = all[j].second;
        dd[b][m][j] = all[j].first;
      }
    }
  if (dist2_out) *dist2_out = dd;
  return idx;
}

}  // namespace pcl_pwclo::test_util
