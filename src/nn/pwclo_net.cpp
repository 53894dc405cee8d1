// PWCLO-Net, the whole network (CVPR 2021, Fig. 2; docs/spec/network-spec.md §1.2-1.5).
#include "nn/pwclo_net.h"

#include <map>

#include "nn/embedding_mask.h"
#include "nn/ops.h"
#include "pcl_pwclo/util/clock.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::nn {

void PwcloNetImpl::setProfile(StageTimes* times) {
  profile = times;
  for (auto& r : refine)
    if (r) r->profile = times;
}

int PwcloOutput::finest() const {
  for (int l = 0; l < 4; ++l)
    if (levels[l].q.defined()) return l;
  throw Error("PwcloOutput: no level has a pose");
}

PwcloNetImpl::PwcloNetImpl(const ModelConfig& c) : config(c) {
  c.validate();
  const double eps = c.bn_eps, mom = c.bn_momentum;
  // Sec. 3.2: the siamese pyramid (shared by PC1 and PC2).
  const auto levels = makePyramidLevels(c);
  std::array<int64_t, 4> width{};
  for (int l = 0; l < 4; ++l) {
    set_conv[l] = register_module("set_conv_l" + std::to_string(l), levels[l]);
    width[l] = c.levels[l].mlp.back();
  }
  const int64_t emb = c.cost_mlp2.back();
  // Sec. 3.3: the initial attentive cost volume (flow_embedding_2), at l2 (or l3: Table 3).
  const int init_level = c.ablate_first_embedding_last_level ? 3 : 2;
  cost_volume_initial = register_module("cost_volume_initial", CostVolume(CostVolumeOptions(width[init_level])
                                                                              .kq(c.initial_kq)
                                                                              .k(c.cost_k)
                                                                              .mlp1(c.cost_mlp1)
                                                                              .mlp2(c.cost_mlp2)
                                                                              .bn_eps(eps)
                                                                              .bn_momentum(mom)));
  int64_t e3 = emb;
  if (!c.ablate_first_embedding_last_level) {
    // E^3: set conv l2 -> l3 on the initial embedding (layer3_flow).
    set_conv_embedding_l3 = register_module(
        "set_conv_embedding_l3", SetConv(SetConvOptions(c.levels[3].npoint, c.embedding_k, emb, c.embedding_mlp)
                                             .mode(c.mode)
                                             .bn_eps(eps)
                                             .bn_momentum(mom)));
    e3 = c.embedding_mlp.back();
  }
  // Sec. 3.4, Eq. 6: M^3 = MLP([F1^3, E^3]).
  if (!c.ablate_no_mask)
    mask_l3 = register_module("mask_l3",
                              SharedMlp(SharedMlpOptions(width[3] + e3, c.predict_mlp).bn_eps(eps).bn_momentum(mom)));
  pose_head_l3 = register_module("pose_head_l3",
                                 PoseHead(PoseHeadOptions().in_channels(e3).hidden(c.pose_hidden).dropout(c.dropout)));
  if (!c.ablate_no_warp_refinement) {
    if (e3 != c.predict_mlp.back())
      throw Error("invalid PWCLO-Net config: embedding_mlp must end with the predict_mlp width");
    for (int l = 2; l >= 0; --l)
      refine[l] = register_module("refine_l" + std::to_string(l), WarpRefinement(c, l, width[l]));
  }
  loss = register_module("loss", PwcloLoss());
}

Pyramid PwcloNetImpl::encode(const torch::Tensor& xyz) {
  if (xyz.dim() != 3 || xyz.size(2) != 3 || xyz.size(1) != config.num_points)
    throw Error("PWCLO-Net input must be [B, " + std::to_string(config.num_points) + ", 3], got " +
                c10::str(xyz.sizes()));
  const double t0 = profile ? nowMs() : 0.0;
  Pyramid p = encodePyramid(set_conv, xyz);  // Sec. 3.2
  if (profile) profile->add("pyramid (PC1 + PC2)", nowMs() - t0);
  return p;
}

PwcloOutput PwcloNetImpl::forward(const Pyramid& pc1, const Pyramid& pc2) {
  PwcloOutput out;
  double t0 = profile ? nowMs() : 0.0;
  auto lap = [&](const char* name) {
    if (!profile) return;
    const double t1 = nowMs();
    profile->add(name, t1 - t0);
    t0 = t1;
  };
  LevelState& l3 = out.levels[3];
  l3.xyz = pc1.xyz[3];
  if (config.ablate_first_embedding_last_level) {
    l3.embedding = cost_volume_initial->forward(pc1.xyz[3], pc1.features[3], pc2.xyz[3], pc2.features[3]);
  } else {
    // The release computes the initial cost volume but never uses it (docs/spec/network-spec.md
    // §1.0): it is run in training (its BN statistics move as in the release) and skipped at
    // inference.
    torch::Tensor e_init;
    if (config.initialCostVolumeLive() || is_training())
      e_init = cost_volume_initial->forward(pc1.xyz[2], pc1.features[2], pc2.xyz[2], pc2.features[2]);
    lap("initial cost volume");
    const auto group = config.embedding_k == config.levels[3].k ? pc1.l3_group_idx : torch::Tensor();
    l3.embedding =
        set_conv_embedding_l3
            ->forward(pc1.xyz[2], config.initialCostVolumeLive() ? e_init : torch::Tensor(), pc1.centre_idx[3], group)
            .features;
  }
  lap("l3 embedding");
  if (mask_l3) l3.mask = initialMask(mask_l3, pc1.features[3], l3.embedding);  // Eq. 6
  std::tie(l3.q, l3.t) = pose_head_l3->forward(l3.embedding, l3.mask);         // Eqs. 7-8
  lap("l3 mask + pose");
  if (!config.ablate_no_warp_refinement) {
    for (int l = 2; l >= 0; --l)
      out.levels[l] = refine[l]->forward(pc1.xyz[l], pc1.features[l], pc2.xyz[l], pc2.features[l], out.levels[l + 1]);
  }
  for (auto& s : out.levels)
    if (s.q.defined()) s.q = normalizeQuat(s.q);  // docs/spec/network-spec.md §1.5 step 8
  return out;
}

PwcloOutput PwcloNetImpl::forward(const torch::Tensor& pc1, const torch::Tensor& pc2) {
  const auto p1 = encode(pc1);
  const auto p2 = encode(pc2);
  return forward(p1, p2);
}

std::vector<std::pair<std::string, int64_t>> PwcloNetImpl::parameterCounts() const {
  std::vector<std::pair<std::string, int64_t>> out;
  std::map<std::string, size_t> where;
  for (const auto& item : named_parameters(true)) {
    const std::string& name = item.key();
    auto dot = name.find('.');
    std::string group = name.substr(0, dot);
    if (group.rfind("refine_", 0) == 0 && dot != std::string::npos) {
      const auto dot2 = name.find('.', dot + 1);
      group = name.substr(0, dot2);
    }
    if (!where.count(group)) {
      where[group] = out.size();
      out.emplace_back(group, 0);
    }
    out[where[group]].second += item.value().numel();
  }
  return out;
}

int64_t PwcloNetImpl::numParameters() const {
  int64_t n = 0;
  for (const auto& p : parameters(true)) n += p.numel();
  return n;
}

}  // namespace pcl_pwclo::nn
