// Pose warp-refinement, PWCLO-Net Sec. 3.5, Eqs. 9-13 (docs/spec/network-spec.md §1.5).
#include "nn/warp_refinement.h"

#include "nn/embedding_mask.h"
#include "nn/ops.h"
#include "nn/quaternion.h"
#include "pcl_pwclo/util/clock.h"

namespace pcl_pwclo::nn {

torch::Tensor warpPoints(const torch::Tensor& points, const torch::Tensor& q, const torch::Tensor& t) {
  return quatRotate(q, points) + t.unsqueeze(1);  // Eq. 9
}

WarpRefinementImpl::WarpRefinementImpl(const ModelConfig& c, int l, int64_t features) : config(c), level(l) {
  const double eps = c.bn_eps, mom = c.bn_momentum;
  const int64_t emb = c.cost_mlp2.back();
  cost_volume = register_module("cost_volume", CostVolume(CostVolumeOptions(features)
                                                              .kq(c.refine_kq)
                                                              .k(c.cost_k)
                                                              .mlp1(c.cost_mlp1)
                                                              .mlp2(c.cost_mlp2)
                                                              .bn_eps(eps)
                                                              .bn_momentum(mom)));
  auto up = [&](int64_t coarse) {
    return SetUpConv(SetUpConvOptions(coarse, features)
                         .k(c.upconv_k)
                         .mlp1(c.upconv_mlp1)
                         .mlp2(c.upconv_mlp2)
                         .bn_eps(eps)
                         .bn_momentum(mom));
  };
  const int64_t up_out = c.upconv_mlp2.back(), pred = c.predict_mlp.back();
  upconv_embedding = register_module("upconv_embedding", up(pred));
  // Eq. 10: E^l = MLP([F1^l, CV^l, up(E^{l+1})]).
  embedding = register_module(
      "embedding", SharedMlp(SharedMlpOptions(features + emb + up_out, c.predict_mlp).bn_eps(eps).bn_momentum(mom)));
  if (!c.ablate_no_mask) {
    if (c.ablate_independent_masks) {
      mask = register_module("mask",
                             SharedMlp(SharedMlpOptions(pred + features, c.predict_mlp).bn_eps(eps).bn_momentum(mom)));
    } else {
      upconv_mask = register_module("upconv_mask", up(pred));
      // Eq. 11: M^l = MLP([up(M^{l+1}), E^l, F1^l]); the release has none at l0.
      if (l > 0 || c.maskRefineAtOutput())
        mask = register_module(
            "mask", SharedMlp(SharedMlpOptions(up_out + pred + features, c.predict_mlp).bn_eps(eps).bn_momentum(mom)));
    }
  }
  pose_head = register_module("pose_head",
                              PoseHead(PoseHeadOptions().in_channels(pred).hidden(c.pose_hidden).dropout(c.dropout)));
}

LevelState WarpRefinementImpl::forward(const torch::Tensor& xyz1, const torch::Tensor& f1, const torch::Tensor& xyz2,
                                       const torch::Tensor& f2, const LevelState& coarse) {
  double t0 = profile ? nowMs() : 0.0;
  const std::string tag = "refine l" + std::to_string(level) + ": ";
  // Eq. 9: warp PC1's original level-l points by the coarse pose.
  const auto warped = config.ablate_no_pose_warping ? xyz1 : warpPoints(xyz1, coarse.q, coarse.t);
  const auto cv = cost_volume->forward(warped, f1, xyz2, f2);
  if (profile) {
    const double t1 = nowMs();
    profile->add(tag + "warp + cost volume", t1 - t0);
    t0 = t1;
  }
  // Set up-conv of the coarse embedding and mask (un-warped xyz at both levels; shared grouping).
  const auto up_idx = knn(xyz1, coarse.xyz, config.upconv_k);
  const auto up_e = upconv_embedding->forward(xyz1, coarse.xyz, coarse.embedding, f1, up_idx);
  LevelState out;
  out.xyz = xyz1;
  out.embedding = embedding->forward(torch::cat({f1, cv, up_e}, -1));  // Eq. 10
  if (!config.ablate_no_mask) {
    if (config.ablate_independent_masks) {
      out.mask = independentMask(mask, out.embedding, f1);
    } else {
      const auto up_m = upconv_mask->forward(xyz1, coarse.xyz, coarse.mask, f1, up_idx);
      out.mask = refineMask(mask, up_m, out.embedding, f1);  // Eq. 11
    }
  }
  if (profile) {
    const double t1 = nowMs();
    profile->add(tag + "up-conv + embedding + mask", t1 - t0);
    t0 = t1;
  }
  const auto [dq, dt] = pose_head->forward(out.embedding, out.mask);  // Eq. 12
  // Eq. 13: q = dq * q_c; t = R(dq) t_c + dt (residual) or R(q_c) t_c + dt (the release).
  out.q = quatMultiply(dq, coarse.q);
  const auto& rot = config.residualComposition() ? dq : coarse.q;
  out.t = quatRotate(rot, coarse.t.unsqueeze(1)).squeeze(1) + dt;
  if (profile) profile->add(tag + "pose", nowMs() - t0);
  return out;
}

}  // namespace pcl_pwclo::nn
