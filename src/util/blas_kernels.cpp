#include "util/blas_kernels.h"

#include <dlfcn.h>

namespace pcl_pwclo {

std::string openblasCoreName() {
  using CoreName = char* (*)();
  // Looked up at run time: the process may run another BLAS, or none (pwclo_base's own tools).
  const auto fn = reinterpret_cast<CoreName>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  const char* name = fn ? fn() : nullptr;
  return name ? std::string(name) : std::string();
}

}  // namespace pcl_pwclo
