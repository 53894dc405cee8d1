// The hierarchical embedding mask, PWCLO-Net Sec. 3.4-3.5, Eqs. 6, 7 and 11
// (docs/spec/network-spec.md §1.4 steps 1-2, §1.5 step 6).
#include "nn/embedding_mask.h"

namespace pcl_pwclo::nn {

torch::Tensor initialMask(SharedMlp mlp, const torch::Tensor& f1, const torch::Tensor& embedding) {
  return mlp->forward(torch::cat({f1, embedding}, -1));  // Eq. 6
}

torch::Tensor embeddingMaskPool(const torch::Tensor& embedding, const torch::Tensor& mask_logits) {
  if (!mask_logits.defined()) return embedding.mean(1);
  return (torch::softmax(mask_logits, 1) * embedding).sum(1);  // Eq. 7: softmax over the point axis
}

torch::Tensor refineMask(SharedMlp mlp, const torch::Tensor& up_mask, const torch::Tensor& embedding,
                         const torch::Tensor& f1) {
  if (mlp.is_empty()) return up_mask;
  return mlp->forward(torch::cat({up_mask, embedding, f1}, -1));  // Eq. 11
}

torch::Tensor independentMask(SharedMlp mlp, const torch::Tensor& embedding, const torch::Tensor& f1) {
  return mlp->forward(torch::cat({embedding, f1}, -1));
}

}  // namespace pcl_pwclo::nn
