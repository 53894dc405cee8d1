#include "nn/stage_times.h"

namespace pcl_pwclo::nn {

void StageTimes::add(const std::string& name, double t) {
  for (auto& [n, v] : ms)
    if (n == name) {
      v += t;
      return;
    }
  ms.emplace_back(name, t);
}

}  // namespace pcl_pwclo::nn
