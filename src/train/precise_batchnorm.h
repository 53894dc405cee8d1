// Precise BatchNorm statistics (Wu & Johnson, "Rethinking 'Batch' in BatchNorm", 2021, §3):
// re-estimates every BatchNorm's running mean and variance as the plain average over many
// training batches, instead of the exponential average that training leaves behind.
//
// PWCLO-Net needs it after weight averaging (weight_averaging.h): the mean of several models'
// weights has no running statistics of its own. It also replaces what the paper's schedule
// leaves (docs/spec/network-spec.md §3.6: TensorFlow's decay 0.5 for the first 200,000 samples,
// 0.99 only after about 1.2 M, so a model saved early carries the statistics of its last one or two
// batches). Training never reads the running statistics (train mode uses each batch's own), so
// recalibrating them changes no gradient.
#pragma once

#include <torch/torch.h>

#include <cstddef>
#include <functional>
#include <vector>

#include "nn/pwclo_net.h"
#include "pcl_pwclo/dataset/pair_dataset.h"
#include "pcl_pwclo/dataset/pair_loader.h"
#include "train/batch_tensors.h"

namespace pcl_pwclo {

/// Replaces the running statistics of every BatchNorm in `net` by their average over `batches`
/// batches that `next` gives. Forward passes only, in training mode (each batch's own statistics)
/// with Dropout off as in inference, so that the finer levels see the warps that inference gives
/// them; no random number is drawn. Leaves `net` in the mode it was in.
void recalibrateBatchNorm(nn::PwcloNet& net, const std::function<BatchTensors()>& next, std::size_t batches,
                          bool progress);

/// The same over batches of `data` drawn by a PairLoader with `loader` options (the training
/// options: the statistics should be those of the distribution the weights were trained on).
void recalibrateBatchNorm(nn::PwcloNet& net, const PairDataset& data, const PairLoaderOptions& loader,
                          std::size_t batches, const torch::Device& device, bool progress);

/// A copy of every BatchNorm's running statistics, to put back after a recalibration so that a
/// checkpoint keeps the training run's own state (an exact --resume).
class SavedBatchNormStats {
 public:
  explicit SavedBatchNormStats(torch::nn::Module& module);
  void restore();

 private:
  std::vector<torch::nn::BatchNorm1dImpl*> layers_;
  std::vector<torch::Tensor> mean_, var_, count_;
};

}  // namespace pcl_pwclo
