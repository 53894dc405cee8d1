#include "pcl_pwclo/dataset/pair_loader.h"

#include <numeric>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {

std::vector<std::size_t> PairLoader::epochOrder(std::size_t n, std::uint64_t seed, std::size_t epoch, bool shuffle) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (!shuffle) return order;
  Rng rng(seed * 0x9E3779B97F4A7C15ULL + epoch + 1);
  for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  return order;
}

PairLoader::PairLoader(const PairDataset& dataset, PairLoaderOptions options, std::size_t epoch,
                       std::size_t start_batch)
    : dataset_(dataset),
      options_(options),
      epoch_(epoch),
      batch_(start_batch),
      next_epoch_(epoch),
      next_batch_(start_batch) {
  if (options_.batch_size == 0) throw Error("batch size must be at least 1");
  if (options_.world_size == 0 || options_.rank >= options_.world_size) {
    throw Error("rank " + std::to_string(options_.rank) + " is not below the world size " +
                std::to_string(options_.world_size));
  }
  if (batchesPerEpoch() == 0) {
    throw Error("the split has " + std::to_string(dataset.size()) + " pairs, fewer than one batch of " +
                std::to_string(options_.batch_size) + " for each of " + std::to_string(options_.world_size) +
                " ranks; use a smaller batch or more data");
  }
  if (batch_ >= batchesPerEpoch()) throw Error("start batch beyond the epoch");
  const std::size_t workers = std::max<std::size_t>(1, options_.workers);
  for (std::size_t i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
}

PairLoader::~PairLoader() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  for (auto& t : threads_) t.join();
}

std::size_t PairLoader::countBatches(std::size_t pairs, const PairLoaderOptions& o) {
  const std::size_t per_rank_pairs = pairs / o.world_size;
  return o.drop_last ? per_rank_pairs / o.batch_size : (per_rank_pairs + o.batch_size - 1) / o.batch_size;
}

std::vector<PairSample> PairLoader::prepare(std::size_t epoch, std::size_t batch) const {
  const auto order = epochOrder(dataset_.size(), options_.seed, epoch, options_.shuffle);
  // Global batch g = batch * world + rank: ranks take interleaved, disjoint batches.
  const std::size_t g = batch * options_.world_size + options_.rank;
  std::vector<PairSample> out;
  for (std::size_t k = 0; k < options_.batch_size; ++k) {
    const std::size_t pos = g * options_.batch_size + k;
    if (pos >= order.size()) break;
    // Each sample's draws depend on (seed, epoch, position) only.
    Rng rng(options_.seed ^ (0xD1B54A32D192ED03ULL * (epoch + 1)) ^ (0x8CB92BA72F3D8DD7ULL * (pos + 1)));
    out.push_back(dataset_.get(order[pos], rng, options_.augment));
  }
  return out;
}

void PairLoader::work() {
  while (true) {
    std::size_t e, b;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || ready_.size() < options_.prefetch; });
      if (stop_) return;
      e = next_epoch_;
      b = next_batch_;
      if (++next_batch_ == batchesPerEpoch()) {
        next_batch_ = 0;
        ++next_epoch_;
      }
    }
    std::vector<PairSample> batch;
    std::exception_ptr err;
    try {
      batch = prepare(e, b);
    } catch (...) {
      err = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (err && !error_) error_ = err;
      ready_[{e, b}] = std::move(batch);
    }
    cv_.notify_all();
  }
}

std::vector<PairSample> PairLoader::next() {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto key = std::make_pair(epoch_, batch_);
  cv_.wait(lock, [&] { return error_ || ready_.count(key); });
  if (error_) std::rethrow_exception(error_);
  std::vector<PairSample> out = std::move(ready_[key]);
  ready_.erase(key);
  if (++batch_ == batchesPerEpoch()) {
    batch_ = 0;
    ++epoch_;
  }
  lock.unlock();
  cv_.notify_all();
  return out;
}

}  // namespace pcl_pwclo
