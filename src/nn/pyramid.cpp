// The siamese point feature pyramid, PWCLO-Net Sec. 3.2 (docs/spec/network-spec.md §1.2).
#include "nn/pyramid.h"

namespace pcl_pwclo::nn {

std::array<SetConv, 4> makePyramidLevels(const ModelConfig& c) {
  std::array<SetConv, 4> levels{SetConv{nullptr}, SetConv{nullptr}, SetConv{nullptr}, SetConv{nullptr}};
  int64_t in = 0;
  for (int l = 0; l < 4; ++l) {
    const auto& L = c.levels[l];
    levels[l] =
        SetConv(SetConvOptions(L.npoint, L.k, in, L.mlp).mode(c.mode).bn_eps(c.bn_eps).bn_momentum(c.bn_momentum));
    in = L.mlp.back();
  }
  return levels;
}

Pyramid encodePyramid(std::array<SetConv, 4> levels, const torch::Tensor& xyz) {
  Pyramid p;
  torch::Tensor x = xyz, f;
  for (int l = 0; l < 4; ++l) {
    auto out = levels[l]->forward(x, f);
    p.xyz[l] = x = out.xyz;
    p.features[l] = f = out.features;
    p.centre_idx[l] = out.centre_idx;
    if (l == 3) p.l3_group_idx = out.group_idx;
  }
  return p;
}

std::array<torch::Tensor, 4> carryToLevels(const Pyramid& pyramid, const torch::Tensor& per_point) {
  std::array<torch::Tensor, 4> out;
  torch::Tensor v = per_point;
  for (int l = 0; l < 4; ++l) out[l] = v = torch::gather(v, 1, pyramid.centre_idx[l]);
  return out;
}

}  // namespace pcl_pwclo::nn
