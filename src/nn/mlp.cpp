// Shared MLPs (docs/spec/network-spec.md §1.1) with the exact split first layer and BatchNorm
// folding.
#include "nn/mlp.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <atomic>

#include "nn/fused_kernels.h"
#include "nn/ops.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::nn {
namespace {
std::atomic<int64_t> g_flops{0};
// x [..., in] W^T + b; with `fuse_relu` (inference) the bias and ReLU go in one in-place pass
// over the GEMM's output.
torch::Tensor countedLinear(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b,
                            bool fuse_relu = false) {
  const int64_t rows = x.numel() / x.size(-1);
  g_flops += 2 * rows * w.size(0) * w.size(1);
  auto shape = x.sizes().vec();
  shape.back() = w.size(0);
  auto y = torch::mm(x.reshape({rows, x.size(-1)}), w.t());
  if (!fuse_relu || torch::GradMode::is_enabled() || !y.device().is_cpu() || y.scalar_type() != torch::kFloat)
    return fuse_relu ? torch::relu(y + b).view(shape) : (y + b).view(shape);
  const auto bc = b.contiguous();
  const int64_t C = w.size(0);
  float* d = y.data_ptr<float>();
  const float* bb = bc.data_ptr<float>();
  at::parallel_for(0, rows, 256, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r)
      for (int64_t j = 0; j < C; ++j) d[r * C + j] = std::max(0.f, d[r * C + j] + bb[j]);
  });
  return y.view(shape);
}
torch::Tensor countedMatmul(const torch::Tensor& x, const torch::Tensor& wt) {
  g_flops += 2 * (x.numel() / x.size(-1)) * wt.size(0) * wt.size(1);
  return torch::matmul(x, wt);
}
}  // namespace

int64_t flopCount() {
  return g_flops.load();
}
void resetFlopCount() {
  g_flops = 0;
}
void addFlops(int64_t f) {
  g_flops += f;
}

SharedMlpImpl::SharedMlpImpl(const SharedMlpOptions& o) : options(o) {
  int64_t in = o.in_channels();
  for (size_t i = 0; i < o.widths().size(); ++i) {
    const int64_t out = o.widths()[i];
    fc.push_back(register_module("fc" + std::to_string(i), torch::nn::Linear(in, out)));
    bn.push_back(register_module(
        "bn" + std::to_string(i),
        torch::nn::BatchNorm1d(torch::nn::BatchNormOptions(out).eps(o.bn_eps()).momentum(o.bn_momentum()))));
    in = out;
  }
  initXavier(*this);
}

void SharedMlpImpl::layerWeights(size_t i, torch::Tensor& w, torch::Tensor& b) const {
  w = fc[i]->weight;
  b = fc[i]->bias;
  if (fold_batchnorm && !is_training()) {
    auto s = bn[i]->weight / torch::sqrt(bn[i]->running_var + bn[i]->options.eps());
    w = w * s.unsqueeze(1);
    b = (b - bn[i]->running_mean) * s + bn[i]->bias;
  }
}

torch::Tensor SharedMlpImpl::finish(size_t i, torch::Tensor y) {
  if (!(fold_batchnorm && !is_training())) {
    const auto shape = y.sizes().vec();
    const auto rows = y.reshape({-1, shape.back()});
    auto z = cross_rank_sum && is_training() ? syncBatchNorm(rows, *bn[i], cross_rank_sum) : bn[i]->forward(rows);
    // In place on BatchNorm's fresh output (its backward keeps the input, not the output), before
    // the view: one pass and no buffer more.
    return torch::relu_(z).view(shape);
  }
  return torch::relu(y);
}

torch::Tensor SharedMlpImpl::rest(torch::Tensor h) {
  const bool folded = fold_batchnorm && !is_training();
  for (size_t i = 1; i < fc.size(); ++i) {
    torch::Tensor w, b;
    layerWeights(i, w, b);
    h = folded ? countedLinear(h, w, b, true) : finish(i, countedLinear(h, w, b));
  }
  return h;
}

torch::Tensor SharedMlpImpl::forward(const torch::Tensor& x) {
  torch::Tensor w, b;
  layerWeights(0, w, b);
  const bool folded = fold_batchnorm && !is_training();
  return rest(folded ? countedLinear(x, w, b, true) : finish(0, countedLinear(x, w, b)));
}

namespace {
// The parts' channels must add up to the first layer's input channels.
void checkPartChannels(const std::vector<PairPart>& parts, int64_t expected) {
  int64_t total = 0;
  for (const auto& p : parts) total += p.channels();
  if (total != expected)
    throw Error("SharedMlp: input parts have " + std::to_string(total) + " channels, the layer expects " +
                std::to_string(expected));
}

// The plain first layer: the parts materialised per (point, neighbour) pair, concatenated and
// multiplied (before BatchNorm and ReLU).
torch::Tensor concatenatedFirstLayer(const std::vector<PairPart>& parts, const torch::Tensor& idx,
                                     const torch::Tensor& w, const torch::Tensor& b) {
  const int64_t B = idx.size(0), M = idx.size(1), K = idx.size(2);
  std::vector<torch::Tensor> cat;
  for (const auto& p : parts) {
    switch (p.kind) {
      case PairPart::Kind::Pair:
        cat.push_back(p.a);
        break;
      case PairPart::Kind::Centre:
        cat.push_back(p.a.unsqueeze(2).expand({B, M, K, p.channels()}));
        break;
      case PairPart::Kind::Source:
        cat.push_back(groupPoints(p.a, idx));
        break;
      case PairPart::Kind::Offset:
        cat.push_back(groupPoints(p.a, idx) - p.b.unsqueeze(2));
        break;
    }
  }
  return countedLinear(torch::cat(cat, -1), w, b);
}

// The split first layer's products W_part x_part, summed by where they vary: per centre (with the
// bias), per source point (still to be gathered) and per pair. With `outer`, a one-channel pair
// part is kept as its scale and weight column for the fused kernel instead of multiplied.
struct SplitProducts {
  torch::Tensor centre, source, pair;
  torch::Tensor pair_scale, pair_weight;
};

SplitProducts splitProducts(const std::vector<PairPart>& parts, const torch::Tensor& w, const torch::Tensor& b,
                            bool outer) {
  SplitProducts out;
  out.centre = b.view({1, 1, -1});
  // s is a fresh product: without autograd, sum in place (with it, s is a view of the product,
  // where autograd's in-place handling costs more than the pass it saves).
  const bool grad = torch::GradMode::is_enabled();
  auto acc = [grad](torch::Tensor& s, const torch::Tensor& v) { s = !s.defined() ? v : grad ? s + v : s.add_(v); };
  int64_t col = 0;
  for (const auto& p : parts) {
    const auto wp = w.narrow(1, col, p.channels());
    col += p.channels();
    switch (p.kind) {
      case PairPart::Kind::Pair:
        if (outer && p.channels() == 1 && !out.pair_scale.defined()) {
          out.pair_scale = p.a;
          out.pair_weight = wp.reshape({-1});
          addFlops(2 * p.a.numel() * wp.size(0));
        } else {
          acc(out.pair, countedMatmul(p.a, wp.t()));
        }
        break;
      case PairPart::Kind::Centre:
        out.centre = out.centre + countedMatmul(p.a, wp.t());
        break;
      case PairPart::Kind::Source:
        acc(out.source, countedMatmul(p.a, wp.t()));
        break;
      case PairPart::Kind::Offset:
        acc(out.source, countedMatmul(p.a, wp.t()));
        out.centre = out.centre - countedMatmul(p.b, wp.t());
        break;
    }
  }
  return out;
}

// relu(pair + centre) in place on the fresh per-pair product pair [B, M, K, C] (contiguous, float):
// one pass. centre is [B, M, C] or [1, 1, C].
void addCentreReluInPlace(torch::Tensor& pair, const torch::Tensor& centre, int64_t rows, int64_t K, int64_t C) {
  const auto c = centre.contiguous();
  const bool shared = c.size(0) == 1 && c.size(1) == 1;
  float* d = pair.data_ptr<float>();
  const float* cc = c.data_ptr<float>();
  at::parallel_for(0, rows, 16, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      const float* cr = shared ? cc : cc + r * C;
      for (int64_t k = 0; k < K; ++k) {
        float* dr = d + (r * K + k) * C;
        for (int64_t j = 0; j < C; ++j) dr[j] = std::max(0.f, dr[j] + cr[j]);
      }
    }
  });
}

// The split products summed per pair, [B, M, K, C] (before BatchNorm and ReLU): the per-centre
// sum broadcast over the neighbours, plus the gathered per-source sum and the per-pair one.
torch::Tensor sumPerPair(const SplitProducts& s, const torch::Tensor& idx, int64_t C) {
  const int64_t B = idx.size(0), M = idx.size(1), K = idx.size(2);
  torch::Tensor y = s.centre.unsqueeze(2);  // [B, M, 1, out] (or [1, 1, 1, out])
  if (s.source.defined()) y = y + groupPoints(s.source, idx);
  if (s.pair.defined()) y = y + s.pair;
  y = y.expand({B, M, K, C});
  if (!s.source.defined() && !s.pair.defined()) y = y.contiguous();
  return y;
}
}  // namespace

torch::Tensor SharedMlpImpl::forward(const std::vector<PairPart>& parts, const torch::Tensor& idx) {
  checkPartChannels(parts, options.in_channels());
  torch::Tensor w, b;
  layerWeights(0, w, b);
  if (!split_first_layer) return rest(finish(0, concatenatedFirstLayer(parts, idx, w, b)));
  return splitForward(parts, idx, w, b);
}

torch::Tensor SharedMlpImpl::splitForward(const std::vector<PairPart>& parts, const torch::Tensor& idx,
                                          const torch::Tensor& w, const torch::Tensor& b) {
  // W x = sum over parts of W_part x_part; per-point parts once per point (Sec. "split").
  const bool grad = torch::GradMode::is_enabled();
  const bool fused = fold_batchnorm && !is_training() && !grad && b.is_cpu() && b.scalar_type() == torch::kFloat;
  // A one-channel pair part (|q_k - p_i| of Eqs. 2 and 4) beside a source part: its product is an
  // outer product, which the fused kernel forms on the fly (no [B, M, K, C] in memory).
  const bool outer = fused && std::any_of(parts.begin(), parts.end(), [](const PairPart& p) {
                       return p.kind == PairPart::Kind::Source || p.kind == PairPart::Kind::Offset;
                     });
  SplitProducts s = splitProducts(parts, w, b, outer);
  if (fused && s.source.defined())  // gather + add + ReLU
    return rest(gatherAddRelu(s.source, idx, s.centre, s.pair, s.pair_scale, s.pair_weight));
  if (fused && s.pair.defined() && s.pair.is_contiguous()) {
    // relu(pair + centre) in place on the fresh per-pair product: one pass.
    addCentreReluInPlace(s.pair, s.centre, idx.size(0) * idx.size(1), idx.size(2), w.size(0));
    return rest(s.pair);
  }
  return rest(finish(0, sumPerPair(s, idx, w.size(0))));
}

namespace {
// Visits `m` and every module below it (children() needs no shared_from_this, so this also works
// inside constructors).
void visit(torch::nn::Module& m, const std::function<void(torch::nn::Module&)>& f) {
  f(m);
  for (auto& c : m.children()) visit(*c, f);
}
}  // namespace

void initXavier(torch::nn::Module& module) {
  torch::NoGradGuard guard;
  visit(module, [](torch::nn::Module& m) {
    if (auto* lin = dynamic_cast<torch::nn::LinearImpl*>(&m)) {
      torch::nn::init::xavier_uniform_(lin->weight);
      torch::nn::init::zeros_(lin->bias);
    }
  });
}

void setFastPaths(torch::nn::Module& module, bool split, bool fold) {
  visit(module, [&](torch::nn::Module& m) {
    if (auto* mlp = dynamic_cast<SharedMlpImpl*>(&m)) {
      mlp->split_first_layer = split;
      mlp->fold_batchnorm = fold;
    }
  });
}

void setCrossRankSum(torch::nn::Module& module, const CrossRankSum& sum) {
  visit(module, [&](torch::nn::Module& m) {
    if (auto* mlp = dynamic_cast<SharedMlpImpl*>(&m)) mlp->cross_rank_sum = sum;
  });
}

void setBatchNormMomentum(torch::nn::Module& module, double momentum) {
  visit(module, [&](torch::nn::Module& m) {
    if (auto* bn = dynamic_cast<torch::nn::BatchNorm1dImpl*>(&m)) bn->options.momentum(momentum);
  });
}

}  // namespace pcl_pwclo::nn
