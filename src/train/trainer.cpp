// pwclo_train's engine: data pipeline, optimiser and schedules, checkpoints and exact resume,
// validation by the KITTI metric, logs (paper "Implementation"; docs/spec/network-spec.md §2-§3).
// The run itself, step by step, is src/train/training_run.h.
#include "pcl_pwclo/train/trainer.h"

#include <algorithm>
#include <cmath>

#include "train/training_run.h"

namespace pcl_pwclo {

double learningRateAt(const TrainOptions& o, std::int64_t samples) {
  const double lr = o.learning_rate * std::pow(o.lr_decay, std::floor(double(samples) / double(o.lr_decay_samples)));
  return std::max(lr, o.lr_min);
}

double batchNormMomentumAt(std::int64_t samples) {
  const double decay = std::min(0.99, 1.0 - 0.5 * std::pow(0.5, std::floor(double(samples) / 200000.0)));
  return 1.0 - decay;
}

PairLoaderOptions trainingLoaderOptions(const TrainOptions& o) {
  PairLoaderOptions lo;
  lo.batch_size = o.batch_size;
  lo.workers = o.workers;
  lo.seed = o.seed;
  lo.augment = o.augment;
  lo.rank = std::size_t(o.rank);
  lo.world_size = std::size_t(o.world_size);
  return lo;
}

TrainSummary train(const TrainOptions& o) {
  TrainingRun run(o);
  while (run.stepsRemain()) {
    run.trainStep();
    run.logIfDue();
    run.validateIfDue();
    run.checkpointIfDue();
    if (run.stopsEarly()) break;
  }
  return run.finish();
}

}  // namespace pcl_pwclo
