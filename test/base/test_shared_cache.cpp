// The registration's process-wide model cache (util/shared_cache.h): one object per key while it is
// alive, shared between threads asking at once (run under ThreadSanitizer by scripts/tsan-fast.sh:
// a lost lock is reported there), made again after its last user let it go.
#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "pcl_pwclo/util/shared_cache.h"

namespace {
struct Model {
  explicit Model(int v) : value(v) {}
  int value;
};
}  // namespace

TEST(SharedCache, ThreadsAskingAtOnceShareOneObjectPerKey) {
  pcl_pwclo::SharedCache<std::string, Model> cache;
  std::atomic<int> made{0};
  constexpr int kThreads = 8, kRounds = 200;
  std::vector<std::shared_ptr<const Model>> held(kThreads * 2);
  std::vector<std::thread> pool;
  for (int t = 0; t < kThreads; ++t) {
    pool.emplace_back([&, t] {
      for (int r = 0; r < kRounds; ++r) {
        const std::string key = (r + t) % 2 ? "a.pwclo" : "b.pwclo";
        auto m = cache.get(key, [&] {
          ++made;
          return std::make_shared<const Model>(int(key[0]));
        });
        EXPECT_EQ(m->value, int(key[0]));
        held[std::size_t(t * 2 + (r + t) % 2)] = m;  // each thread keeps one of each alive
      }
    });
  }
  for (auto& th : pool) th.join();
  EXPECT_EQ(made.load(), 2) << "one object per key while any is held";
  for (int t = 1; t < kThreads; ++t) {
    EXPECT_EQ(held[std::size_t(t * 2)], held[0]);
    EXPECT_EQ(held[std::size_t(t * 2 + 1)], held[1]);
  }
}

TEST(SharedCache, AnObjectNoLongerHeldIsMadeAgain) {
  pcl_pwclo::SharedCache<int, Model> cache;
  int made = 0;
  auto make = [&] {
    ++made;
    return std::make_shared<const Model>(made);
  };
  auto first = cache.get(1, make);
  EXPECT_EQ(cache.get(1, make), first);
  EXPECT_EQ(made, 1);
  first.reset();  // the cache keeps a weak reference only
  EXPECT_EQ(cache.get(1, make)->value, 2);
  EXPECT_EQ(made, 2);
}
