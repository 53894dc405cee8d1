// Tensor quaternions (nn/quaternion.h) against Eigen's (pcl_pwclo/util/geometry.h): the Hamilton
// product, the rotation of points and the normalisation of the released code.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "nn/quaternion.h"
#include "pcl_pwclo/util/geometry.h"

using namespace pcl_pwclo::nn;

namespace {
torch::Tensor asTensor(const pcl_pwclo::Quat& q) {
  return torch::tensor({q[0], q[1], q[2], q[3]}, torch::kFloat).view({1, 4});
}
}  // namespace

TEST(Quaternion, HamiltonProductEqualsEigen) {
  const pcl_pwclo::Quat q = pcl_pwclo::quatNormalize(pcl_pwclo::Quat(0.9, 0.1, -0.3, 0.2));
  const pcl_pwclo::Quat r = pcl_pwclo::quatNormalize(pcl_pwclo::Quat(0.7, -0.2, 0.5, 0.1));
  const auto prod = quatMultiply(asTensor(q), asTensor(r));
  const pcl_pwclo::Quat ref = pcl_pwclo::quatMultiply(q, r);
  for (int a = 0; a < 4; ++a) EXPECT_NEAR(prod[0][a].item<float>(), ref[a], 1e-6);
}

TEST(Quaternion, RotateEqualsTheRotationMatrix) {
  const pcl_pwclo::Quat q = pcl_pwclo::quatNormalize(pcl_pwclo::Quat(0.8, -0.4, 0.3, 0.25));
  const pcl_pwclo::SE3 T = pcl_pwclo::makeSE3(q, pcl_pwclo::Vec3::Zero());
  torch::manual_seed(3);
  const auto pts = torch::randn({1, 10, 3}) * 5.0;
  const auto rotated = quatRotate(asTensor(q), pts);
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector4d p(pts[0][i][0].item<float>(), pts[0][i][1].item<float>(), pts[0][i][2].item<float>(), 1.0);
    const Eigen::Vector4d e = T * p;
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(rotated[0][i][a].item<float>(), e[a], 1e-4);
  }
  // q and its inverse undo each other; the inverse of a non-unit quaternion is conj / |q|^2.
  const auto back = quatRotate(quatInverse(asTensor(q)), rotated);
  EXPECT_TRUE(torch::allclose(back, pts, 1e-4, 1e-4));
  const auto two = torch::tensor({2.f, 0.f, 0.f, 0.f}).view({1, 4});
  EXPECT_NEAR(quatInverse(two)[0][0].item<float>(), 0.5f, 1e-6);
}

TEST(Quaternion, NormalizeAsTheReleasedCode) {
  const auto q = torch::tensor({3.f, 0.f, 4.f, 0.f}).view({1, 4});
  const auto n = normalizeQuat(q);
  const double d = std::sqrt(25.0 + 1e-10) + 1e-10;  // q / (sqrt(|q|^2 + 1e-10) + 1e-10)
  EXPECT_NEAR(n[0][0].item<float>(), 3.0 / d, 1e-7);
  EXPECT_NEAR(n[0][2].item<float>(), 4.0 / d, 1e-7);
}
