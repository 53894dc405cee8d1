// pwclo_model: create a randomly initialised PWCLO-Net weight file, or describe one (per-module
// parameter counts and the config). Torch-free: goes through the PoseEstimator API.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "pcl_pwclo/nn/pose_estimator.h"
#include "pcl_pwclo/util/error.h"
#include "tools/tool_main.h"

namespace {
void describe(const pcl_pwclo::PoseEstimator& est, const std::string& title) {
  std::printf("%s\n", title.c_str());
  std::printf("mode %s, N = %d points, device %s\n\n", pcl_pwclo::nn::modeName(est.config().mode).c_str(),
              est.numPoints(), est.device().c_str());
  std::printf("%-32s %12s\n", "module", "parameters");
  for (const auto& [name, n] : est.parameterCounts())
    std::printf("%-32s %12lld\n", name.c_str(), static_cast<long long>(n));
  std::printf("%-32s %12lld\n\nconfig:\n%s", "total", static_cast<long long>(est.numParameters()),
              est.config().serialize().c_str());
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "pwclo_model - create or inspect PWCLO-Net weight files.\n\n"
      "Without --info, builds a randomly initialised network (Xavier-uniform weights, zero biases)\n"
      "of the given mode and prints its per-module parameter counts and config; with --out, writes\n"
      "it as a weight file. With --info FILE, describes an existing weight file. With --from FILE\n"
      "--points N --out OUT, writes FILE's weights as a model of N points (every level's points\n"
      "scaled by N / 8192; the weights' shapes do not depend on N): to run a model at another N, or\n"
      "to start a fine-tune there (pwclo_train --init).\n\n"
      "Examples:\n"
      "  pwclo_model --mode release              # 768,718 parameters\n"
      "  pwclo_model --mode paper --out random.pwclo --seed 1\n"
      "  pwclo_model --info models/pwclo_paper.pwclo\n"
      "  pwclo_model --from models/pwclo_default.pwclo --points 4096 --out default_4096.pwclo\n"};
  std::string mode = "paper", info, out, from;
  std::uint64_t seed = 0;
  int threads = 0, num_points = 8192;
  app.add_option("--mode", mode, "paper (default), paper-no-centre or release")
      ->check(CLI::IsMember({"paper", "paper-no-centre", "release"}));
  app.add_option("--info", info, "describe this weight file instead")->check(CLI::ExistingFile);
  app.add_option("--out", out, "write the randomly initialised (or, with --from, re-scaled) model here");
  app.add_option("--from", from, "a weight file to write at N = --points (needs --out)")->check(CLI::ExistingFile);
  app.add_option("--seed", seed, "random seed of the initial weights (default 0)");
  auto* points_opt =
      app.add_option("--points", num_points, "N, points per scan; levels scale by N / 8192 (default 8192)")
          ->check(CLI::Range(64, 1 << 20));
  app.add_option("--threads", threads, "torch threads (default: libtorch's)");
  CLI11_PARSE(app, argc, argv);
  return pcl_pwclo::tools::runTool("pwclo_model", [&]() -> int {
    pcl_pwclo::EstimatorOptions opts;
    opts.threads = threads;
    opts.seed = seed;
    if (!from.empty()) {
      if (out.empty() || !info.empty() || points_opt->count() == 0)
        throw pcl_pwclo::Error("--from needs --points N and --out OUT (and no --info)");
      const pcl_pwclo::PoseEstimator src(from, opts);
      const auto est = src.withNumPoints(num_points, opts);
      describe(est, from + " at N = " + std::to_string(num_points) +
                        " (trained at N = " + std::to_string(src.numPoints()) + ")");
      est.save(out);
      std::printf("\nwrote %s\n", out.c_str());
      return 0;
    }
    if (!info.empty()) {
      if (!out.empty()) throw pcl_pwclo::Error("--info and --out exclude each other");
      describe(pcl_pwclo::PoseEstimator(info, opts), info);
      return 0;
    }
    const auto m = pcl_pwclo::nn::parseMode(mode);
    const auto config = num_points == 8192 ? [&] { pcl_pwclo::nn::ModelConfig c; c.mode = m; return c; }()
                                           : pcl_pwclo::nn::ModelConfig::reduced(num_points, m);
    const auto est = pcl_pwclo::PoseEstimator::randomInit(config, opts);
    describe(est, "randomly initialised PWCLO-Net (seed " + std::to_string(seed) + ")");
    if (!out.empty()) {
      est.save(out);
      std::printf("\nwrote %s\n", out.c_str());
    }
    return 0;
  });
}
