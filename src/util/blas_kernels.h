// Which BLAS kernels libtorch's CPU matrix products run on, for the benchmarks' reports: OpenBLAS
// chooses its kernels ("core") when it is loaded, from the CPU or from OPENBLAS_CORETYPE, and
// the choice sets the matrix-product rate (docs/benchmarks.md, "BLAS kernels").
#pragma once

#include <string>

namespace pcl_pwclo {

/// The OpenBLAS core in use (openblas_get_corename, e.g. "Haswell"), "" when the process runs no
/// OpenBLAS.
std::string openblasCoreName();

}  // namespace pcl_pwclo
