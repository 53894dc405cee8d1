// The peak memory of this process, as the tools report it (pwclo_odometry's runs.log, pwclo_train's
// log): the peak resident set size, getrusage(RUSAGE_SELF).ru_maxrss.
#pragma once

namespace pcl_pwclo {

/// Peak resident set size of this process in MiB (ru_maxrss is in KiB on Linux).
double peakRssMiB();

}  // namespace pcl_pwclo
