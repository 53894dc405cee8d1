// Weight files (round trip, every bad-file case) and the non-torch PoseEstimator API.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <sys/wait.h>

#include "nn/weights_io.h"
#include "pcl_pwclo/nn/pose_estimator.h"
#include "test_util.h"

using namespace pcl_pwclo::nn;

namespace {
std::string readAll(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}
pcl_pwclo::Points randomPoints(int n, int seed) {
  torch::manual_seed(seed);
  auto t = (torch::randn({n, 3}) * torch::tensor({10.f, 10.f, 1.f})).contiguous();
  pcl_pwclo::Points p(n, 3);
  std::memcpy(p.data(), t.data_ptr<float>(), sizeof(float) * 3 * n);
  return p;
}
}  // namespace

TEST(Weights, RoundTripGivesIdenticalOutputs) {
  pcl_pwclo::test_util::TempDir dir;
  auto c = ModelConfig::reduced(256, Mode::Release);
  PwcloNet net(c);
  net->train();
  net->forward(torch::randn({2, 256, 3}), torch::randn({2, 256, 3}));  // non-trivial BN statistics
  net->eval();
  saveWeights(net, dir.file("m.pwclo"));
  auto loaded = loadWeights(dir.file("m.pwclo"));
  loaded->eval();
  EXPECT_EQ(loaded->config.serialize(), c.serialize());
  torch::NoGradGuard ng;
  const auto a = torch::randn({1, 256, 3}), b = torch::randn({1, 256, 3});
  const auto o1 = net->forward(a, b), o2 = loaded->forward(a, b);
  EXPECT_TRUE(torch::equal(o1.q(), o2.q()));
  EXPECT_TRUE(torch::equal(o1.t(), o2.t()));
}

// Format version 1 is the only one there has been, so a file of an older version (0) or a newer
// one is refused, not read by guesswork, with an error naming the file, its version and the one
// this build reads: directly and through PoseEstimator (what setModelPath and the tools use).
TEST(Weights, AnOlderOrNewerFormatVersionIsRefusedNamingTheFileAndTheVersions) {
  pcl_pwclo::test_util::TempDir dir;
  PwcloNet net(ModelConfig::reduced(256));
  saveWeights(net, dir.file("current.pwclo"));
  const auto bytes = readAll(dir.file("current.pwclo"));
  ASSERT_EQ(bytes.substr(0, 8), "PWCLONET");
  ASSERT_EQ(bytes.substr(8, 4), std::string("\x01\0\0\0", 4));  // little-endian uint32 after the magic
  EXPECT_NO_THROW(loadWeights(dir.file("current.pwclo")));
  for (const std::uint32_t version : {0u, 7u}) {
    auto other = bytes;
    for (int k = 0; k < 4; ++k) other[std::size_t(8 + k)] = char((version >> (8 * k)) & 0xff);
    const std::string path = dir.file("old_v" + std::to_string(version) + ".pwclo");
    pcl_pwclo::test_util::writeText(path, other);
    const std::string expected =
        path + ": weight file format version " + std::to_string(version) + ", this build reads version 1";
    EXPECT_PWCLO_ERROR(loadWeights(path), expected);
    EXPECT_PWCLO_ERROR(pcl_pwclo::PoseEstimator{path}, expected);
  }
}

TEST(Weights, BadFilesFailClearly) {
  pcl_pwclo::test_util::TempDir dir;
  PwcloNet net(ModelConfig::reduced(256));
  const auto good = dir.file("good.pwclo");
  saveWeights(net, good);
  const auto bytes = readAll(good);

  EXPECT_PWCLO_ERROR(loadWeights(dir.file("missing.pwclo")), "missing.pwclo");
  pcl_pwclo::test_util::writeText(dir.file("text.pwclo"), "hello, this is not a model\n");
  EXPECT_PWCLO_ERROR(loadWeights(dir.file("text.pwclo")), "not a PWCLO-Net weight file");
  pcl_pwclo::test_util::writeText(dir.file("short.pwclo"), bytes.substr(0, bytes.size() / 2));
  EXPECT_PWCLO_ERROR(loadWeights(dir.file("short.pwclo")), "truncated");
  pcl_pwclo::test_util::writeText(dir.file("tiny.pwclo"), bytes.substr(0, 4));
  EXPECT_PWCLO_ERROR(loadWeights(dir.file("tiny.pwclo")), "truncated");
  auto v2 = bytes;
  v2[8] = 2;
  pcl_pwclo::test_util::writeText(dir.file("v2.pwclo"), v2);
  EXPECT_PWCLO_ERROR(loadWeights(dir.file("v2.pwclo")), "format version 2");
  // Another mode into an existing network.
  PwcloNet release(ModelConfig::reduced(256, Mode::Release));
  EXPECT_PWCLO_ERROR(loadWeightsInto(release, good), "mode=paper");
  PwcloNet bigger(ModelConfig::reduced(512));
  EXPECT_PWCLO_ERROR(loadWeightsInto(bigger, good), "another model configuration");
  // A shape that disagrees with the config (a corrupted file).
  auto patched = bytes;
  const auto pos = patched.find("upconv_mlp1=128,64");
  patched.replace(pos, 18, "upconv_mlp1=128,32");
  pcl_pwclo::test_util::writeText(dir.file("shape.pwclo"), patched);
  EXPECT_PWCLO_ERROR(loadWeights(dir.file("shape.pwclo")), "shape");
  // Trailing garbage / no end marker.
  pcl_pwclo::test_util::writeText(dir.file("noend.pwclo"), bytes.substr(0, bytes.size() - 8) + "XXXXXXXX");
  EXPECT_PWCLO_ERROR(loadWeights(dir.file("noend.pwclo")), "end marker");
}

// A model re-scaled to another N keeps every tensor and changes only the point counts; scaled
// back, it gives the original outputs.
TEST(Weights, WithNumPointsKeepsTheWeightsAndScalesThePointCounts) {
  PwcloNet net(ModelConfig::reduced(512));
  net->train();
  net->forward(torch::randn({2, 512, 3}) * 5, torch::randn({2, 512, 3}) * 5);  // non-trivial BN statistics
  net->eval();
  auto big = withNumPoints(net, 1024);
  EXPECT_EQ(big->config.serialize(), ModelConfig::reduced(1024).serialize());
  EXPECT_FALSE(big->is_training());
  auto src = net->named_buffers(true);
  for (const auto& b : big->named_buffers(true)) EXPECT_TRUE(torch::equal(b.value(), src[b.key()])) << b.key();
  auto back = withNumPoints(big, 512);
  torch::NoGradGuard ng;
  const auto a = torch::randn({1, 512, 3}) * 5, b = torch::randn({1, 512, 3}) * 5;
  EXPECT_TRUE(torch::equal(net->forward(a, b).t(), back->forward(a, b).t()));
  // The paper's own counts at 8192.
  EXPECT_EQ(withNumPoints(net, 8192)->config.serialize(), ModelConfig{}.serialize());
  EXPECT_PWCLO_ERROR(withNumPoints(net, 10), "a model's N must be within 64..131072 points, got 10");
  auto hand = ModelConfig::reduced(512);
  hand.levels[0].k = 7;
  EXPECT_PWCLO_ERROR(hand.withNumPoints(1024), "not the standard scaling of its N = 512");
  // Through the torch-free API.
  const auto est = pcl_pwclo::PoseEstimator::randomInit(ModelConfig::reduced(256)).withNumPoints(512);
  EXPECT_EQ(est.numPoints(), 512);
  EXPECT_TRUE(est.estimate(randomPoints(512, 1), randomPoints(512, 2)).transform.allFinite());
}

// The tool: pwclo_model --from writes the weights at another N, and says what it needs.
TEST(Weights, PwcloModelFromWritesTheModelAtAnotherN) {
  pcl_pwclo::test_util::TempDir dir;
  PwcloNet net(ModelConfig::reduced(512));
  saveWeights(net, dir.file("m512.pwclo"));
  const std::string tool = std::string(PWCLO_TOOLS_DIR) + "/pwclo_model";
  auto run = [&](const std::string& args) {
    const std::string log = dir.file("log.txt");
    const int status = std::system(("'" + tool + "' " + args + " > '" + log + "' 2>&1").c_str());
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, readAll(log));
  };
  const auto ok = run("--from '" + dir.file("m512.pwclo") + "' --points 2048 --out '" + dir.file("m2048.pwclo") + "'");
  ASSERT_EQ(ok.first, 0) << ok.second;
  EXPECT_NE(ok.second.find("at N = 2048 (trained at N = 512)"), std::string::npos) << ok.second;
  const auto big = loadWeights(dir.file("m2048.pwclo"));
  EXPECT_EQ(big->config.serialize(), ModelConfig::reduced(2048).serialize());
  auto src = net->named_parameters(true);
  for (const auto& p : big->named_parameters(true)) EXPECT_TRUE(torch::equal(p.value(), src[p.key()])) << p.key();
  const auto no_points = run("--from '" + dir.file("m512.pwclo") + "' --out '" + dir.file("x.pwclo") + "'");
  EXPECT_EQ(no_points.first, 1);
  EXPECT_NE(no_points.second.find("--from needs --points N and --out OUT"), std::string::npos) << no_points.second;
  const auto missing =
      run("--from '" + dir.file("nowhere.pwclo") + "' --points 1024 --out '" + dir.file("x.pwclo") + "'");
  EXPECT_NE(missing.first, 0);
  EXPECT_NE(missing.second.find("nowhere.pwclo"), std::string::npos) << missing.second;
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.pwclo")));
}

TEST(PoseEstimator, EncodeOnceReuseAsSourceAndTarget) {
  pcl_pwclo::test_util::TempDir dir;
  auto est = pcl_pwclo::PoseEstimator::randomInit(ModelConfig::reduced(256), {"cpu", 0, 7});
  EXPECT_EQ(est.numPoints(), 256);
  const auto a = randomPoints(256, 1), b = randomPoints(256, 2), c = randomPoints(256, 3);
  const auto ea = est.encode(a), eb = est.encode(b), ec = est.encode(c);
  const auto e_ab = est.estimate(eb, ea);  // b is source, a target
  const auto e_bc = est.estimate(ec, eb);  // b reused as target
  const auto direct = est.estimate(c, b);
  EXPECT_TRUE(e_bc.transform.isApprox(direct.transform, 0.0));
  EXPECT_NEAR((e_ab.transform.topLeftCorner<3, 3>().determinant()), 1.0, 1e-9);
  EXPECT_EQ(e_ab.mask_points.rows(), ModelConfig::reduced(256).levels[0].npoint);
  EXPECT_NEAR(e_ab.mask_weights.sum(), 1.0, 1e-4);
  for (int l = 0; l < 4; ++l) EXPECT_TRUE(e_ab.has_level[l]);
  // Save, reload: identical estimates.
  est.save(dir.file("m.pwclo"));
  pcl_pwclo::PoseEstimator loaded(dir.file("m.pwclo"));
  EXPECT_TRUE(loaded.estimate(c, b).transform.isApprox(direct.transform, 0.0));
  EXPECT_EQ(loaded.numParameters(), est.numParameters());
  // Misuse.
  EXPECT_PWCLO_ERROR(est.encode(randomPoints(100, 4)), "exactly 256");
  EXPECT_PWCLO_ERROR(loaded.estimate(ea, eb), "another PoseEstimator");
  EXPECT_PWCLO_ERROR(pcl_pwclo::PoseEstimator(dir.file("none.pwclo")), "none.pwclo");
}

TEST(PoseEstimator, CudaRequestWithoutCudaFails) {
  if (torch::cuda::is_available()) GTEST_SKIP() << "CUDA is available here";
  EXPECT_PWCLO_ERROR(pcl_pwclo::PoseEstimator::randomInit(ModelConfig::reduced(256), {"cuda", 0, 0}), "no CUDA");
}

TEST(PoseEstimator, CudaMatchesCpu) {
  if (!torch::cuda::is_available()) GTEST_SKIP() << "no CUDA device";
  pcl_pwclo::test_util::TempDir dir;
  auto cpu = pcl_pwclo::PoseEstimator::randomInit(ModelConfig::reduced(512), {"cpu", 0, 3});
  cpu.save(dir.file("m.pwclo"));
  pcl_pwclo::PoseEstimator gpu(dir.file("m.pwclo"), {"cuda", 0, 0});
  const auto a = randomPoints(512, 5), b = randomPoints(512, 6);
  EXPECT_TRUE(cpu.estimate(a, b).transform.isApprox(gpu.estimate(a, b).transform, 1e-4));
}
