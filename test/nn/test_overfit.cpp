// The whole stack can learn: a small PWCLO-Net overfits one synthetic pair (translation error
// < 1 cm) with the paper's loss (Eqs. 14-15) and Adam, in a few hundred steps.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "nn/pwclo_net.h"
#include "pcl_pwclo/util/geometry.h"
#include "test_util.h"

using namespace pcl_pwclo::nn;

TEST(Overfit, SmallModelLearnsOnePair) {
  torch::manual_seed(0);
  const int n = 256;
  auto c = ModelConfig::reduced(n);
  c.dropout = 0.0;  // a single pair: no regulariser needed, and eval == train
  PwcloNet net(c);
  // A structured scene: points on three walls and a floor patch, PC2 = T * PC1.
  auto u = torch::rand({n, 2}) * 10.0 - 5.0;
  auto wall = torch::randint(0, 4, {n});
  auto pc1 = torch::zeros({n, 3});
  for (int i = 0; i < n; ++i) {
    const int w = wall[i].item<int>();
    const float a = u[i][0].item<float>(), b = u[i][1].item<float>() * 0.3f;
    if (w == 0) pc1[i] = torch::tensor({6.f, a, b});
    if (w == 1) pc1[i] = torch::tensor({a, 6.f, b});
    if (w == 2) pc1[i] = torch::tensor({a, -4.f, b});
    if (w == 3) pc1[i] = torch::tensor({a, b * 3.f, -1.5f});
  }
  const pcl_pwclo::Quat q = pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3(0, 0, 1), 0.05);
  const pcl_pwclo::Vec3 t(0.8, -0.3, 0.05);
  const Eigen::Matrix3f R = pcl_pwclo::quatToRotation(q).cast<float>();
  auto Rt = torch::from_blob(const_cast<float*>(R.data()), {3, 3}).clone();  // column-major: this is R^T
  auto pc2 = torch::matmul(pc1, Rt) + torch::tensor({0.8f, -0.3f, 0.05f});
  const auto q_gt = torch::tensor({(float)q[0], (float)q[1], (float)q[2], (float)q[3]}).view({1, 4});
  const auto t_gt = torch::tensor({(float)t[0], (float)t[1], (float)t[2]}).view({1, 3});
  pc1 = pc1.unsqueeze(0);
  pc2 = pc2.unsqueeze(0);

  const double base_lr = getenv("OVERFIT_LR") ? atof(getenv("OVERFIT_LR")) : 1e-3;
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(base_lr));
  double err = 1e9;
  for (int step = 0; step < 300; ++step) {
    net->train();
    opt.zero_grad();
    const auto out = net->forward(pc1, pc2);
    auto L = net->loss->forward(out, q_gt, t_gt);
    L.total.backward();
    if (getenv("OVERFIT_DEBUG") && (step % 25 == 0 || step > 300))
      std::printf("step %d loss %.4f train terr %.4f l3 %.4f\n", step, L.total.item<double>(),
                  (out.t() - t_gt).norm().item<double>(), (out.levels[3].t - t_gt).norm().item<double>());
    opt.step();
    // Hold the rate, then decay it geometrically so the single-pair fit settles (Adam's
    // per-parameter steps otherwise keep t jittering by centimetres).
    const double lr = base_lr * (step < 120 ? 1.0 : std::pow(0.96, step - 120));
    for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
  }
  // Measured with batch statistics (train mode, no gradient, dropout is 0). In eval mode the BN
  // running statistics mix PC1's and PC2's passes (the siamese encoder updates them twice per
  // step, as the release does), which on one pair leaves an eval/train gap of decimetres; see
  // docs/network.md.
  torch::NoGradGuard ng;
  const auto o = net->forward(pc1, pc2);
  err = (o.t() - t_gt).norm().item<double>();
  const double qerr = (o.q() - q_gt).norm().item<double>();
  std::printf("after training: translation error %.4f m, quaternion error %.5f\n", err, qerr);
  EXPECT_LT(err, 0.01) << "translation error after training (m)";
  EXPECT_LT(qerr, 0.01) << "quaternion error after training";
}
