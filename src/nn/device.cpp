// Whether libtorch sees a CUDA device (include/pcl_pwclo/nn/device.h).
#include "pcl_pwclo/nn/device.h"

#include <torch/cuda.h>

namespace pcl_pwclo {

bool cudaAvailable() {
  return torch::cuda::is_available();
}

}  // namespace pcl_pwclo
