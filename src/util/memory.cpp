#include "util/memory.h"

#include <sys/resource.h>

namespace pcl_pwclo {

double peakRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_maxrss) / 1024.0;  // KiB on Linux
}

}  // namespace pcl_pwclo
