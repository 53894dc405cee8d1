// Pose warp-refinement (nn/warp_refinement.h, PWCLO-Net Sec. 3.5): the warp of Eq. 9 against
// Eigen's rigid transform, and the composition of Eq. 13 against Eigen's quaternions.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "nn/quaternion.h"
#include "nn/warp_refinement.h"
#include "nn_test_util.h"
#include "pcl_pwclo/util/geometry.h"

using namespace pcl_pwclo::nn;
using pcl_pwclo::test_util::cloud;

TEST(WarpRefinement, WarpEqualsEigenTransform) {
  const pcl_pwclo::Quat q = pcl_pwclo::quatNormalize(pcl_pwclo::Quat(0.9, 0.1, -0.3, 0.2));
  const pcl_pwclo::Vec3 t(1.5, -2.0, 0.25);
  const auto pts = cloud(1, 20, 5);
  const auto qt = torch::tensor({q[0], q[1], q[2], q[3]}, torch::kFloat).view({1, 4});
  const auto tt = torch::tensor({t[0], t[1], t[2]}, torch::kFloat).view({1, 3});
  const auto warped = warpPoints(pts, qt, tt);  // Eq. 9
  const pcl_pwclo::SE3 T = pcl_pwclo::makeSE3(q, t);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector4d p(pts[0][i][0].item<float>(), pts[0][i][1].item<float>(), pts[0][i][2].item<float>(), 1.0);
    const Eigen::Vector4d e = T * p;
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(warped[0][i][a].item<float>(), e[a], 1e-4);
  }
}

TEST(WarpRefinement, ComposesTheResidualPoseAsEq13) {
  auto c = ModelConfig::reduced(256);
  const int64_t n = c.levels[2].npoint, n3 = c.levels[3].npoint, C = c.levels[2].mlp.back();
  torch::manual_seed(21);
  WarpRefinement refine(c, 2, C);
  refine->eval();
  torch::NoGradGuard no_grad;
  const auto xyz1 = cloud(1, n, 1), xyz2 = cloud(1, n, 2);
  const auto f1 = torch::randn({1, n, C}), f2 = torch::randn({1, n, C});
  LevelState coarse;
  coarse.xyz = xyz1.narrow(1, 0, n3);
  coarse.embedding = torch::randn({1, n3, c.predict_mlp.back()});
  coarse.mask = torch::randn({1, n3, c.predict_mlp.back()});
  const pcl_pwclo::Quat qc = pcl_pwclo::quatNormalize(pcl_pwclo::Quat(0.95, 0.05, -0.1, 0.2));
  const pcl_pwclo::Vec3 tc(0.8, -0.3, 0.05);
  coarse.q = torch::tensor({qc[0], qc[1], qc[2], qc[3]}, torch::kFloat).view({1, 4});
  coarse.t = torch::tensor({tc[0], tc[1], tc[2]}, torch::kFloat).view({1, 3});
  const LevelState out = refine->forward(xyz1, f1, xyz2, f2, coarse);
  // The residual pose of the level (Eq. 12) from its own embedding and mask.
  const auto [dq, dt] = refine->pose_head->forward(out.embedding, out.mask);
  const pcl_pwclo::Quat dqe(dq[0][0].item<float>(), dq[0][1].item<float>(), dq[0][2].item<float>(),
                            dq[0][3].item<float>());
  const pcl_pwclo::Quat q_ref = pcl_pwclo::quatMultiply(dqe, qc);  // q = dq * q_c
  for (int a = 0; a < 4; ++a) EXPECT_NEAR(out.q[0][a].item<float>(), q_ref[a], 1e-5);
  // t = R(r) t_c + dt with r = dq (the residual composition) or q_c (the release).
  const pcl_pwclo::Quat r = c.residualComposition() ? pcl_pwclo::quatNormalize(dqe) : qc;
  const pcl_pwclo::Vec3 t_ref = pcl_pwclo::makeSE3(r, pcl_pwclo::Vec3::Zero()).block<3, 3>(0, 0) * tc +
                                pcl_pwclo::Vec3(dt[0][0].item<float>(), dt[0][1].item<float>(), dt[0][2].item<float>());
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(out.t[0][a].item<float>(), t_ref[a], 1e-4);
}
