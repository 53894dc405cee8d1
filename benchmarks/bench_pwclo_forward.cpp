// Speed of PWCLO-Net on this machine (issue 5, "Speed"): the paper model at N = 8192, batch 1,
// eval mode: forward time split by stage, FLOPs per forward and their rate against a plain matrix
// product of the same total work; FPS and kNN alone. Prints figures; not a timed test.
//
//   bench_pwclo_forward [--threads T] [--repeats R] [--mode paper|release] [--plain] [--malloc-default]
//                       [--device cpu|cuda]
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "nn/ops.h"
#include "nn/pwclo_net.h"
#include "pcl_pwclo/nn/pose_estimator.h"
#include "pcl_pwclo/util/clock.h"
#include "util/blas_kernels.h"

using namespace pcl_pwclo::nn;
using pcl_pwclo::nowMs;

namespace {
torch::Tensor scan(int n, int seed) {
  torch::manual_seed(seed);
  // A LiDAR-like cloud: ranges 2-30 m around the sensor, heights -1.5..3 m.
  auto a = torch::rand({1, n}) * 6.2831853, r = 2.0 + torch::rand({1, n}) * 28.0, z = torch::rand({1, n}) * 4.5 - 1.5;
  return torch::stack({r * torch::cos(a), r * torch::sin(a), z}, -1).to(torch::kFloat);
}
}  // namespace

int main(int argc, char** argv) {
  int threads = 0, repeats = 5;
  std::string mode = "paper", device = "cpu";
  bool plain = false, malloc_default = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (a == "--repeats" && i + 1 < argc)
      repeats = std::atoi(argv[++i]);
    else if (a == "--mode" && i + 1 < argc)
      mode = argv[++i];
    else if (a == "--device" && i + 1 < argc)
      device = argv[++i];
    else if (a == "--plain")
      plain = true;
    else if (a == "--malloc-default")
      malloc_default = true;
    else {
      std::fprintf(stderr,
                   "usage: %s [--threads T] [--repeats R] [--mode paper|release] [--plain] [--malloc-default] "
                   "[--device cpu|cuda]\n",
                   argv[0]);
      return 2;
    }
  }
  if (threads > 0) torch::set_num_threads(threads);
  if (!malloc_default) pcl_pwclo::tuneAllocatorForInference();
  const torch::Device dev(device);
  std::printf("PWCLO-Net forward benchmark: mode %s, N = 8192, batch 1, %d torch threads, device %s, %s\n",
              mode.c_str(), torch::get_num_threads(), device.c_str(),
              plain ? "plain layers" : "split first layers + folded BN");
  std::printf("allocator: %s\n", malloc_default ? "glibc defaults" : "tuneAllocatorForInference()");
  std::printf("BLAS: OpenBLAS core %s\n",
              pcl_pwclo::openblasCoreName().empty() ? "- (not OpenBLAS)" : pcl_pwclo::openblasCoreName().c_str());
  torch::NoGradGuard ng;

  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  // Point ops alone; FPS by the bucketed kernel and the dense one it replaced, alternated.
  const auto pc = scan(8192, 1).to(dev);
  std::vector<double> fps_ms, dense_ms, knn_ms;
  torch::Tensor idx;
  bool same = true;
  double t0 = 0;
  for (int r = 0; r < repeats; ++r) {
    t0 = nowMs();
    idx = farthestPointSample(pc, 2048);
    fps_ms.push_back(nowMs() - t0);
    t0 = nowMs();
    same = same && torch::equal(farthestPointSampleDense(pc, 2048), idx);
    dense_ms.push_back(nowMs() - t0);
    const auto centres = gatherPoints(pc, idx);
    t0 = nowMs();
    knn(centres, pc, 32);
    knn_ms.push_back(nowMs() - t0);
  }
  std::printf(
      "FPS 8192 -> 2048: %.2f ms (the dense kernel: %.2f ms, %.1fx; %s picks)   kNN 2048 x 8192, K = 32: "
      "%.2f ms (medians of %d)\n",
      median(fps_ms), median(dense_ms), median(dense_ms) / median(fps_ms), same ? "the same" : "DIFFERENT",
      median(knn_ms), repeats);

  ModelConfig c;
  c.mode = parseMode(mode);
  PwcloNet net(c);
  net->to(dev);
  net->eval();
  setFastPaths(*net, !plain, !plain);
  const auto pc1 = scan(8192, 2).to(dev), pc2 = scan(8192, 3).to(dev);
  net->forward(pc1, pc2);  // warm-up
  StageTimes times;
  std::vector<double> pair_ms, odo_ms;
  for (int r = 0; r < repeats; ++r) {
    net->setProfile(&times);
    t0 = nowMs();
    net->forward(pc1, pc2).t().cpu();
    pair_ms.push_back(nowMs() - t0);
    net->setProfile(nullptr);
    // Odometry encodes each scan once: a pair costs one pyramid and the rest of the forward.
    const auto p2 = net->encode(pc2);
    t0 = nowMs();
    const auto p1 = net->encode(pc1);
    net->forward(p1, p2).t().cpu();
    odo_ms.push_back(nowMs() - t0);
  }
  resetFlopCount();
  net->forward(pc1, pc2);  // the linear-layer FLOPs of one pair
  const double flops = static_cast<double>(flopCount());
  const double fwd_ms = median(pair_ms);
  std::printf(
      "\nforward per pair, median of %d: %.1f ms (both pyramids + cost volumes + refinement); %.1f ms in\n"
      "odometry (each scan encoded once: one pyramid a pair, the other reused)\n",
      repeats, fwd_ms, median(odo_ms));
  for (const auto& [name, ms] : times.ms) std::printf("  %-42s %8.2f ms\n", name.c_str(), ms / repeats);
  std::printf("linear-layer FLOPs per forward: %.2f GFLOP -> %.1f GFLOP/s\n", flops * 1e-9, flops / fwd_ms * 1e-6);

  // A plain matrix product of the same total work, same machine, same run.
  const int64_t m = 16384, k = 128, n = 128;
  const auto A = torch::randn({m, k}, dev), Bm = torch::randn({k, n}, dev);
  torch::matmul(A, Bm);
  const int64_t reps = std::max<int64_t>(1, static_cast<int64_t>(flops / (2.0 * m * k * n)));
  t0 = nowMs();
  for (int64_t r = 0; r < reps; ++r) torch::matmul(A, Bm).cpu();
  const double mm_ms = nowMs() - t0;
  const double mm_rate = 2.0 * m * k * n * reps / mm_ms * 1e-6;
  std::printf("plain matmul [%lld x %lld] x [%lld x %lld], %lld times (same work): %.1f ms -> %.1f GFLOP/s\n",
              (long long)m, (long long)k, (long long)k, (long long)n, (long long)reps, mm_ms, mm_rate);
  std::printf("forward FLOP rate / matmul rate: %.2f\n", (flops / fwd_ms * 1e-6) / mm_rate);
  return 0;
}
