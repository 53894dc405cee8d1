#include "pcl_pwclo/core/device.h"

namespace pwclo {

bool cudaAvailable() { return torch::cuda::is_available(); }

}  // namespace pwclo
