// Attentive cost volume, PWCLO-Net Sec. 3.3, Eqs. 2-5 (docs/spec/network-spec.md §1.3).
#include "nn/cost_volume.h"

#include "nn/fused_kernels.h"
#include "nn/ops.h"

namespace pcl_pwclo::nn {

CostVolumeImpl::CostVolumeImpl(const CostVolumeOptions& o) : options(o) {
  auto mk = [&](int64_t in, std::vector<int> w) {
    return SharedMlp(SharedMlpOptions(in, std::move(w)).bn_eps(o.bn_eps()).bn_momentum(o.bn_momentum()));
  };
  const int64_t fe = o.mlp1().back(), emb = o.mlp2().back();
  matching_mlp = register_module("matching_mlp", mk(10 + 2 * o.features(), o.mlp1()));
  geometry_pc2 = register_module("geometry_pc2", mk(10, {static_cast<int>(fe)}));
  attention_pc2 = register_module("attention_pc2", mk(2 * fe, o.mlp2()));
  geometry_pc1 = register_module("geometry_pc1", mk(10, {static_cast<int>(emb)}));
  attention_pc1 = register_module("attention_pc1", mk(emb + o.features() + emb, o.mlp2()));
}

torch::Tensor CostVolumeImpl::forward(const torch::Tensor& xyz1, const torch::Tensor& f1, const torch::Tensor& xyz2,
                                      const torch::Tensor& f2) {
  // Stage 1, point-to-patch (Eqs. 2-3). g_ik = [p_i, q_k, q_k - p_i, |q_k - p_i|].
  const auto idx_q = knn(xyz1, xyz2, options.kq());
  const auto diff_q = groupPoints(xyz2, idx_q) - xyz1.unsqueeze(2);
  const auto norm_q = torch::sqrt(diff_q.pow(2).sum(-1, true) + 1e-20);
  const std::vector<PairPart> g_q{PairPart::centre(xyz1), PairPart::source(xyz2), PairPart::offset(xyz2, xyz1),
                                  PairPart::pair(norm_q)};
  auto parts = g_q;
  parts.push_back(PairPart::centre(f1));
  parts.push_back(PairPart::source(f2));
  const auto fe = matching_mlp->forward(parts, idx_q);  // Eq. 2
  const auto u = geometry_pc2->forward(g_q, idx_q);
  const auto logits_q = attention_pc2->forward({PairPart::pair(u), PairPart::pair(fe)}, idx_q);
  const auto pe = attentionPool(logits_q, fe);  // Eq. 3: softmax over K_q, per channel

  // Stage 2, patch-to-patch within PC1 (Eqs. 4-5).
  const auto idx_p = knn(xyz1, xyz1, options.k());
  const auto diff_p = groupPoints(xyz1, idx_p) - xyz1.unsqueeze(2);
  const auto norm_p = torch::sqrt(diff_p.pow(2).sum(-1, true) + 1e-20);
  const auto v = geometry_pc1->forward(
      {PairPart::centre(xyz1), PairPart::source(xyz1), PairPart::offset(xyz1, xyz1), PairPart::pair(norm_p)}, idx_p);
  const auto logits_p = attention_pc1->forward({PairPart::pair(v), PairPart::centre(f1), PairPart::source(pe)}, idx_p);
  return attentionPool(logits_p, pe, idx_p);  // Eq. 5: softmax over K
}

}  // namespace pcl_pwclo::nn
