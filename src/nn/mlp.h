// Shared MLPs of PWCLO-Net (docs/spec/network-spec.md §1.1): a stack of 1x1 convolutions
// (linear layers on the channel axis) each followed by BatchNorm (eps 1e-3) and ReLU;
// Xavier-uniform weights, zero biases.
//
// The first layer of every MLP over a per-neighbour concatenation (Eqs. 1, 2, 3, 5 and the set
// up-conv) takes its input as named parts instead of a concatenated tensor. Two exact forms:
// - plain: the parts are materialised per (point, neighbour) pair, concatenated, multiplied;
// - split: W [a; b; c] = W_a a + W_b b + W_c c, so per-point parts are multiplied once per point
//   and gathered, not once per pair (and an offset x_k - x_i splits into W x_k - W x_i).
// At inference (eval mode) BatchNorm folds into the weights. Both speed-ups are switchable and a
// test checks they give the plain outputs to float tolerance.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "nn/sync_batchnorm.h"

namespace pcl_pwclo::nn {

/// One part of a per-pair MLP input [B, M, K, c] (M centres, K neighbours each).
struct PairPart {
  enum class Kind {
    Pair,    ///< [B, M, K, c] already per pair
    Centre,  ///< [B, M, c], the same for every neighbour of a centre
    Source,  ///< [B, N, c] of the neighbour cloud, taken at the group indices
    Offset,  ///< source xyz [B, N, 3] at the group indices minus centre xyz [B, M, 3]
  };
  Kind kind;
  torch::Tensor a;  ///< the tensor (Offset: the source xyz)
  torch::Tensor b;  ///< Offset only: the centre xyz
  int64_t channels() const { return a.size(-1); }
  static PairPart pair(torch::Tensor t) { return {Kind::Pair, std::move(t), {}}; }
  static PairPart centre(torch::Tensor t) { return {Kind::Centre, std::move(t), {}}; }
  static PairPart source(torch::Tensor t) { return {Kind::Source, std::move(t), {}}; }
  static PairPart offset(torch::Tensor src_xyz, torch::Tensor ctr_xyz) {
    return {Kind::Offset, std::move(src_xyz), std::move(ctr_xyz)};
  }
};

struct SharedMlpOptions {
  SharedMlpOptions(int64_t in, std::vector<int> widths) : in_channels_(in), widths_(std::move(widths)) {}
  TORCH_ARG(int64_t, in_channels);
  TORCH_ARG(std::vector<int>, widths);
  TORCH_ARG(double, bn_eps) = 1e-3;
  TORCH_ARG(double, bn_momentum) = 0.5;
};

/// conv 1x1 + BN + ReLU per width (docs/spec/network-spec.md §1.1).
/// Submodules: fc0, bn0, fc1, bn1, ...
struct SharedMlpImpl : torch::nn::Module {
  explicit SharedMlpImpl(const SharedMlpOptions& options);

  /// x [..., in] -> [..., widths.back()].
  torch::Tensor forward(const torch::Tensor& x);
  /// The per-pair input given as parts (channel order = part order); idx [B, M, K] groups the
  /// Source / Offset parts. Returns [B, M, K, widths.back()].
  torch::Tensor forward(const std::vector<PairPart>& parts, const torch::Tensor& idx);

  int64_t outChannels() const { return options.widths().back(); }

  SharedMlpOptions options;
  std::vector<torch::nn::Linear> fc;
  std::vector<torch::nn::BatchNorm1d> bn;
  bool split_first_layer = true;  ///< the split form of the first layer (exact algebra)
  bool fold_batchnorm = true;     ///< fold BN into the weights in eval mode (exact algebra)
  /// Data-parallel training: when set, training-mode BatchNorm uses every rank's rows
  /// (src/nn/sync_batchnorm.h); empty: this process's batch alone.
  CrossRankSum cross_rank_sum;

 private:
  void layerWeights(size_t i, torch::Tensor& w, torch::Tensor& b) const;
  torch::Tensor finish(size_t i, torch::Tensor y);
  torch::Tensor rest(torch::Tensor h);
  /// forward(parts, idx) with the split first layer; w, b the first layer's (folded) weights.
  torch::Tensor splitForward(const std::vector<PairPart>& parts, const torch::Tensor& idx, const torch::Tensor& w,
                             const torch::Tensor& b);
};
TORCH_MODULE(SharedMlp);

/// Floating-point operations (2 per multiply-add) of the linear layers run so far, process-wide;
/// for the benchmark's FLOP rate. Reset with resetFlopCount().
int64_t flopCount();
void resetFlopCount();
void addFlops(int64_t flops);

/// Xavier-uniform weights and zero biases for every Linear below `module`
/// (docs/spec/network-spec.md §1.1).
void initXavier(torch::nn::Module& module);

/// Sets the speed-up switches of every SharedMlp below `module`.
void setFastPaths(torch::nn::Module& module, bool split_first_layer, bool fold_batchnorm);

/// Sets (or, with an empty `sum`, clears) the cross-rank sum of every SharedMlp below `module`:
/// synchronised BatchNorm for data-parallel training (src/nn/sync_batchnorm.h).
void setCrossRankSum(torch::nn::Module& module, const CrossRankSum& sum);

/// Sets the momentum of every BatchNorm below `module` (torch momentum = 1 - TF decay,
/// docs/spec/network-spec.md §3.6).
void setBatchNormMomentum(torch::nn::Module& module, double momentum);

}  // namespace pcl_pwclo::nn
