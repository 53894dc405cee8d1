// openblasCoreName (blas_kernels.h): "" in a process without OpenBLAS (this test links pwclo_base
// only); the benchmarks print the name where libtorch brings OpenBLAS.
#include <gtest/gtest.h>

#include "util/blas_kernels.h"

TEST(BlasKernels, NoOpenBlasInABaseOnlyProcess) {
  EXPECT_EQ(pcl_pwclo::openblasCoreName(), "");
}
