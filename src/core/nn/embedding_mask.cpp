// Embedding-mask pooling, PWCLO-Net Sec. 3.4, Eq. 7 (docs/spec/network-spec.md §1.4 steps 1-2).
#include "pcl_pwclo/nn/embedding_mask.h"

namespace pwclo::nn {

torch::Tensor embeddingMaskPool(const torch::Tensor& embedding, const torch::Tensor& mask_logits) {
  if (!mask_logits.defined()) return embedding.mean(1);
  return (torch::softmax(mask_logits, 1) * embedding).sum(1);  // softmax over the point axis
}

}  // namespace pwclo::nn
