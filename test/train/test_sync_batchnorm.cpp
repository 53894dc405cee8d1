// Synchronised BatchNorm for data-parallel training (src/nn/sync_batchnorm.h, CrossRankBatchNorm in
// src/train/distributed.h): with one rank it is libtorch's BatchNorm; with two ranks (threads over
// c10d Gloo, as pwclo_train --nproc 2) of half a batch each, the whole network computes what one
// process computes on the whole batch: losses, every gradient and the running statistics. Without
// the synchronisation the gradients differ, which shows the comparison can fail.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstdlib>
#include <thread>
#include <vector>

#include "nn/fused_kernels.h"
#include "nn/loss.h"
#include "nn/mlp.h"
#include "nn/pwclo_net.h"
#include "nn/sync_batchnorm.h"
#include "nn/weights_io.h"
#include "nn_test_util.h"
#include "test_util.h"
#include "train/distributed.h"

using namespace pcl_pwclo::nn;

namespace {

// max |a - b| / max(max |b|, floor): the largest error relative to the tensor's scale.
double relativeError(const torch::Tensor& a, const torch::Tensor& b, double floor = 0.0) {
  const double scale = std::max(b.abs().max().item<double>(), floor);
  return (a - b).abs().max().item<double>() / (scale > 0 ? scale : 1.0);
}

// The worst gradient error of `got` against `want`, each tensor relative to its own scale or, for a
// tensor whose gradient is near 0 (the bias of a linear layer before BatchNorm: exactly 0 in exact
// arithmetic, rounding noise in float), to a thousandth of the network's largest gradient.
double worstGradientError(const std::vector<torch::Tensor>& got, const std::vector<torch::Tensor>& want) {
  double largest = 0, worst = 0;
  for (const auto& g : want) largest = std::max(largest, g.abs().max().item<double>());
  for (size_t i = 0; i < want.size(); ++i) worst = std::max(worst, relativeError(got[i], want[i], 1e-3 * largest));
  return worst;
}

struct Step {
  double loss = 0;
  std::vector<torch::Tensor> grads, buffers;
};

// One training step's loss, gradients and BatchNorm buffers of `net` on pairs [from, from + count).
Step trainStep(PwcloNet& net, const torch::Tensor& pc1, const torch::Tensor& pc2, const torch::Tensor& q,
               const torch::Tensor& t, int64_t from, int64_t count, pcl_pwclo::Distributed* dist, bool sync) {
  net->train();
  net->zero_grad();
  auto slice = [&](const torch::Tensor& x) { return x.narrow(0, from, count); };
  Step s;
  {
    std::unique_ptr<pcl_pwclo::CrossRankBatchNorm> guard;
    if (dist && sync) guard = std::make_unique<pcl_pwclo::CrossRankBatchNorm>(*net, *dist);
    const auto out = net->forward(net->encode(slice(pc1)), net->encode(slice(pc2)));
    const auto loss = net->loss->forward(out, slice(q), slice(t)).total;
    loss.backward();
    s.loss = loss.item<double>();
  }
  if (dist) dist->allReduceGradients(*net);
  for (const auto& p : net->parameters()) s.grads.push_back(p.grad().clone());
  for (const auto& b : net->buffers()) s.buffers.push_back(b.clone());
  return s;
}

}  // namespace

TEST(SyncBatchNorm, OneRankIsLibtorchsBatchNorm) {
  torch::manual_seed(3);
  // Channels of several scales, some far from zero mean (the statistics' sum of squares would
  // cancel in float; they are combined in double).
  const auto x = torch::randn({300, 5}) * torch::tensor({1.f, 0.5f, 2.f, 1.f, 0.5f}) +
                 torch::tensor({0.f, 20.f, -3.f, 100.f, 1.f});
  const auto g = torch::randn({300, 5});
  auto options = torch::nn::BatchNormOptions(5).eps(1e-3).momentum(0.3);
  torch::nn::BatchNorm1d ref(options), lib(options), syn(options);
  {
    torch::NoGradGuard ng;
    ref->weight.uniform_(0.5, 2.0);
    ref->bias.uniform_(-1.0, 1.0);
    lib->weight.copy_(ref->weight);
    lib->bias.copy_(ref->bias);
    syn->weight.copy_(ref->weight);
    syn->bias.copy_(ref->bias);
  }
  ref->to(torch::kDouble);  // the reference: libtorch's BatchNorm in double precision
  const CrossRankSum one_rank = [](torch::Tensor&) {};
  for (int step = 0; step < 2; ++step) {  // the second step shifts by a running mean that is not 0
    const auto xr = x.to(torch::kDouble).requires_grad_(true);
    const auto xl = x.clone().requires_grad_(true), xs = x.clone().requires_grad_(true);
    for (auto* m : {&ref, &lib, &syn}) (*m)->zero_grad();
    const auto yr = ref->forward(xr), yl = lib->forward(xl), ys = syncBatchNorm(xs, *syn, one_rank);
    (yr * g.to(torch::kDouble)).sum().backward();
    (yl * g).sum().backward();
    (ys * g).sum().backward();
    // Within what libtorch's own float BatchNorm achieves against the double one (printed).
    std::printf("step %d: libtorch float / syncBatchNorm against double: y %.1e / %.1e, dx %.1e / %.1e\n", step,
                relativeError(yl.to(torch::kDouble), yr), relativeError(ys.to(torch::kDouble), yr),
                relativeError(xl.grad().to(torch::kDouble), xr.grad()),
                relativeError(xs.grad().to(torch::kDouble), xr.grad()));
    auto near = [](const torch::Tensor& a, const torch::Tensor& b, double tol) {
      return relativeError(a.to(torch::kDouble), b) < tol;
    };
    EXPECT_TRUE(near(ys, yr, 1e-5)) << "step " << step;
    EXPECT_TRUE(near(xs.grad(), xr.grad(), 1e-4)) << "step " << step;
    EXPECT_TRUE(near(syn->weight.grad(), ref->weight.grad(), 1e-5)) << "step " << step;
    EXPECT_TRUE(near(syn->bias.grad(), ref->bias.grad(), 1e-6)) << "step " << step;
    EXPECT_TRUE(near(syn->running_mean, ref->running_mean, 1e-6)) << "step " << step;
    EXPECT_TRUE(near(syn->running_var, ref->running_var, 1e-5)) << "step " << step;
  }
  EXPECT_EQ(syn->num_batches_tracked.item<int64_t>(), 2);
  EXPECT_PWCLO_ERROR(syncBatchNorm(torch::zeros({4, 3}), *syn, one_rank), "must be [rows, 5]");
}

TEST(SyncBatchNorm, TwoRanksOfHalfABatchTrainAsOneProcessOnTheWholeBatch) {
  pcl_pwclo::test_util::TempDir dir;
  auto config = ModelConfig::reduced(256);
  config.dropout = 0.0;  // the pose heads' dropout draws differ between the runs
  torch::manual_seed(5);
  PwcloNet single(config);
  const auto pc1 = pcl_pwclo::test_util::cloud(4, 256, 11), pc2 = pcl_pwclo::test_util::cloud(4, 256, 12);
  const auto q = torch::nn::functional::normalize(torch::tensor({{1.f, 0.01f, -0.02f, 0.03f}}).repeat({4, 1}),
                                                  torch::nn::functional::NormalizeFuncOptions().dim(1));
  const auto t = torch::randn({4, 3});
  PwcloNet initial(config);  // the weights and BatchNorm buffers before the step, for every run below
  copyWeights(single, initial);
  const Step whole = trainStep(single, pc1, pc2, q, t, 0, 4, nullptr, false);
  // The same step in double precision: what float rounding alone costs a whole-network gradient.
  PwcloNet exact(config);
  copyWeights(initial, exact);
  exact->to(torch::kDouble);
  auto dbl = [](const torch::Tensor& x) { return x.to(torch::kDouble); };
  const Step whole_d = trainStep(exact, dbl(pc1), dbl(pc2), dbl(q), dbl(t), 0, 4, nullptr, false);
  std::vector<torch::Tensor> whole_f;
  for (const auto& g : whole_d.grads) whole_f.push_back(g.to(torch::kFloat));
  // The float step runs the training kernels (maxOverNeighbours' own arg-max, ReLU in place after
  // BatchNorm); the double one libtorch's max and the composed ops: the same step to float rounding.
  const double float_vs_double = worstGradientError(whole.grads, whole_f);
  std::printf("one float process against double: gradients %.2e\n", float_vs_double);
  EXPECT_NEAR(whole.loss, whole_d.loss, 1e-4 * std::abs(whole_d.loss));
  EXPECT_LT(float_vs_double, 2e-3);

  auto run = [&](bool sync, int round) {
    setenv("PWCLO_DIST_FILE", dir.file("rendezvous" + std::to_string(round)).c_str(), 1);
    std::vector<Step> steps(2);
    std::vector<PwcloNet> nets;
    for (int r = 0; r < 2; ++r) {
      nets.emplace_back(config);
      copyWeights(initial, nets.back());
    }
    auto rank = [&](int r) {
      pcl_pwclo::Distributed dist(r, 2);
      steps[r] = trainStep(nets[r], pc1, pc2, q, t, 2 * r, 2, &dist, sync);
    };
    std::thread t0(rank, 0), t1(rank, 1);
    t0.join();
    t1.join();
    unsetenv("PWCLO_DIST_FILE");
    return steps;
  };

  const std::vector<Step> synced = run(true, 0);
  // The loss is a mean over the pairs: one process's is the mean of the two ranks'.
  EXPECT_NEAR(0.5 * (synced[0].loss + synced[1].loss), whole.loss, 1e-4 * std::abs(whole.loss));
  ASSERT_EQ(synced[0].grads.size(), whole.grads.size());
  for (size_t i = 0; i < whole.grads.size(); ++i)
    EXPECT_TRUE(torch::equal(synced[0].grads[i], synced[1].grads[i]));  // all-reduced
  // Float rounding alone moves one process's gradients by up to 6.7e-4 of a tensor's scale from the
  // double-precision step (printed); two synchronised ranks, summing in another order, stay within
  // 5e-3 of either (measured 1.6e-3). Each rank's own statistics miss by far more (below).
  const double worst = worstGradientError(synced[0].grads, whole.grads);
  EXPECT_LT(worst, 5e-3) << "worst gradient error relative to its tensor's scale";
  EXPECT_LT(worstGradientError(synced[0].grads, whole_f), 5e-3) << "against the double-precision step";
  double worst_buffer = 0;
  for (size_t i = 0; i < whole.buffers.size(); ++i) {
    if (!whole.buffers[i].is_floating_point()) {
      EXPECT_TRUE(torch::equal(synced[0].buffers[i], whole.buffers[i]));  // num_batches_tracked
      continue;
    }
    worst_buffer = std::max(worst_buffer, relativeError(synced[0].buffers[i], whole.buffers[i]));
    EXPECT_TRUE(torch::equal(synced[0].buffers[i], synced[1].buffers[i]));  // every rank the same
  }
  EXPECT_LT(worst_buffer, 1e-4) << "worst running statistic error";
  std::printf("two synchronised ranks against one process: gradients %.2e, running statistics %.2e\n", worst,
              worst_buffer);
  std::printf("two synchronised ranks against double: gradients %.2e\n", worstGradientError(synced[0].grads, whole_f));
  // Each rank's own statistics (no synchronisation): another computation, by far more than the tolerance.
  const std::vector<Step> local = run(false, 1);
  const double worst_local = worstGradientError(local[0].grads, whole.grads);
  std::printf("two ranks with their own statistics: gradients %.2e\n", worst_local);
  EXPECT_GT(worst_local, 0.1);
}
