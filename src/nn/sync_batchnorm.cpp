// Synchronised BatchNorm (src/nn/sync_batchnorm.h).
#include "nn/sync_batchnorm.h"

#include <cstdint>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::nn {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

struct SyncBatchNormFunction : torch::autograd::Function<SyncBatchNormFunction> {
  // x [rows, C]; mean, var: the global batch's (biased) statistics, computed by the caller.
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& weight,
                               const torch::Tensor& bias, const torch::Tensor& mean, const torch::Tensor& var,
                               double eps, double count, const CrossRankSum* sum) {
    ctx->save_for_backward({x, weight, mean, var});
    ctx->saved_data["eps"] = eps;
    ctx->saved_data["count"] = count;
    ctx->saved_data["sum"] = reinterpret_cast<std::int64_t>(sum);
    // Eval-mode batch_norm normalises with the statistics it is given: here the global batch's.
    return torch::batch_norm(x, weight, bias, mean, var, /*training=*/false, 0.0, eps, /*cudnn_enabled=*/false);
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &x = saved[0], &weight = saved[1], &mean = saved[2], &var = saved[3];
    const double eps = ctx->saved_data["eps"].toDouble();
    const double n = ctx->saved_data["count"].toDouble();
    const auto* sum = reinterpret_cast<const CrossRankSum*>(ctx->saved_data["sum"].toInt());
    const torch::Tensor g = grads[0].contiguous();
    const torch::Tensor invstd = torch::rsqrt(var + eps);
    // The statistics held fixed: dx_direct = g gamma / sigma, d gamma = sum(g x_hat), d beta = sum(g).
    auto [dx, dweight, dbias] = torch::native_batch_norm_backward(g, x, weight, mean, var, mean, invstd,
                                                                  /*train=*/false, eps, {true, true, true});
    torch::Tensor sums = torch::cat({dbias, dweight});  // this rank's sum(g), sum(g x_hat)
    (*sum)(sums);                                       // every rank's
    const int64_t C = x.size(1);
    const torch::Tensor sum_g = sums.narrow(0, 0, C), sum_gx = sums.narrow(0, C, C);
    // The part through the statistics: - gamma / sigma (sum(g) + x_hat sum(g x_hat)) / n
    //                                = - ((x - mean) a + b), per channel a and b (x - mean, not
    // x a - mean a, which cancels where the mean is large against the spread).
    const torch::Tensor scale = weight * invstd / n;
    const torch::Tensor a = scale * invstd * sum_gx;
    dx.sub_(torch::addcmul(scale * sum_g, x - mean, a));
    return {dx, dweight, dbias, {}, {}, {}, {}, {}};
  }
};

}  // namespace

torch::Tensor syncBatchNorm(const torch::Tensor& x, torch::nn::BatchNorm1dImpl& bn, const CrossRankSum& sum) {
  if (x.dim() != 2 || x.size(1) != bn.options.num_features())
    throw Error("syncBatchNorm: input must be [rows, " + std::to_string(bn.options.num_features()) + "]");
  const int64_t C = x.size(1);
  torch::Tensor mean, var;
  double count = 0.0;
  {
    torch::NoGradGuard no_grad;
    // This rank's statistics, shifted by the running mean (identical on every rank) so that the
    // sum of squares over the ranks does not cancel: sum (x - c) and sum (x - c)^2 per channel.
    // The 2 C + 1 values are combined in double: v + d^2 keeps v where d^2 is far larger.
    const auto dbl = x.options().dtype(torch::kDouble);
    const torch::Tensor shift = bn.running_mean.to(torch::kDouble);
    auto [v, m] = torch::var_mean(x, {0}, /*unbiased=*/false);
    const double rows = double(x.size(0));
    const torch::Tensor d = m.to(torch::kDouble) - shift;
    torch::Tensor stats = torch::cat({d * rows, (v.to(torch::kDouble) + d * d) * rows, torch::full({1}, rows, dbl)});
    sum(stats);
    count = stats[2 * C].item<double>();
    if (count < 2.0) throw Error("syncBatchNorm: fewer than 2 values per channel over all ranks");
    const torch::Tensor dm = stats.narrow(0, 0, C) / count;
    const torch::Tensor mean_d = shift + dm;
    const torch::Tensor var_d = (stats.narrow(0, C, C) / count - dm * dm).clamp_min(0.0);
    mean = mean_d.to(x.scalar_type());
    var = var_d.to(x.scalar_type());
    // The running statistics as torch::nn::BatchNorm1d updates them (unbiased variance).
    const double momentum = bn.options.momentum().value();
    bn.running_mean.mul_(1.0 - momentum).add_(mean, momentum);
    bn.running_var.mul_(1.0 - momentum).add_((var_d * (count / (count - 1.0))).to(x.scalar_type()), momentum);
    bn.num_batches_tracked.add_(1);
  }
  return SyncBatchNormFunction::apply(x, bn.weight, bn.bias, mean, var, bn.options.eps(), count, &sum);
}

}  // namespace pcl_pwclo::nn
