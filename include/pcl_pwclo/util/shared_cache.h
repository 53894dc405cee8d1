// One object per key, shared read-only between its users for as long as any of them holds it
// (the cache keeps weak references): the registration's process-wide model cache, one load per
// (model file, device). Thread-safe: get() may be called from any thread; `make` runs under the
// cache's lock, at most once per key while an object made for that key is alive.
#pragma once

#include <map>
#include <memory>
#include <mutex>

namespace pcl_pwclo {

template <typename Key, typename T>
class SharedCache {
 public:
  /// The live object of `key`, or the one `make()` returns (kept for the next callers).
  template <typename Make>
  std::shared_ptr<const T> get(const Key& key, Make make) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::weak_ptr<const T>& slot = objects_[key];
    if (auto alive = slot.lock()) return alive;
    std::shared_ptr<const T> made = make();
    slot = made;
    return made;
  }

 private:
  std::mutex mutex_;
  std::map<Key, std::weak_ptr<const T>> objects_;
};

}  // namespace pcl_pwclo
