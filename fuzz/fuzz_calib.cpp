// calib.txt.
#include <cstdlib>

#include "fuzz_common.h"
#include "pcl_pwclo/dataset/kitti.h"

PWCLO_FUZZ_TARGET({
  const auto calib = pcl_pwclo::parseCalibration(input, "calib.txt");
  if (!calib.Tr.allFinite()) std::abort();
})
