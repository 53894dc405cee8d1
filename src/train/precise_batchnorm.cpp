#include "train/precise_batchnorm.h"

#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/progress.h"
#include "train/batch_tensors.h"

namespace pcl_pwclo {
namespace {

std::vector<torch::nn::BatchNorm1dImpl*> batchNorms(torch::nn::Module& module) {
  std::vector<torch::nn::BatchNorm1dImpl*> out;
  for (const auto& m : module.modules(/*include_self=*/true))
    if (auto* bn = dynamic_cast<torch::nn::BatchNorm1dImpl*>(m.get())) out.push_back(bn);
  return out;
}

}  // namespace

void recalibrateBatchNorm(nn::PwcloNet& net, const std::function<BatchTensors()>& next, std::size_t batches,
                          bool progress) {
  if (batches == 0) throw Error("precise BatchNorm needs at least one batch");
  const bool was_training = net->is_training();
  std::vector<torch::nn::BatchNorm1dImpl*> layers = batchNorms(*net);
  std::vector<c10::optional<double>> momentum;
  for (auto* bn : layers) {
    momentum.push_back(bn->options.momentum());
    bn->reset_running_stats();
    bn->options.momentum(c10::nullopt);  // running = the plain average of every batch so far
  }
  net->train();
  for (const auto& m : net->modules(/*include_self=*/true))
    if (dynamic_cast<torch::nn::DropoutImpl*>(m.get())) m->eval();
  {
    torch::NoGradGuard no_grad;
    Progress bar("precise BatchNorm", batches, "batches", progress);
    for (std::size_t k = 0; k < batches; ++k) {
      const BatchTensors t = next();
      net->forward(t.pc1, t.pc2);
      bar.advance();
    }
    bar.finish();
  }
  for (std::size_t i = 0; i < layers.size(); ++i) layers[i]->options.momentum(momentum[i]);
  net->train(was_training);
}

void recalibrateBatchNorm(nn::PwcloNet& net, const PairDataset& data, const PairLoaderOptions& loader,
                          std::size_t batches, const torch::Device& device, bool progress) {
  PairLoader source(data, loader);
  recalibrateBatchNorm(
      net, [&] { return toTensors(source.next(), device); }, batches, progress);
}

SavedBatchNormStats::SavedBatchNormStats(torch::nn::Module& module) : layers_(batchNorms(module)) {
  for (auto* bn : layers_) {
    mean_.push_back(bn->running_mean.clone());
    var_.push_back(bn->running_var.clone());
    count_.push_back(bn->num_batches_tracked.clone());
  }
}

void SavedBatchNormStats::restore() {
  torch::NoGradGuard no_grad;
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    layers_[i]->running_mean.copy_(mean_[i]);
    layers_[i]->running_var.copy_(var_[i]);
    layers_[i]->num_batches_tracked.copy_(count_[i]);
  }
}

}  // namespace pcl_pwclo
