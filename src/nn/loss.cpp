// Loss, PWCLO-Net Sec. 3.6, Eqs. 14-15 (docs/spec/network-spec.md §2).
#include "nn/loss.h"

#include "nn/pose_head.h"
#include "nn/pwclo_net.h"

namespace pcl_pwclo::nn {

PwcloLossImpl::PwcloLossImpl(const PwcloLossOptions& o) : options(o) {
  s_x = register_parameter("s_x", torch::full({1}, o.s_x_init()));
  s_q = register_parameter("s_q", torch::full({1}, o.s_q_init()));
}

std::array<torch::Tensor, 3> PwcloLossImpl::levelLoss(const torch::Tensor& q, const torch::Tensor& t,
                                                      const torch::Tensor& q_gt, const torch::Tensor& t_gt) {
  const auto l_t = torch::sqrt((t - t_gt).pow(2) + 1e-10).mean();                         // element-wise L1
  const auto l_q = torch::sqrt((q_gt - normalizeQuat(q)).pow(2).sum(-1) + 1e-10).mean();  // L2
  const auto l = l_t * torch::exp(-s_x) + s_x + l_q * torch::exp(-s_q) + s_q;             // Eq. 14
  return {l.squeeze(), l_t, l_q};
}

LossTerms PwcloLossImpl::forward(const PwcloOutput& out, const torch::Tensor& q_gt, const torch::Tensor& t_gt) {
  LossTerms terms;
  for (int l = 0; l < 4; ++l) {
    if (!out.levels[l].q.defined()) continue;
    auto [ll, lt, lq] = levelLoss(out.levels[l].q, out.levels[l].t, q_gt, t_gt);
    terms.level[l] = ll;
    terms.l_t[l] = lt;
    terms.l_q[l] = lq;
    const auto w = ll * options.level_weights()[l];  // Eq. 15
    terms.total = terms.total.defined() ? terms.total + w : w;
  }
  return terms;
}

}  // namespace pcl_pwclo::nn
