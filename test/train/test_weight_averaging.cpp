// Stochastic Weight Averaging: every parameter and BatchNorm statistic of the result is the mean
// of the models' (checked against the element-wise mean of the files, computed here); models of
// another config, or none, are clear errors.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>

#include "nn/pwclo_net.h"
#include "nn/weights_io.h"
#include "pcl_pwclo/train/trainer.h"
#include "pcl_pwclo/util/file_io.h"
#include "test_util.h"
#include "train/weight_averaging.h"

using namespace pcl_pwclo;
using pcl_pwclo::nn::ModelConfig;
using pcl_pwclo::nn::PwcloNet;

namespace {
// A model with its own weights and non-trivial BatchNorm statistics.
std::string writeModel(const pcl_pwclo::test_util::TempDir& dir, const std::string& name, std::uint64_t seed,
                       int n = 256) {
  torch::manual_seed(seed);
  PwcloNet net(ModelConfig::reduced(n));
  net->train();
  {
    torch::NoGradGuard ng;
    for (auto& p : net->parameters()) p.add_(torch::randn_like(p) * 0.1);  // biases start at 0 in every model
    net->forward(torch::randn({2, n, 3}) * 10, torch::randn({2, n, 3}) * 10);
  }
  const std::string path = dir.file(name);
  nn::saveWeights(net, path);
  return path;
}
}  // namespace

TEST(WeightAveraging, EveryParameterAndStatisticIsTheMeanOfTheModels) {
  pcl_pwclo::test_util::TempDir dir;
  const std::vector<std::string> paths{writeModel(dir, "a.pwclo", 1), writeModel(dir, "b.pwclo", 2),
                                       writeModel(dir, "c.pwclo", 3)};
  const PwcloNet mean = averageWeights(paths);
  std::vector<PwcloNet> models;
  for (const auto& p : paths) models.push_back(nn::loadWeights(p));
  std::size_t checked = 0;
  for (const auto& p : mean->named_parameters(true)) {
    const auto expected = (models[0]->named_parameters(true)[p.key()] + models[1]->named_parameters(true)[p.key()] +
                           models[2]->named_parameters(true)[p.key()]) /
                          3;
    EXPECT_TRUE(torch::allclose(p.value(), expected, 1e-6, 1e-7)) << p.key();
    EXPECT_FALSE(torch::equal(p.value(), models[0]->named_parameters(true)[p.key()])) << p.key() << " unchanged";
    ++checked;
  }
  EXPECT_GT(checked, 50u);
  for (const auto& b : mean->named_buffers(true)) {
    if (!b.value().is_floating_point()) continue;
    const auto expected = (models[0]->named_buffers(true)[b.key()] + models[1]->named_buffers(true)[b.key()] +
                           models[2]->named_buffers(true)[b.key()]) /
                          3;
    EXPECT_TRUE(torch::allclose(b.value(), expected, 1e-6, 1e-7)) << b.key();
  }
  // One model averages to itself.
  const PwcloNet one = averageWeights({paths[1]});
  for (const auto& p : one->named_parameters(true))
    EXPECT_TRUE(torch::equal(p.value(), models[1]->named_parameters(true)[p.key()])) << p.key();
}

TEST(WeightAveraging, AveragedModelFileRoundTripsAndBadInputFailsClearly) {
  pcl_pwclo::test_util::TempDir dir;
  const std::string a = writeModel(dir, "a.pwclo", 1), b = writeModel(dir, "b.pwclo", 2);
  TrainOptions o;
  o.progress = false;
  averageModels({a, b}, dir.file("mean.pwclo"), o, /*bn_batches=*/0);
  const PwcloNet written = nn::loadWeights(dir.file("mean.pwclo"));
  const PwcloNet direct = averageWeights({a, b});
  for (const auto& p : written->named_parameters(true))
    EXPECT_TRUE(torch::equal(p.value(), direct->named_parameters(true)[p.key()])) << p.key();
  EXPECT_FALSE(written->config.level_ground_cut);
  // The level ground cut (pwclo_swa --level-ground-cut) is stamped into the average:
  // PWCLORegistration then runs it that way.
  o.preprocess.level_ground_cut = true;
  averageModels({a, b}, dir.file("level.pwclo"), o, /*bn_batches=*/0);
  const PwcloNet stamped = nn::loadWeights(dir.file("level.pwclo"));
  EXPECT_TRUE(stamped->config.level_ground_cut);
  EXPECT_EQ(stamped->config.networkKey(), written->config.networkKey());

  EXPECT_PWCLO_ERROR(averageWeights({}), "at least one model");
  const std::string other = writeModel(dir, "other.pwclo", 3, 512);
  EXPECT_PWCLO_ERROR(averageWeights({a, other}), "other.pwclo: its network config differs");
  EXPECT_PWCLO_ERROR(averageWeights({a, dir.file("missing.pwclo")}), "missing.pwclo");
}

// The tool: averages what it is given, and says what it needs.
TEST(WeightAveraging, PwcloSwaWritesTheMeanAndNamesWhatIsMissing) {
  pcl_pwclo::test_util::TempDir dir;
  const std::string a = writeModel(dir, "a.pwclo", 1), b = writeModel(dir, "b.pwclo", 2);
  const std::string tool = std::string(PWCLO_TOOLS_DIR) + "/pwclo_swa";
  auto run = [&](const std::string& args) {
    const std::string log = dir.file("log.txt");
    const int status = std::system(("'" + tool + "' " + args + " > '" + log + "' 2>&1").c_str());
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, readFileBytes(log));
  };
  const auto ok = run("--model '" + a + "' '" + b + "' --bn-batches 0 --out '" + dir.file("mean.pwclo") + "'");
  ASSERT_EQ(ok.first, 0) << ok.second;
  EXPECT_NE(ok.second.find("averaged 2 model(s)"), std::string::npos) << ok.second;
  const PwcloNet written = nn::loadWeights(dir.file("mean.pwclo"));
  const PwcloNet direct = averageWeights({a, b});
  for (const auto& p : written->named_parameters(true))
    EXPECT_TRUE(torch::equal(p.value(), direct->named_parameters(true)[p.key()])) << p.key();
  const auto level = run("--model '" + a + "' --bn-batches 0 --level-ground-cut --out '" + dir.file("l.pwclo") + "'");
  ASSERT_EQ(level.first, 0) << level.second;
  EXPECT_TRUE(nn::loadWeights(dir.file("l.pwclo"))->config.level_ground_cut);

  const auto no_data = run("--model '" + a + "' --out '" + dir.file("x.pwclo") + "'");
  EXPECT_EQ(no_data.first, 1);
  EXPECT_NE(no_data.second.find("pwclo_swa: error: --dataset is needed"), std::string::npos) << no_data.second;
  const auto missing_split =
      run("--model '" + a + "' --dataset '" + dir.file("nowhere") + "' --out '" + dir.file("x.pwclo") + "'");
  EXPECT_EQ(missing_split.first, 1);
  EXPECT_NE(missing_split.second.find("nowhere"), std::string::npos) << missing_split.second;
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.pwclo")));
}
