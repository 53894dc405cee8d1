// One run of pcl_pwclo::train (src/train/trainer.cpp): the state that its steps share, one method per
// step (paper "Implementation"; docs/spec/network-spec.md §2-§3). train() tells the story:
//
//   TrainingRun run(options);  // options, output folder, splits, model, optimiser, resume, headers
//   while (run.stepsRemain()) {
//     run.trainStep();        // schedules, forward, loss, backward, all-reduce, Adam
//     run.logIfDue();         // a train_log.csv row
//     run.validateIfDue();    // a val_log.csv row, the validated and best models
//     run.checkpointIfDue();  // checkpoint.pt, loss.png
//     if (run.stopsEarly()) break;
//   }
//   return run.finish();  // final validation, final.pwclo, checkpoint, summary
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "nn/loss.h"
#include "nn/pwclo_net.h"
#include "pcl_pwclo/dataset/pair_dataset.h"
#include "pcl_pwclo/dataset/pair_loader.h"
#include "pcl_pwclo/train/trainer.h"
#include "pcl_pwclo/util/progress.h"
#include "train/distributed.h"

namespace pcl_pwclo {

class TrainingRun {
 public:
  /// Everything before the first step: checks the options and the output folder, loads the
  /// splits, builds the model and the optimiser, resumes from the checkpoint (or broadcasts rank
  /// 0's weights), opens the data pipeline and writes the logs' headers and config.txt. Throws
  /// pcl_pwclo::Error for bad input. `options` must outlive the run.
  explicit TrainingRun(const TrainOptions& options);
  TrainingRun(const TrainingRun&) = delete;
  TrainingRun& operator=(const TrainingRun&) = delete;

  /// Whether optimiser steps remain before max_steps.
  bool stepsRemain() const { return step_ < max_steps_; }
  /// One optimiser step: the learning rate and BatchNorm momentum of the step's samples, forward,
  /// the loss (+ the mask supervision), backward, the gradients' all-reduce, Adam. Throws when
  /// the loss is not finite.
  void trainStep();
  /// The train_log.csv row of the step (rank 0, every log_every steps and at the last).
  void logIfDue();
  /// A validation every validate_every steps (rank 0, with a validation split).
  void validateIfDue();
  /// The checkpoint and the loss plot (rank 0, every checkpoint_every steps and at the last).
  void checkpointIfDue();
  /// Whether the run stops after this step, before max_steps: a stop request or the time limit on
  /// any rank. An all-reduce: every rank calls it after every step, so all stop at the same one.
  bool stopsEarly();
  /// The end of the run: the last validation (unless this step had one), final.pwclo, the
  /// checkpoint, the loss plot and the summary.
  TrainSummary finish();

 private:
  void checkOptions();
  void prepareOutputFolder();
  void loadSplits();
  void buildModelAndOptimiser();
  void resumeOrBroadcast();
  void initFromModel();
  void openLoader();
  void writeHeaders();
  /// Runs `use` with precise BatchNorm statistics in the net when asked, then puts the training
  /// run's own back.
  void withPreciseBatchNorm(const std::function<void()>& use);
  /// Validates the net, appends the val_log.csv row, keeps the validated and the best model.
  void validateAndKeep();
  void writeCheckpoint();

  const TrainOptions& o_;
  double start_ms_;  ///< pcl_pwclo::nowMs() at the start, for the time limit and the wall time
  torch::Device device_{torch::kCPU};
  bool writer_;  ///< rank 0 writes the outputs
  std::string ckpt_path_, log_path_, val_path_;
  std::unique_ptr<PairDataset> train_set_, val_set_;
  nn::PwcloNet net_{nullptr};
  std::unique_ptr<torch::optim::Adam> opt_;
  std::unique_ptr<Distributed> dist_;
  std::int64_t start_step_ = 0;  ///< the step of the checkpoint resumed from (0 for a fresh run)
  double best_val_ = -1;         ///< the best validation t_rel (%) so far; -1 before the first
  PairLoaderOptions bn_lo_;      ///< the batches of precise BatchNorm (its own seed, one rank)
  std::unique_ptr<PairLoader> loader_;
  std::int64_t global_batch_ = 0, max_steps_ = 0, step_ = 0;
  std::unique_ptr<Progress> bar_;
  double window_start_ms_ = 0;  ///< the start of the timing window of the next log row
  std::int64_t window_samples_ = 0;
  // The last step.
  nn::LossTerms loss_;
  double lr_ = 0, bn_momentum_ = 0, mask_loss_ = 0, last_loss_ = 0;
  bool stopped_early_ = false;
};

}  // namespace pcl_pwclo
