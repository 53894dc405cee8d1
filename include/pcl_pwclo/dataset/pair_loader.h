// Batches of training pairs prepared on worker threads (read, preprocess, sample, augment) so
// that the optimiser never waits. The order and every sample's random draws depend only on
// (seed, epoch, position), never on thread timing, so a resumed run sees exactly the same batches.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "pcl_pwclo/dataset/pair_dataset.h"

namespace pcl_pwclo {

struct PairLoaderOptions {
  std::size_t batch_size = 8;
  std::size_t workers = 2;   ///< preparing threads
  std::size_t prefetch = 4;  ///< batches prepared ahead
  bool shuffle = true;
  bool augment = true;
  bool drop_last = true;  ///< drop the last partial batch of an epoch (as the authors' loop)
  std::uint64_t seed = 1;
  /// Shard for data-parallel training: this rank takes batches rank, rank + world, ...
  std::size_t rank = 0, world_size = 1;
};

class PairLoader {
 public:
  /// Starts the workers at batch `start_batch` of epoch `epoch` (for --resume).
  PairLoader(const PairDataset& dataset, PairLoaderOptions options, std::size_t epoch = 0, std::size_t start_batch = 0);
  ~PairLoader();
  PairLoader(const PairLoader&) = delete;
  PairLoader& operator=(const PairLoader&) = delete;

  /// Batches per epoch for this rank.
  std::size_t batchesPerEpoch() const { return countBatches(dataset_.size(), options_); }
  /// Batches per epoch for a rank, for `pairs` pairs.
  static std::size_t countBatches(std::size_t pairs, const PairLoaderOptions& options);
  /// The next batch (blocks until ready); advances to the next epoch when one ends. Rethrows a
  /// worker's pcl_pwclo::Error (a corrupt scan, say) here.
  std::vector<PairSample> next();
  std::size_t epoch() const { return epoch_; }
  /// Index within the epoch of the batch that next() returns.
  std::size_t batchInEpoch() const { return batch_; }

  /// The pair order of an epoch (a seeded permutation, or 0..n-1 without shuffle).
  static std::vector<std::size_t> epochOrder(std::size_t n, std::uint64_t seed, std::size_t epoch, bool shuffle);

 private:
  void work();
  std::vector<PairSample> prepare(std::size_t epoch, std::size_t batch) const;

  const PairDataset& dataset_;
  PairLoaderOptions options_;
  std::size_t epoch_, batch_;            // consumer position
  std::size_t next_epoch_, next_batch_;  // producer position
  std::map<std::pair<std::size_t, std::size_t>, std::vector<PairSample>> ready_;
  std::exception_ptr error_;
  bool stop_ = false;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::thread> threads_;
};

}  // namespace pcl_pwclo
