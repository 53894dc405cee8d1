// Set up-conv, PWCLO-Net Sec. 3.5 (docs/spec/network-spec.md §1.5 step 3).
#include "nn/set_upconv.h"

#include "nn/fused_kernels.h"
#include "nn/ops.h"

namespace pcl_pwclo::nn {

SetUpConvImpl::SetUpConvImpl(const SetUpConvOptions& o) : options(o) {
  auto mk = [&](int64_t in, std::vector<int> w) {
    return SharedMlp(SharedMlpOptions(in, std::move(w)).bn_eps(o.bn_eps()).bn_momentum(o.bn_momentum()));
  };
  mlp1 = register_module("mlp1", mk(o.coarse_features() + 3, o.mlp1()));
  mlp2 = register_module("mlp2", mk(o.mlp1().back() + o.fine_features(), o.mlp2()));
}

torch::Tensor SetUpConvImpl::forward(const torch::Tensor& fine_xyz, const torch::Tensor& coarse_xyz,
                                     const torch::Tensor& coarse_features, const torch::Tensor& fine_features,
                                     torch::Tensor idx) {
  if (!idx.defined()) idx = knn(fine_xyz, coarse_xyz, options.k());
  const auto h = mlp1->forward({PairPart::source(coarse_features), PairPart::offset(coarse_xyz, fine_xyz)}, idx);
  const auto pooled = maxOverNeighbours(h);
  return mlp2->forward(torch::cat({pooled, fine_features}, -1));
}

}  // namespace pcl_pwclo::nn
