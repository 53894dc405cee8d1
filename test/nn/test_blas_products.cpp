// The BLAS that libtorch loaded (OpenBLAS on Debian, whose kernels are chosen at load time from
// the CPU or OPENBLAS_CORETYPE; docs/benchmarks.md, "BLAS kernels") computes the matrix products
// of the network right: every entry of torch::mm, in the three forms a layer's forward and
// backward use (A B, A^T B, A B^T), against a naive double-precision sum, within the float
// rounding bound of a K-term dot product. Shapes as the network's shared MLPs (rows = points x
// neighbours, K = input channels, N = output channels), with sizes that are no multiple of a
// kernel's block so that every tail path runs. Run it under another kernel choice to check that
// choice on a CPU: OPENBLAS_CORETYPE=SkylakeX build/test/test_blas_products.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "util/blas_kernels.h"

namespace {

struct Shape {
  int64_t m, k, n;
};

// The network's layer shapes and the awkward ones: a single row (the pose head), K = 3 (xyz
// inputs), odd sizes on every side.
const std::vector<Shape> kShapes = {{4099, 3, 8},   {2053, 35, 32}, {1031, 131, 64},  {517, 259, 128},
                                    {77, 1000, 45}, {1, 128, 256},  {4099, 128, 128}, {33, 7, 1}};

// The largest violation of |c - c_ref| <= 2 K u sum_k |a_ik| |b_kj| (u = 2^-24, float's unit
// roundoff; the classical bound of a K-term dot product is K u), as a multiple of that bound: <= 1
// when every entry is right. a [M, K], b [K, N], c [M, N], all contiguous float.
double worstErrorOverBound(const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& c) {
  const int64_t m = a.size(0), k = a.size(1), n = b.size(1);
  const float* pa = a.data_ptr<float>();
  const float* pb = b.data_ptr<float>();
  const float* pc = c.data_ptr<float>();
  const double u = std::ldexp(1.0, -24);
  double worst = 0.0;
  std::vector<double> sum(static_cast<size_t>(n)), mag(static_cast<size_t>(n));
  for (int64_t i = 0; i < m; ++i) {
    std::fill(sum.begin(), sum.end(), 0.0);
    std::fill(mag.begin(), mag.end(), 0.0);
    for (int64_t p = 0; p < k; ++p) {
      const double aip = pa[i * k + p];
      for (int64_t j = 0; j < n; ++j) {
        const double t = aip * pb[p * n + j];
        sum[j] += t;
        mag[j] += std::abs(t);
      }
    }
    for (int64_t j = 0; j < n; ++j) {
      const double bound = 2.0 * static_cast<double>(k) * u * mag[j] + 1e-30;
      worst = std::max(worst, std::abs(pc[i * n + j] - sum[j]) / bound);
    }
  }
  return worst;
}

}  // namespace

TEST(BlasProducts, EveryFormMatchesANaiveDoubleSum) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(16);
  const std::string core = pcl_pwclo::openblasCoreName();
  double worst = 0.0;
  for (const Shape& s : kShapes) {
    const auto a = torch::randn({s.m, s.k});
    const auto b = torch::randn({s.k, s.n});
    const std::string what = "M " + std::to_string(s.m) + ", K " + std::to_string(s.k) + ", N " + std::to_string(s.n) +
                             " (BLAS core '" + core + "')";
    const auto at = a.t().contiguous(), bt = b.t().contiguous();
    const std::vector<std::pair<std::string, torch::Tensor>> forms = {
        {"A B (a layer's forward)", torch::mm(a, b)},
        {"A^T B (the weight gradient's form, A stored transposed)", torch::mm(at.t(), b)},
        {"A B^T (the input gradient's form, B stored transposed)", torch::mm(a, bt.t())}};
    for (const auto& [form, c] : forms) {
      const double e = worstErrorOverBound(a, b, c.contiguous());
      EXPECT_LE(e, 1.0) << form << ", " << what;
      worst = std::max(worst, e);
    }
  }
  std::printf("BLAS core '%s': the worst entry's error is %.3g of the rounding bound\n", core.c_str(), worst);
}

// The check itself can fail: one wrong entry (a relative error of 1e-3, far below what a broken
// kernel gives) is beyond the bound.
TEST(BlasProducts, TheBoundCatchesOneWrongEntry) {
  torch::manual_seed(17);
  const auto a = torch::randn({65, 129});
  const auto b = torch::randn({129, 31});
  auto c = torch::mm(a, b).contiguous();
  EXPECT_LE(worstErrorOverBound(a, b, c), 1.0);
  c[64][30] = c[64][30].item<float>() * 1.001f + 1e-3f;
  EXPECT_GT(worstErrorOverBound(a, b, c), 1.0);
}
