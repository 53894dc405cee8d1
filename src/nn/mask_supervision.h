// Supervision of the embedding mask with known moving points (ours, not in the paper). The mask
// (PWCLO-Net Sec. 3.4, Eqs. 6-7 at l3, refined by Eq. 11 at l2..l0) is meant to give moving
// objects low weight (paper Fig. 7), but the paper's loss (Eqs. 14-15) reaches it only through the
// pose. pwclo_synth knows which points move (docs/synthetic-data.md, the labels): this term puts
// that knowledge on the mask directly. Per level, W = softmax of the mask logits over the points,
// per channel (Eq. 7); the term is the negative log of the weight that falls on static points,
//
//   L_mask^l = -mean_{b, c} log( sum_{i static} W_{b,i,c} ),
//
// which is 0 when the mask puts no weight on moving points (and for a pair without any), and
// log(N / N_static) for a uniform mask. The training total adds lambda * sum_l L_mask^l over the
// levels that have a mask (pwclo_train --mask-supervision LAMBDA; 0, the default, is the paper).
#pragma once

#include <torch/torch.h>

#include <array>

namespace pcl_pwclo::nn {

struct PwcloOutput;
struct Pyramid;

/// L_mask of one level: mask logits [B, n, C], moving [B, n] (1 moving, 0 static). Samples whose
/// points all move contribute 0 (there is no static weight to ask for).
torch::Tensor maskSupervisionLoss(const torch::Tensor& mask_logits, const torch::Tensor& moving);

/// sum_l L_mask^l over the levels of `out` that have a mask; `moving1` [B, N] marks PC1's input
/// points, carried to each level through `pc1`'s sampling indices.
torch::Tensor maskSupervisionLoss(const PwcloOutput& out, const Pyramid& pc1, const torch::Tensor& moving1);

}  // namespace pcl_pwclo::nn
