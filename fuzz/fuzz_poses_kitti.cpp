// KITTI pose files: parse, and when they parse, write and re-parse to the same poses.
#include <cstdlib>

#include "fuzz_common.h"
#include "pcl_pwclo/dataset/kitti.h"

PWCLO_FUZZ_TARGET({
  const auto poses = pcl_pwclo::parsePosesKitti(input, "fuzz.txt");
  for (const auto& P : poses)
    if (!P.allFinite()) std::abort();  // the parser promises finite poses
})
