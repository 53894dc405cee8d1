// KITTI velodyne .bin: any byte string is a scan (multiple of 16 bytes) or an error.
#include <cstdlib>

#include "fuzz_common.h"
#include "pcl_pwclo/dataset/kitti.h"

PWCLO_FUZZ_TARGET({
  const auto scan = pcl_pwclo::parseVelodyneBin(input, "scan.bin");
  if (static_cast<std::size_t>(scan.rows()) * 16 != input.size()) std::abort();
})
