#include "train/weight_averaging.h"

#include "nn/interop.h"
#include "nn/weights_io.h"
#include "pcl_pwclo/train/trainer.h"
#include "pcl_pwclo/util/error.h"
#include "train/precise_batchnorm.h"

namespace pcl_pwclo {

nn::PwcloNet averageWeights(const std::vector<std::string>& model_paths) {
  if (model_paths.empty()) throw Error("weight averaging needs at least one model");
  nn::PwcloNet sum = nn::loadWeights(model_paths.front());
  const std::string config = sum->config.serialize();
  torch::NoGradGuard no_grad;
  auto sum_params = sum->named_parameters(true);
  auto sum_buffers = sum->named_buffers(true);
  for (std::size_t i = 1; i < model_paths.size(); ++i) {
    const nn::PwcloNet m = nn::loadWeights(model_paths[i]);
    if (m->config.serialize() != config) {
      throw Error(model_paths[i] + ": its network config differs from " + model_paths.front() +
                  "'s; only models of one training run can be averaged");
    }
    for (const auto& p : m->named_parameters(true)) sum_params[p.key()].add_(p.value());
    for (const auto& b : m->named_buffers(true)) sum_buffers[b.key()].add_(b.value());
  }
  const double n = double(model_paths.size());
  for (auto& p : sum_params) p.value().div_(n);
  for (auto& b : sum_buffers) {
    // num_batches_tracked is an integer count: the mean, rounded down.
    if (b.value().is_floating_point())
      b.value().div_(n);
    else
      b.value().div_(std::int64_t(n), "floor");
  }
  return sum;
}

void averageModels(const std::vector<std::string>& model_paths, const std::string& out_path, const TrainOptions& o,
                   std::size_t bn_batches) {
  if (o.threads > 0) torch::set_num_threads(o.threads);
  const torch::Device device = nn::parseDevice(o.device);
  nn::PwcloNet net = averageWeights(model_paths);
  // --level-ground-cut stamps the cut into the average (models trained before the config recorded it).
  if (o.preprocess.level_ground_cut) net->config.level_ground_cut = true;
  net->to(device);
  if (bn_batches > 0) {
    PreprocessOptions pre = o.preprocess;
    pre.num_points = net->config.num_points;
    pre.level_ground_cut = net->config.levelGroundCutFor(pre.level_ground_cut);
    const PairDataset data(o.dataset_root, o.train_sequences, pre, o.augmentation);
    recalibrateBatchNorm(net, data, trainingLoaderOptions(o), bn_batches, device, o.progress);
  }
  net->eval();
  nn::saveWeights(net, out_path);
}

}  // namespace pcl_pwclo
