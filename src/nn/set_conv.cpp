// Set conv, PWCLO-Net Sec. 3.2, Eq. 1: f_i = MAX_k MLP([x_k - x_i, f_k, f_i^c]).
#include "nn/set_conv.h"

#include "nn/fused_kernels.h"
#include "nn/ops.h"

namespace pcl_pwclo::nn {

SetConvImpl::SetConvImpl(const SetConvOptions& o) : options(o) {
  mlp = register_module(
      "mlp", SharedMlp(SharedMlpOptions(inChannels(), o.mlp()).bn_eps(o.bn_eps()).bn_momentum(o.bn_momentum())));
}

int64_t SetConvImpl::inChannels() const {
  const int64_t c = options.in_features();
  switch (options.mode()) {
    case Mode::Release:
      return 6;
    case Mode::PaperNoCentre:
      return 3 + c;
    case Mode::Paper:
      return 3 + 2 * c;
  }
  return 0;
}

SetConvOutput SetConvImpl::forward(const torch::Tensor& xyz, const torch::Tensor& features, torch::Tensor centre_idx,
                                   torch::Tensor group_idx) {
  if (!centre_idx.defined()) centre_idx = farthestPointSample(xyz, options.npoint());
  auto centres = gatherPoints(xyz, centre_idx);
  if (!group_idx.defined()) group_idx = knn(centres, xyz, options.k());
  // Eq. 1: the per-neighbour input.
  std::vector<PairPart> parts{PairPart::offset(xyz, centres)};
  if (options.mode() == Mode::Release) {
    parts.push_back(PairPart::source(xyz));
  } else if (options.in_features() > 0) {
    parts.push_back(PairPart::source(features));
    if (options.mode() == Mode::Paper) parts.push_back(PairPart::centre(gatherPoints(features, centre_idx)));
  }
  auto h = mlp->forward(parts, group_idx);
  return {centres, maxOverNeighbours(h), centre_idx, group_idx};
}

}  // namespace pcl_pwclo::nn
