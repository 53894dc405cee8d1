// Pose head, PWCLO-Net Sec. 3.4, Eqs. 7-8 (docs/spec/network-spec.md §1.4).
#include "nn/pose_head.h"

#include "nn/embedding_mask.h"
#include "nn/mlp.h"

namespace pcl_pwclo::nn {

PoseHeadImpl::PoseHeadImpl(const PoseHeadOptions& o) : options(o) {
  fc = register_module("fc", torch::nn::Linear(o.in_channels(), o.hidden()));
  dropout_q = register_module("dropout_q", torch::nn::Dropout(o.dropout()));
  dropout_t = register_module("dropout_t", torch::nn::Dropout(o.dropout()));
  q_head = register_module("q_head", torch::nn::Linear(o.hidden(), 4));
  t_head = register_module("t_head", torch::nn::Linear(o.hidden(), 3));
  initXavier(*this);
}

std::pair<torch::Tensor, torch::Tensor> PoseHeadImpl::forward(const torch::Tensor& embedding,
                                                              const torch::Tensor& mask) {
  const auto s = fc->forward(embeddingMaskPool(embedding, mask));        // Eq. 7, then FC
  const auto q = normalizeQuat(q_head->forward(dropout_q->forward(s)));  // Eq. 8
  const auto t = t_head->forward(dropout_t->forward(s));
  return {q, t};
}

}  // namespace pcl_pwclo::nn
