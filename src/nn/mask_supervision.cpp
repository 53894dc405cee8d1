// Mask supervision with known moving points (src/nn/mask_supervision.h).
#include "nn/mask_supervision.h"

#include "nn/pwclo_net.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::nn {

torch::Tensor maskSupervisionLoss(const torch::Tensor& mask_logits, const torch::Tensor& moving) {
  if (mask_logits.dim() != 3 || moving.dim() != 2 || moving.size(0) != mask_logits.size(0) ||
      moving.size(1) != mask_logits.size(1))
    throw Error("maskSupervisionLoss: mask logits " + c10::str(mask_logits.sizes()) + " and moving labels " +
                c10::str(moving.sizes()) + " do not match ([B, n, C] and [B, n])");
  // log sum_{static} W = logsumexp over static points - logsumexp over all points (Eq. 7's softmax),
  // in log space so that a mask that already ignores moving points stays finite.
  const auto is_moving = (moving > 0.5).unsqueeze(-1).expand_as(mask_logits);
  const auto log_all = torch::logsumexp(mask_logits, 1);                                   // [B, C]
  const auto log_static = torch::logsumexp(mask_logits.masked_fill(is_moving, -1e30), 1);  // [B, C]
  const auto has_static = (moving < 0.5).any(1).to(mask_logits.dtype());                   // [B]
  const auto per_sample = (log_all - log_static).mean(1) * has_static;                     // [B]
  return per_sample.sum() / has_static.sum().clamp_min(1.0);
}

torch::Tensor maskSupervisionLoss(const PwcloOutput& out, const Pyramid& pc1, const torch::Tensor& moving1) {
  const auto moving = carryToLevels(pc1, moving1);
  torch::Tensor total;
  for (int l = 0; l < 4; ++l) {
    if (!out.levels[l].mask.defined()) continue;
    const auto term = maskSupervisionLoss(out.levels[l].mask, moving[l]);
    total = total.defined() ? total + term : term;
  }
  if (!total.defined()) throw Error("mask supervision: the network has no embedding mask (the no-mask ablation)");
  return total;
}

}  // namespace pcl_pwclo::nn
