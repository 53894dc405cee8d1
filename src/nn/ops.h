// Point operations of PWCLO-Net (Sec. 3.2; docs/spec/network-spec.md §1.6): farthest point
// sampling, k nearest neighbours, gather and group, batched on [B, N, 3] float tensors. The CPU
// kernels run in parallel over batch and points with O(N K) memory (a KD-tree per cloud, never an
// N x M distance matrix); CUDA tensors go through the same kernels on the host and come back on
// their device.
#pragma once

#include <torch/torch.h>

namespace pcl_pwclo::nn {

/// Farthest point sampling of `npoint` indices per batch from xyz [B, N, 3], starting at index 0:
/// exactly the picks of the naive O(N M) algorithm (ties to the lower index). Returns int64 [B, M].
/// Clouds of at least kFpsBucketedFrom points go through spatial buckets (a bucket the new pick
/// cannot change is skipped), smaller ones through the dense O(N M) kernel; both give these picks.
torch::Tensor farthestPointSample(const torch::Tensor& xyz, int64_t npoint);
constexpr int64_t kFpsBucketedFrom = 1024;
/// The dense kernel alone (every pick visits every point), for the benchmark's comparison.
torch::Tensor farthestPointSampleDense(const torch::Tensor& xyz, int64_t npoint);

/// The k nearest `reference` points [B, N, 3] of every `query` point [B, M, 3], by squared
/// Euclidean distance computed as dx*dx + dy*dy + dz*dz in float; ordered by (distance, index), so
/// ties go to the lower index. Returns int64 indices [B, M, k]; `dist2` (optional) receives the
/// squared distances [B, M, k]. Throws pcl_pwclo::Error if k > N.
torch::Tensor knn(const torch::Tensor& query, const torch::Tensor& reference, int64_t k,
                  torch::Tensor* dist2 = nullptr);

/// points [B, N, C] at idx [B, M] -> [B, M, C] (differentiable in points).
torch::Tensor gatherPoints(const torch::Tensor& points, const torch::Tensor& idx);

/// points [B, N, C] at idx [B, M, K] -> [B, M, K, C] (differentiable in points).
torch::Tensor groupPoints(const torch::Tensor& points, const torch::Tensor& idx);

}  // namespace pcl_pwclo::nn
