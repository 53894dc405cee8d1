#include "pcl_pwclo/metrics/latency.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace pcl_pwclo {

LatencySummary summarizeLatencies(std::vector<double> v) {
  LatencySummary s;
  s.pairs = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto nearest_rank = [&](double p) {
    const auto k = static_cast<std::size_t>(std::ceil(p / 100.0 * double(v.size())));
    return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
  };
  const std::size_t n = v.size();
  s.median_ms = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  s.p90_ms = nearest_rank(90);
  s.p99_ms = nearest_rank(99);
  s.max_ms = v.back();
  s.mean_ms = std::accumulate(v.begin(), v.end(), 0.0) / double(n);
  return s;
}

}  // namespace pcl_pwclo
