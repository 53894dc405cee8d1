// Data-parallel training over several processes with PyTorch's c10d (Gloo on the CPU, NCCL on
// the GPU when the libtorch has it): every rank trains on its own shard, gradients are averaged
// by an all-reduce after each backward pass, and rank 0's initial weights are broadcast.
//
// Rendezvous, as torch.distributed: RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT (a TCPStore on
// rank 0), or PWCLO_DIST_FILE=path (a FileStore, for processes on one machine).
#pragma once

#include <torch/torch.h>

#include <memory>

namespace pcl_pwclo {

class Distributed {
 public:
  /// world_size 1: every call is a no-op. Otherwise connects to the other ranks (blocking).
  Distributed(int rank, int world_size);
  ~Distributed();
  bool enabled() const { return world_size_ > 1; }
  /// Rank 0's parameters and buffers to every rank.
  void broadcastParameters(torch::nn::Module& module);
  /// Averages the gradients of every parameter over the ranks (one flat all-reduce).
  void allReduceGradients(torch::nn::Module& module);
  /// Sums `t` over the ranks, in place (synchronised BatchNorm, src/nn/sync_batchnorm.h).
  void allReduceSum(torch::Tensor& t);
  /// Waits for every rank.
  void barrier();
  /// True on every rank when `flag` is true on any (an all-reduce of one value; `flag` itself when
  /// not distributed). Lets all ranks stop at the same step.
  bool anyRank(bool flag);

  struct Impl;

 private:
  int rank_, world_size_;
  std::unique_ptr<Impl> impl_;
};

/// For its scope, every SharedMlp below `module` takes its training-mode BatchNorm statistics over
/// the ranks of `dist` (synchronised BatchNorm, src/nn/sync_batchnorm.h): W ranks of B pairs then
/// compute what one process computes on W B pairs. A no-op with one rank or `enabled` false.
class CrossRankBatchNorm {
 public:
  CrossRankBatchNorm(torch::nn::Module& module, Distributed& dist, bool enabled = true);
  ~CrossRankBatchNorm();
  CrossRankBatchNorm(const CrossRankBatchNorm&) = delete;
  CrossRankBatchNorm& operator=(const CrossRankBatchNorm&) = delete;

 private:
  torch::nn::Module& module_;
  bool enabled_;
};

}  // namespace pcl_pwclo
