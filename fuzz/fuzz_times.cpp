// times.txt.
#include "fuzz_common.h"
#include "pcl_pwclo/dataset/kitti.h"

PWCLO_FUZZ_TARGET({ pcl_pwclo::parseTimes(input, "times.txt"); })
