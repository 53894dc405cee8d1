// The fused inference kernels of the set convolutions and the attentive cost volume (Secs. 3.2
// and 3.3 of the paper): gather + add + ReLU, max over the neighbours, softmax-weighted pooling
// (Eqs. 3 and 5), each the value of the composed torch ops it replaces, in one pass.
#include "nn/fused_kernels.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "nn/ops.h"

namespace pcl_pwclo::nn {

namespace {
bool fusable(std::initializer_list<const torch::Tensor*> ts) {
  if (torch::GradMode::is_enabled()) return false;
  for (const auto* t : ts)
    if (t->defined() && (!t->device().is_cpu() || t->scalar_type() != torch::kFloat)) return false;
  return true;
}
}  // namespace

torch::Tensor gatherAddRelu(const torch::Tensor& source_in, const torch::Tensor& idx_in, const torch::Tensor& centre_in,
                            const torch::Tensor& pair_in, const torch::Tensor& scale_in,
                            const torch::Tensor& weight_in) {
  if (!fusable({&source_in, &centre_in, &pair_in, &scale_in, &weight_in}) || !idx_in.device().is_cpu()) {
    auto y = centre_in.unsqueeze(2) + groupPoints(source_in, idx_in);
    if (pair_in.defined()) y = y + pair_in;
    if (scale_in.defined()) y = y + scale_in * weight_in;
    return torch::relu(y);
  }
  const auto source = source_in.contiguous(), idx = idx_in.contiguous(), centre = centre_in.contiguous();
  const auto pair = pair_in.defined() ? pair_in.contiguous() : pair_in;
  const auto scale = scale_in.defined() ? scale_in.contiguous() : scale_in;
  const auto weight = weight_in.defined() ? weight_in.contiguous() : weight_in;
  const int64_t B = idx.size(0), M = idx.size(1), K = idx.size(2), N = source.size(1), C = source.size(2);
  const bool shared_centre = centre.size(0) == 1 && centre.size(1) == 1 && M * B > 1;
  auto out = torch::empty({B, M, K, C}, source.options());
  const float* src = source.data_ptr<float>();
  const float* ctr = centre.data_ptr<float>();
  const float* pr = pair.defined() ? pair.data_ptr<float>() : nullptr;
  const float* sc = scale.defined() ? scale.data_ptr<float>() : nullptr;
  const float* wt = weight.defined() ? weight.data_ptr<float>() : nullptr;
  const int64_t* ix = idx.data_ptr<int64_t>();
  float* o = out.data_ptr<float>();
  at::parallel_for(0, B * M, 16, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      const int64_t b = r / M;
      const float* c = shared_centre ? ctr : ctr + r * C;
      for (int64_t k = 0; k < K; ++k) {
        const int64_t pk = r * K + k;
        const float* s = src + (b * N + ix[pk]) * C;
        float* d = o + pk * C;
        if (sc && pr) {
          const float* p = pr + pk * C;
          const float n = sc[pk];
          for (int64_t j = 0; j < C; ++j) d[j] = std::max(0.f, s[j] + c[j] + p[j] + n * wt[j]);
        } else if (sc) {  // n * w[j] as the GEMM of inner size 1 forms it, then the sum as with a pair
          const float n = sc[pk];
          for (int64_t j = 0; j < C; ++j) d[j] = std::max(0.f, s[j] + c[j] + n * wt[j]);
        } else if (pr) {
          const float* p = pr + pk * C;
          for (int64_t j = 0; j < C; ++j) d[j] = std::max(0.f, s[j] + c[j] + p[j]);
        } else {
          for (int64_t j = 0; j < C; ++j) d[j] = std::max(0.f, c[j] + s[j]);
        }
      }
    }
  });
  return out;
}

namespace {
// Max over K with its arg-max kept (first of equal maxima; the first NaN, which stays, as libtorch's
// max), for training: one pass forward, and a
// backward that writes the gradient into the K rows in one pass (what x.max(2)'s backward does as
// zeros + scatter), the same values and gradients. x [B, M, K, C] contiguous CPU float.
struct MaxOverNeighboursFn : torch::autograd::Function<MaxOverNeighboursFn> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x) {
    const int64_t B = x.size(0), M = x.size(1), K = x.size(2), C = x.size(3);
    auto out = torch::empty({B, M, C}, x.options());
    auto arg = torch::empty({B, M, C}, x.options().dtype(torch::kInt));
    const float* p = x.data_ptr<float>();
    float* o = out.data_ptr<float>();
    int32_t* a = arg.data_ptr<int32_t>();
    at::parallel_for(0, B * M, 16, [&](int64_t r0, int64_t r1) {
      for (int64_t r = r0; r < r1; ++r) {
        float* d = o + r * C;
        int32_t* ar = a + r * C;
        const float* s = p + r * K * C;
        for (int64_t j = 0; j < C; ++j) d[j] = s[j], ar[j] = 0;
        for (int64_t k = 1; k < K; ++k)
          for (int64_t j = 0; j < C; ++j) {
            const bool more = s[k * C + j] > d[j] || s[k * C + j] != s[k * C + j];  // a NaN wins, as in max()
            d[j] = more ? s[k * C + j] : d[j];
            ar[j] = more ? int32_t(k) : ar[j];
          }
      }
    });
    ctx->save_for_backward({arg});
    ctx->saved_data["K"] = K;
    return out;
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad) {
    const auto arg = ctx->get_saved_variables()[0];
    const auto g = grad[0].contiguous();
    const int64_t B = arg.size(0), M = arg.size(1), C = arg.size(2), K = ctx->saved_data["K"].toInt();
    auto gx = torch::empty({B, M, K, C}, g.options());
    const float* gg = g.data_ptr<float>();
    const int32_t* a = arg.data_ptr<int32_t>();
    float* d = gx.data_ptr<float>();
    at::parallel_for(0, B * M, 16, [&](int64_t r0, int64_t r1) {
      for (int64_t r = r0; r < r1; ++r)
        for (int64_t k = 0; k < K; ++k) {
          float* dr = d + (r * K + k) * C;
          for (int64_t j = 0; j < C; ++j) dr[j] = a[r * C + j] == k ? gg[r * C + j] : 0.f;
        }
    });
    return {gx};
  }
};
}  // namespace

torch::Tensor maxOverNeighbours(const torch::Tensor& x_in) {
  if (torch::GradMode::is_enabled() && x_in.requires_grad() && x_in.device().is_cpu() &&
      x_in.scalar_type() == torch::kFloat && x_in.size(2) <= std::numeric_limits<int32_t>::max())
    return MaxOverNeighboursFn::apply(x_in.contiguous());
  if (!fusable({&x_in})) return std::get<0>(x_in.max(2));
  const auto x = x_in.contiguous();
  const int64_t B = x.size(0), M = x.size(1), K = x.size(2), C = x.size(3);
  auto out = torch::empty({B, M, C}, x.options());
  const float* p = x.data_ptr<float>();
  float* o = out.data_ptr<float>();
  at::parallel_for(0, B * M, 16, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      float* d = o + r * C;
      const float* s = p + r * K * C;
      for (int64_t j = 0; j < C; ++j) d[j] = s[j];
      for (int64_t k = 1; k < K; ++k)
        for (int64_t j = 0; j < C; ++j) d[j] = std::max(d[j], s[k * C + j]);
    }
  });
  return out;
}

torch::Tensor attentionPool(const torch::Tensor& logits_in, const torch::Tensor& values_in,
                            const torch::Tensor& idx_in) {
  if (!fusable({&logits_in, &values_in}) || (idx_in.defined() && !idx_in.device().is_cpu())) {
    const auto v = idx_in.defined() ? groupPoints(values_in, idx_in) : values_in;
    return (torch::softmax(logits_in, 2) * v).sum(2);
  }
  const auto logits = logits_in.contiguous(), values = values_in.contiguous();
  const auto idx = idx_in.defined() ? idx_in.contiguous() : idx_in;
  const int64_t B = logits.size(0), M = logits.size(1), K = logits.size(2), C = logits.size(3);
  const int64_t N = idx.defined() ? values.size(1) : 0;
  auto out = torch::empty({B, M, C}, logits.options());
  const float* lg = logits.data_ptr<float>();
  const float* vv = values.data_ptr<float>();
  const int64_t* ix = idx.defined() ? idx.data_ptr<int64_t>() : nullptr;
  float* o = out.data_ptr<float>();
  at::parallel_for(0, B * M, 16, [&](int64_t r0, int64_t r1) {
    std::vector<float> mx(C), den(C), num(C);
    for (int64_t r = r0; r < r1; ++r) {
      const int64_t b = r / M;
      const float* l = lg + r * K * C;
      for (int64_t j = 0; j < C; ++j) mx[j] = l[j];
      for (int64_t k = 1; k < K; ++k)
        for (int64_t j = 0; j < C; ++j) mx[j] = std::max(mx[j], l[k * C + j]);
      std::fill(den.begin(), den.end(), 0.f);
      std::fill(num.begin(), num.end(), 0.f);
      for (int64_t k = 0; k < K; ++k) {
        const float* v = ix ? vv + (b * N + ix[r * K + k]) * C : vv + (r * K + k) * C;
        for (int64_t j = 0; j < C; ++j) {
          const float e = std::exp(l[k * C + j] - mx[j]);
          den[j] += e;
          num[j] += e * v[j];
        }
      }
      for (int64_t j = 0; j < C; ++j) o[r * C + j] = num[j] / den[j];
    }
  });
  return out;
}

}  // namespace pcl_pwclo::nn
