// The multi-level loss (PWCLO-Net Sec. 3.6, Eqs. 14-15; nn/loss.h) against a value computed by hand.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "nn/pwclo_net.h"

using namespace pcl_pwclo::nn;

TEST(Loss, MatchesTheFormula) {
  PwcloLoss loss;
  PwcloOutput out;
  for (int l = 0; l < 4; ++l) {
    out.levels[l].q = torch::tensor({1.f, 0.f, 0.f, 0.f}).view({1, 4});
    out.levels[l].t = torch::tensor({1.f, 0.f, 0.f}).view({1, 3});
  }
  const auto terms = loss->forward(out, torch::tensor({1.f, 0.f, 0.f, 0.f}).view({1, 4}), torch::zeros({1, 3}));
  // L_t = (1 + 2 * 1e-5) / 3; L_q = 1e-5; l = L_t + 0 + L_q e^2.5 - 2.5; total = 3 l.
  const double lt = (std::sqrt(1.0 + 1e-10) + 2 * 1e-5) / 3.0, lq = 1e-5;
  const double l = lt + lq * std::exp(2.5) - 2.5;
  EXPECT_NEAR(terms.total.item<double>(), 3.0 * l, 1e-5);
}
