// pwclo_swa: Stochastic Weight Averaging of models saved along one pwclo_train run, with precise
// BatchNorm statistics (src/train/weight_averaging.h, precise_batchnorm.h).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "pcl_pwclo/metrics/input.h"
#include "pcl_pwclo/train/trainer.h"
#include "pcl_pwclo/util/error.h"
#include "tools/net/augmentation_flags.h"
#include "tools/tool_main.h"

int main(int argc, char** argv) {
  CLI::App app{
      "pwclo_swa - average the weights of models saved along one training run (Stochastic Weight\n"
      "Averaging, Izmailov et al. 2018), then re-estimate the BatchNorm statistics (precise BN).\n\n"
      "At a learning rate that still moves the weights, each saved model carries its own small bias\n"
      "of the predicted pose (the same for every input), and a bias adds up along a trajectory;\n"
      "the mean of models from different steps averages it out. Give the models of a stretch of\n"
      "training at a low learning rate, e.g. pwclo_train --keep-validated's validated/step_*.pwclo.\n"
      "BatchNorm statistics of the mean weights are averaged over --bn-batches training batches\n"
      "(forward passes only; --bn-batches 0 averages the models' own statistics instead). With one\n"
      "--model this is precise BatchNorm alone.\n\n"
      "Examples:\n"
      "  pwclo_swa --model runs/small/validated/step_00{120,124,128,132}00.pwclo \\\n"
      "            --dataset data/synth --train 00-05 --out runs/small/swa.pwclo\n"
      "  pwclo_swa --model m.pwclo --dataset /data/kitti --train 00-06 --bn-batches 200 --out m_bn.pwclo\n"};
  std::vector<std::string> models;
  std::string train = "00-06", out;
  std::size_t bn_batches = 100;
  pcl_pwclo::TrainOptions o;
  bool quiet = false, no_augment = false;
  app.add_option("--model", models, "weight files of one run (repeat, or several after one --model)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--dataset", o.dataset_root,
                 "dataset root in KITTI layout (the training data; needed unless --bn-batches 0)");
  app.add_option("--train", train, "training sequences, e.g. 00-06 or 00,02,05")->capture_default_str();
  app.add_option("--out", out, "where to write the averaged model")->required();
  app.add_option("--bn-batches", bn_batches, "training batches for the BatchNorm statistics (0: average the models')")
      ->capture_default_str();
  app.add_option("--batch-size", o.batch_size, "pairs per batch (as in training)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--workers", o.workers, "data-pipeline threads")->capture_default_str();
  app.add_option("--seed", o.seed, "seed of the batch order, sampling and augmentation")->capture_default_str();
  app.add_flag("--no-augment", no_augment, "BatchNorm batches without augmentation (the distribution of inference)");
  pcl_pwclo::tools::AugmentationFlags augmentation_flags;
  augmentation_flags.add(app);
  app.add_option("--device", o.device, "cpu | cuda | cuda:N")->capture_default_str();
  app.add_option("--threads", o.threads, "libtorch threads (0: libtorch's default)")->capture_default_str();
  app.add_flag("--quiet", quiet, "no progress line");
  CLI11_PARSE(app, argc, argv);
  return pcl_pwclo::tools::runTool("pwclo_swa", [&]() -> int {
    if (bn_batches > 0 && o.dataset_root.empty()) {
      throw pcl_pwclo::Error(
          "--dataset is needed for the BatchNorm statistics (or --bn-batches 0 to average the models')");
    }
    o.train_sequences = pcl_pwclo::parseSequenceList(train);
    o.progress = !quiet;
    o.augment = !no_augment;
    augmentation_flags.apply(o.augmentation);
    augmentation_flags.apply(o.preprocess);
    pcl_pwclo::averageModels(models, out, o, bn_batches);
    std::printf("averaged %zu model(s); BatchNorm statistics %s; wrote %s\n", models.size(),
                bn_batches > 0 ? ("over " + std::to_string(bn_batches) + " batches of " + std::to_string(o.batch_size) +
                                  " pairs of " + o.dataset_root + " " + train)
                                     .c_str()
                               : "averaged from the models",
                out.c_str());
    return 0;
  });
}
