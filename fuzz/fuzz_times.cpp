// times.txt.
#include "fuzz_common.h"
#include "pcl_pwclo/core/kitti.h"

PWCLO_FUZZ_TARGET({ pwclo::parseTimes(input, "times.txt"); })
