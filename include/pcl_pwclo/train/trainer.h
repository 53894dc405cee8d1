// Training of PWCLO-Net (paper, "Implementation"; docs/spec/network-spec.md §2-§3) behind a
// torch-free interface, so that pwclo_train (and the tests) need no torch header.
//
//   Adam (0.9, 0.999, 1e-8); lr = 1e-3 * 0.7^floor(samples / 200,000), floor 1e-5;
//   BatchNorm decay = min(0.99, 1 - 0.5 * 0.5^floor(samples / 200,000)) (torch momentum = 1 - decay);
//   the multi-level loss with learnable s_x, s_q (Eqs. 14-15); batch 8; pairs (j-1, j) with
//   augmentation of PC1 (docs/spec/network-spec.md §3.4).
#pragma once

#include <atomic>

#include <cstdint>
#include <string>
#include <vector>

#include "pcl_pwclo/dataset/pair_loader.h"
#include "pcl_pwclo/dataset/preprocess.h"
#include "pcl_pwclo/nn/config.h"

namespace pcl_pwclo {

struct TrainOptions {
  std::string dataset_root;  ///< KITTI layout: sequences/NN, poses/NN.txt
  std::vector<std::string> train_sequences{"00", "01", "02", "03", "04", "05", "06"};
  std::vector<std::string> val_sequences;  ///< model selection (never the test split); empty: none
  std::string out_dir = "train_out";
  nn::ModelConfig model;         ///< the paper's network by default
  PreprocessOptions preprocess;  ///< num_points is taken from `model`
  AugmentationOptions augmentation;
  bool augment = true;

  std::size_t batch_size = 8;
  std::size_t workers = 2;     ///< data-pipeline threads
  std::int64_t max_steps = 0;  ///< optimiser steps to run to (0: from max_epochs)
  std::int64_t max_epochs = 100;
  double learning_rate = 1e-3;
  double lr_decay = 0.7;
  std::int64_t lr_decay_samples = 200000;
  double lr_min = 1e-5;
  std::int64_t checkpoint_every = 500;  ///< steps between checkpoints (and at the end)
  std::int64_t validate_every = 1000;   ///< steps between validations (0: only at the end)
  /// Also keep the model of every validation as out_dir/validated/step_NNNNNNN.pwclo, so a model can
  /// be chosen afterwards by another criterion than t_rel (for example t_rel and r_rel together).
  bool keep_validated = false;
  /// Precise BatchNorm (src/train/precise_batchnorm.h): before each validation and
  /// for every saved model, the BatchNorm statistics are averaged over this many training batches
  /// (0: the running statistics as training left them). The checkpoint keeps the run's own.
  std::size_t precise_bn_batches = 0;
  /// Weight lambda of the mask supervision with pwclo_synth's moving-object labels
  /// (src/nn/mask_supervision.h; not in the paper): 0 trains with the paper's loss
  /// alone; > 0 reads the labels of every training scan (a dataset without them is an error).
  double mask_supervision = 0.0;
  std::int64_t log_every = 10;  ///< steps between CSV log rows
  std::string device = "cpu";   ///< cpu, cuda, cuda:N
  int threads = 0;              ///< libtorch intra-op threads (0: all cores)
  std::uint64_t seed = 1;
  bool resume = false;  ///< continue from out_dir/checkpoint.pt exactly
  /// A new run (not --resume) starts from this weight file's parameters and BatchNorm statistics
  /// instead of a random initialisation: a fine-tune. The file's config must be `model`'s, or the
  /// same model at another N (re-scaled by nn::withNumPoints). Adam starts afresh at step 0.
  std::string init_model;
  bool progress = true;
  /// Stop after the step at which this much wall time has passed (0: no limit), then validate and
  /// write the checkpoint and final.pwclo as at the end: a time-boxed run loses nothing.
  double time_limit_s = 0.0;
  /// When set (e.g. by a SIGINT handler), stop after the current step the same way. Every rank
  /// stops at the same step (the flag is all-reduced).
  const std::atomic<bool>* stop_requested = nullptr;

  // Data-parallel training (c10d); rank 0 writes the outputs.
  int rank = 0, world_size = 1;
  /// With several ranks, BatchNorm takes its statistics over every rank's rows (src/nn/sync_batchnorm.h):
  /// W ranks of B pairs then train as one process of W B. Off: each rank's own B pairs (PyTorch's
  /// DDP default), which is faster on the CPU over Gloo (docs/network.md, "Training notes").
  bool sync_batchnorm = false;
};

struct TrainSummary {
  std::int64_t steps = 0, samples = 0;
  double final_loss = 0.0, best_val_t_rel_pct = -1.0, wall_s = 0.0, peak_rss_mib = 0.0;
  std::string final_model, best_model;
  bool stopped_early = false;  ///< by time_limit_s or stop_requested, before max_steps
};

/// Runs (or resumes) training; writes out_dir/{checkpoint.pt, final.pwclo, best.pwclo, train_log.csv,
/// val_log.csv, loss.png, config.txt}. Throws pcl_pwclo::Error for bad input (an empty split, a sequence
/// without ground truth, a corrupt checkpoint, an unwritable output folder).
TrainSummary train(const TrainOptions& options);

/// The data-pipeline options of the training split (batch size, workers, seed, augmentation,
/// this rank's shard).
PairLoaderOptions trainingLoaderOptions(const TrainOptions& options);

/// Stochastic Weight Averaging (Izmailov et al., UAI 2018) of saved models of one run, then
/// precise BatchNorm (src/train/weight_averaging.h): the mean of the models'
/// parameters, with every BatchNorm's statistics averaged over `bn_batches` batches of the
/// training split of `options` (dataset_root, train_sequences, batch_size, workers, seed, augment,
/// device, threads, progress); `bn_batches` 0 averages the models' running statistics instead.
/// One model and `bn_batches` > 0: precise BatchNorm alone. Writes the model to `out_path`.
void averageModels(const std::vector<std::string>& model_paths, const std::string& out_path,
                   const TrainOptions& options, std::size_t bn_batches);

/// The schedules (docs/spec/network-spec.md §3.5-§3.6), exposed for tests.
double learningRateAt(const TrainOptions& o, std::int64_t samples);
double batchNormMomentumAt(std::int64_t samples);

}  // namespace pcl_pwclo
