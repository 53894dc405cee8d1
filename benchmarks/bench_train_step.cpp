// The training step of PWCLO-Net on this machine (issue 16, item 1): samples/s and where a step's
// time goes — forward by stage (the network's StageTimes: pyramid of both clouds, initial cost
// volume, E^3, mask + pose at l3, and per refinement level the warp + cost volume, up-conv +
// embedding + mask, pose), the loss (Eqs. 14-15), backward (all modules together: libtorch's
// autograd runs them as one graph) and the Adam step — and, with --dataset, the data loader alone
// (PairLoader at the same batch size and workers: it must stay off the critical path). Synthetic
// LiDAR-like clouds, train mode, the paper's model scaled to N (ModelConfig::reduced). Prints
// figures; not a timed test. Run it once per thread count (libtorch's pool is process-wide). With
// --ops, S more steps run under libtorch's profiler and the operators with the most self time are
// printed: what share of a step the matrix products (aten::mm) take, and so how far any change to
// the rest could go (docs/experiments.md, "Training throughput and memory").
//
//   bench_train_step [--threads T] [--points 2048,8192] [--batch 1,4,8] [--steps S] [--dataset ROOT] [--ops]
#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "nn/pwclo_net.h"
#include "pcl_pwclo/dataset/pair_loader.h"
#include "pcl_pwclo/nn/pose_estimator.h"
#include "pcl_pwclo/util/clock.h"
#include "util/blas_kernels.h"

using namespace pcl_pwclo::nn;
using pcl_pwclo::nowMs;

namespace {
torch::Tensor scans(int64_t b, int64_t n, int seed) {
  torch::manual_seed(seed);
  // LiDAR-like: ranges 2-30 m around the sensor, heights -1.1..3 m (above the ground removal).
  auto a = torch::rand({b, n}) * 6.2831853, r = 2.0 + torch::rand({b, n}) * 28.0, z = torch::rand({b, n}) * 4.1 - 1.1;
  return torch::stack({r * torch::cos(a), r * torch::sin(a), z}, -1).to(torch::kFloat);
}
std::vector<int64_t> parseList(const std::string& s) {
  std::vector<int64_t> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(std::stoll(item));
  return out;
}

struct StepTimes {
  std::map<std::string, double> forward;  ///< by stage, summed over the measured steps
  std::vector<std::string> order;
  double forward_ms = 0, loss_ms = 0, backward_ms = 0, optimiser_ms = 0, step_ms = 0;
};

// One training setup: the paper's model scaled to N in train mode, Adam, a fixed batch of
// LiDAR-like pairs with the identity as ground truth.
struct Setup {
  Setup(int64_t n, int64_t batch)
      : net((torch::manual_seed(1), PwcloNet(ModelConfig::reduced(int(n))))),
        opt(net->parameters(), torch::optim::AdamOptions(1e-4)),
        pc1(scans(batch, n, 1)),
        pc2(scans(batch, n, 2)),
        q_gt(torch::zeros({batch, 4})),
        t_gt(torch::zeros({batch, 3})) {
    net->train();
    q_gt.select(1, 0).fill_(1.0);
  }
  PwcloNet net;
  torch::optim::Adam opt;
  torch::Tensor pc1, pc2, q_gt, t_gt;
};

StepTimes measure(int64_t n, int64_t batch, int steps) {
  Setup setup(n, batch);
  PwcloNet& net = setup.net;
  torch::optim::Adam& opt = setup.opt;
  const torch::Tensor &pc1 = setup.pc1, &pc2 = setup.pc2, &q_gt = setup.q_gt, &t_gt = setup.t_gt;
  StepTimes t;
  for (int s = -1; s < steps; ++s) {  // step -1 warms up
    StageTimes stages;
    net->setProfile(s >= 0 ? &stages : nullptr);
    const double t0 = nowMs();
    opt.zero_grad();
    const PwcloOutput out = net->forward(pc1, pc2);
    const double t1 = nowMs();
    const LossTerms L = net->loss->forward(out, q_gt, t_gt);
    const double t2 = nowMs();
    L.total.backward();
    const double t3 = nowMs();
    opt.step();
    const double t4 = nowMs();
    net->setProfile(nullptr);
    if (s < 0) continue;
    for (const auto& [name, ms] : stages.ms) {
      if (!t.forward.count(name)) t.order.push_back(name);
      t.forward[name] += ms;
    }
    t.forward_ms += t1 - t0;
    t.loss_ms += t2 - t1;
    t.backward_ms += t3 - t2;
    t.optimiser_ms += t4 - t3;
    t.step_ms += t4 - t0;
  }
  return t;
}

double loaderMsPerBatch(const std::string& root, int64_t n, int64_t batch, int batches) {
  pcl_pwclo::PreprocessOptions pre;
  pre.num_points = int(n);
  pcl_pwclo::PairDataset data(root, {"00"}, pre);
  pcl_pwclo::PairLoaderOptions lo;
  lo.batch_size = std::size_t(batch);
  pcl_pwclo::PairLoader loader(data, lo);
  loader.next();  // the workers' start
  const double t0 = nowMs();
  for (int i = 0; i < batches; ++i) loader.next();
  return (nowMs() - t0) / batches;
}

// The same training step as measure(), `steps` times under libtorch's (legacy) profiler: each
// operator's self time (its own time less that of the operators it called), per step.
void printOperatorShares(int64_t n, int64_t batch, int steps) {
  namespace prof = torch::autograd::profiler;
  Setup setup(n, batch);
  PwcloNet& net = setup.net;
  torch::optim::Adam& opt = setup.opt;
  const torch::Tensor &pc1 = setup.pc1, &pc2 = setup.pc2, &q_gt = setup.q_gt, &t_gt = setup.t_gt;
  auto step = [&] {
    opt.zero_grad();
    net->loss->forward(net->forward(pc1, pc2), q_gt, t_gt).total.backward();
    opt.step();
  };
  step();  // warm-up
  prof::enableProfilerLegacy(torch::profiler::impl::ProfilerConfig(torch::profiler::impl::ProfilerState::CPU));
  for (int s = 0; s < steps; ++s) step();
  const auto lists = prof::disableProfilerLegacy();
  std::map<std::string, double> self_us;
  double total_us = 0;
  for (const auto& events : lists) {
    std::vector<std::pair<const prof::LegacyEvent*, double>> open;  // (push event, its children's time)
    for (const auto& e : events) {
      if (e.kindStr() == "push") {
        open.emplace_back(&e, 0.0);
      } else if (e.kindStr() == "pop" && !open.empty()) {
        const auto [push, children] = open.back();
        open.pop_back();
        const double us = push->cpuElapsedUs(e);
        self_us[push->name()] += us - children;
        (open.empty() ? total_us : open.back().second) += us;
      }
    }
  }
  std::vector<std::pair<double, std::string>> order;
  for (const auto& [name, us] : self_us) order.emplace_back(us, name);
  std::sort(order.rbegin(), order.rend());
  std::printf("  operators by self time under the profiler (%.1f ms a step there):\n", total_us / 1000 / steps);
  for (size_t i = 0; i < std::min<size_t>(12, order.size()); ++i)
    std::printf("    %-42s %9.1f ms  %5.1f %%\n", order[i].second.c_str(), order[i].first / 1000 / steps,
                100 * order[i].first / total_us);
}
}  // namespace

int main(int argc, char** argv) {
  int threads = 0, steps = 3;
  std::string points = "2048,8192", batches = "1,4,8", dataset;
  bool ops = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (a == "--points" && i + 1 < argc)
      points = argv[++i];
    else if (a == "--batch" && i + 1 < argc)
      batches = argv[++i];
    else if (a == "--steps" && i + 1 < argc)
      steps = std::atoi(argv[++i]);
    else if (a == "--dataset" && i + 1 < argc)
      dataset = argv[++i];
    else if (a == "--ops")
      ops = true;
    else {
      std::fprintf(stderr,
                   "usage: %s [--threads T] [--points 2048,8192] [--batch 1,4,8] [--steps S] [--dataset ROOT] "
                   "[--ops]\n",
                   argv[0]);
      return 2;
    }
  }
  if (threads > 0) torch::set_num_threads(threads);
  pcl_pwclo::tuneAllocatorForInference();  // as pwclo_train
  std::printf(
      "PWCLO-Net training step: paper mode scaled to N, train mode, Adam, %d torch threads, %d measured steps "
      "after one warm-up (ms per step, medians would need more steps: run twice and compare)\n",
      torch::get_num_threads(), steps);
  std::printf("BLAS: OpenBLAS core %s\n",
              pcl_pwclo::openblasCoreName().empty() ? "- (not OpenBLAS)" : pcl_pwclo::openblasCoreName().c_str());
  for (const int64_t n : parseList(points)) {
    for (const int64_t b : parseList(batches)) {
      const StepTimes t = measure(n, b, steps);
      const double per = 1.0 / steps;
      std::printf("\nN = %lld, batch %lld: %.1f ms per step, %.2f samples/s\n", (long long)n, (long long)b,
                  t.step_ms * per, double(b) * 1000.0 / (t.step_ms * per));
      std::printf("  %-44s %9.1f ms\n", "forward", t.forward_ms * per);
      for (const auto& name : t.order) std::printf("    %-42s %9.1f ms\n", name.c_str(), t.forward.at(name) * per);
      std::printf("  %-44s %9.1f ms\n", "loss (Eqs. 14-15)", t.loss_ms * per);
      std::printf("  %-44s %9.1f ms\n", "backward (all modules)", t.backward_ms * per);
      std::printf("  %-44s %9.1f ms\n", "Adam step", t.optimiser_ms * per);
      if (!dataset.empty())
        std::printf("  %-44s %9.1f ms (2 workers, sequence 00)\n", "data loader alone, per batch",
                    loaderMsPerBatch(dataset, n, b, 5));
      if (ops) printOperatorShares(n, b, steps);
    }
  }
  return 0;
}
