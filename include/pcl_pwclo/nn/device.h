// Which devices this build of pcl_pwclo can run the network on (no torch in this header).
#pragma once

namespace pcl_pwclo {

/// True when libtorch was built with CUDA and at least one CUDA device is visible.
bool cudaAvailable();

}  // namespace pcl_pwclo
