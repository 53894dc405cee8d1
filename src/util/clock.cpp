#include "pcl_pwclo/util/clock.h"

#include <chrono>

namespace pcl_pwclo {

double nowMs() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace pcl_pwclo
