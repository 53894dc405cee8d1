// TUM trajectories.
#include <cstdlib>

#include "fuzz_common.h"
#include "pcl_pwclo/dataset/kitti.h"

PWCLO_FUZZ_TARGET({
  std::vector<double> times;
  const auto poses = pcl_pwclo::parsePosesTum(input, "fuzz.tum", &times);
  if (poses.size() != times.size()) std::abort();
})
