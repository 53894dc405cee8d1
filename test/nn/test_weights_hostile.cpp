// Hostile weight files (issue 9): a model truncated at every section boundary of the format
// (weights_format.h), a config that asks for absurd layers, files far larger than a model, an
// endless device, and a failed load that must leave the network as it was. Each gets a
// pcl_pwclo::Error naming the path, with bounded memory. (Other version, non-model text and a shape
// mismatch: test_weights.cpp.)
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "nn/weights_io.h"
#include "test_util.h"

using namespace pcl_pwclo::nn;

namespace {
std::string readAll(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

/// The reduced model with every width / 8: the same ~100 tensors (hence the same sections) in
/// 1/64 of the bytes, so that the ~1,400 truncated copies stay cheap (3.4 MB each otherwise:
/// 8 minutes under ASan on the 2-core machine). A uniform scale keeps every width relation.
ModelConfig narrowConfig() {
  ModelConfig c = ModelConfig::reduced(256);
  const auto shrink = [](std::vector<int>& widths) {
    for (int& w : widths) w = std::max(1, w / 8);
  };
  for (auto& level : c.levels) shrink(level.mlp);
  for (auto* v : {&c.embedding_mlp, &c.cost_mlp1, &c.cost_mlp2, &c.predict_mlp, &c.upconv_mlp1, &c.upconv_mlp2})
    shrink(*v);
  c.pose_hidden = c.pose_hidden / 8;
  return c;
}

/// A section of the file: its first byte and the name the loader gives it in its error.
struct Section {
  std::size_t begin;
  std::string name;
};

/// Walks the layout of weights_format.h independently of the loader and lists every section.
std::vector<Section> sectionsOf(const std::string& b) {
  std::vector<Section> s;
  std::size_t pos = 0;
  auto u64 = [&](std::size_t at) {
    std::uint64_t v;
    std::memcpy(&v, b.data() + at, 8);
    return v;
  };
  s.push_back({pos, "the magic number"});
  pos += 8;
  s.push_back({pos, "the format version"});
  pos += 4;
  s.push_back({pos, "the config"});  // length
  const auto config_len = u64(pos);
  pos += 8;
  s.push_back({pos, "the config"});  // text
  pos += config_len;
  s.push_back({pos, "the tensor count"});
  const auto count = u64(pos);
  pos += 8;
  for (std::uint64_t i = 0; i < count; ++i) {
    s.push_back({pos, "a tensor name"});
    const auto name_len = u64(pos);
    pos += 8;
    s.push_back({pos, "a tensor name"});
    const std::string name = b.substr(pos, name_len);
    pos += name_len;
    s.push_back({pos, "a tensor type"});
    const bool is_long = b[pos] == 1;
    pos += 1;
    s.push_back({pos, "a tensor rank"});
    std::uint32_t rank;
    std::memcpy(&rank, b.data() + pos, 4);
    pos += 4;
    std::uint64_t numel = 1;
    for (std::uint32_t d = 0; d < rank; ++d) {
      s.push_back({pos, "a tensor shape"});
      numel *= u64(pos);
      pos += 8;
    }
    s.push_back({pos, "tensor '" + name + "'"});
    pos += numel * (is_long ? 8 : 4);
  }
  s.push_back({pos, "the end marker"});
  EXPECT_EQ(pos + 8, b.size()) << "the walk of the format must end at the end of the file";
  return s;
}
}  // namespace

// Every section boundary (and one byte past those of the header and the first tensor): a
// truncated-file error naming the section where the file ends (with the byte offset), never a
// crash.
TEST(WeightsHostile, TruncatedAtEverySectionBoundary) {
  pcl_pwclo::test_util::TempDir dir;
  PwcloNet net(narrowConfig());
  const auto good = dir.file("good.pwclo");
  saveWeights(net, good);
  const std::string bytes = readAll(good);
  const auto sections = sectionsOf(bytes);
  ASSERT_GT(sections.size(), 300u);  // 5 header sections + 6-7 per tensor, about 100 tensors
  EXPECT_LT(bytes.size(), 200000u);
  PwcloNet target(narrowConfig());
  const auto path = dir.file("cut.pwclo");
  std::vector<std::size_t> cuts;
  for (std::size_t i = 0; i < sections.size(); ++i) {
    cuts.push_back(sections[i].begin);
    if (i < 12) cuts.push_back(sections[i].begin + 1);  // one byte into the header's and the first tensor's sections
  }
  std::size_t checked = 0;
  for (std::size_t cut : cuts) {
    if (cut >= bytes.size()) continue;
    // The section holding byte `cut` (the one the reader was in when the file ended).
    std::size_t k = 0;
    while (k + 1 < sections.size() && sections[k + 1].begin <= cut) ++k;
    pcl_pwclo::test_util::writeText(path, bytes.substr(0, cut));
    SCOPED_TRACE("cut at byte " + std::to_string(cut) + " (" + sections[k].name + ")");
    EXPECT_PWCLO_ERROR(loadWeightsInto(target, path), "truncated weight file (ends inside " + sections[k].name);
    ++checked;
  }
  EXPECT_EQ(checked, cuts.size());  // every cut lies inside the file
  // The full file minus its last byte, through the path a user takes (loadWeights builds the net).
  pcl_pwclo::test_util::writeText(path, bytes.substr(0, bytes.size() - 1));
  EXPECT_PWCLO_ERROR(loadWeights(path), "truncated weight file (ends inside the end marker");
}

// A failed load into an existing network leaves every parameter as it was.
TEST(WeightsHostile, FailedLoadLeavesTheNetworkUnchanged) {
  pcl_pwclo::test_util::TempDir dir;
  torch::manual_seed(1);
  PwcloNet other(ModelConfig::reduced(256));
  saveWeights(other, dir.file("other.pwclo"));
  const std::string bytes = readAll(dir.file("other.pwclo"));
  pcl_pwclo::test_util::writeText(dir.file("cut.pwclo"),
                                  bytes.substr(0, bytes.size() - 100));  // inside the last tensor
  torch::manual_seed(2);
  PwcloNet net(ModelConfig::reduced(256));
  std::vector<torch::Tensor> before;
  for (const auto& p : net->parameters()) before.push_back(p.detach().clone());
  EXPECT_PWCLO_ERROR(loadWeightsInto(net, dir.file("cut.pwclo")), "truncated");
  const auto after = net->parameters();
  ASSERT_EQ(after.size(), before.size());
  for (std::size_t i = 0; i < after.size(); ++i) EXPECT_TRUE(torch::equal(after[i], before[i])) << "parameter " << i;
}

// Configs that a corrupt or hostile header may hold: errors from validate(), before any layer is
// built (a width of 10^9 would otherwise be a 4 GB weight matrix per layer).
TEST(WeightsHostile, AbsurdConfigValuesAreRefusedBeforeBuilding) {
  pcl_pwclo::test_util::TempDir dir;
  PwcloNet net(ModelConfig::reduced(256));
  saveWeights(net, dir.file("good.pwclo"));
  const std::string bytes = readAll(dir.file("good.pwclo"));
  struct Case {
    std::string from, to, message;
  };
  const std::vector<Case> cases = {
      {"num_points=256", "num_points=1000000000", "num_points = 1000000000"},
      {"level0.mlp=8,8,16", "level0.mlp=8,1000000000,16", "width 1000000000"},
      {"level0.mlp=8,8,16", "level0.mlp=8,-8,16", "width -8"},
      {"level0.mlp=8,8,16", "level0.mlp=8,8,8,8,8,8,8,8,8,8,16", "11 layers"},
      {"pose_hidden=256", "pose_hidden=2000000000", "pose_hidden = 2000000000"},
      {"upconv_k=", "upconv_k=9999", "upconv_k"},
      {"bn_eps=", "bn_eps=inf", "bn_eps"},
      {"num_points=256", "num_points=99999999999999999999", "malformed config value"},
  };
  for (const Case& c : cases) {
    std::string patched = bytes;
    const auto at = patched.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    // Replace the whole line so that the config text stays key=value lines.
    const auto eol = patched.find('\n', at);
    const std::string& line = c.to;
    patched.replace(at, eol - at, line);
    // Keep the length field right (it precedes the text at byte 12).
    const std::uint64_t len_before = [&] {
      std::uint64_t v;
      std::memcpy(&v, bytes.data() + 12, 8);
      return v;
    }();
    const std::uint64_t len = len_before + line.size() - (eol - at);
    std::memcpy(patched.data() + 12, &len, 8);
    pcl_pwclo::test_util::writeText(dir.file("bad.pwclo"), patched);
    SCOPED_TRACE(line);
    EXPECT_PWCLO_ERROR(loadWeights(dir.file("bad.pwclo")), c.message);
  }
}

// A corrupt config length (2^62) and a corrupt tensor-name length: errors, not allocations.
TEST(WeightsHostile, CorruptLengthFieldsDoNotAllocate) {
  pcl_pwclo::test_util::TempDir dir;
  PwcloNet net(ModelConfig::reduced(256));
  saveWeights(net, dir.file("good.pwclo"));
  std::string bytes = readAll(dir.file("good.pwclo"));
  std::string bad = bytes;
  const std::uint64_t huge = std::uint64_t{1} << 62;
  std::memcpy(bad.data() + 12, &huge, 8);
  pcl_pwclo::test_util::writeText(dir.file("len.pwclo"), bad);
  EXPECT_PWCLO_ERROR(loadWeights(dir.file("len.pwclo")), "the config at byte 12 claims 4611686018427387904 bytes");
  // The first tensor name length follows the config and the count.
  std::uint64_t config_len;
  std::memcpy(&config_len, bytes.data() + 12, 8);
  bad = bytes;
  std::memcpy(bad.data() + 20 + config_len + 8, &huge, 8);
  pcl_pwclo::test_util::writeText(dir.file("name.pwclo"), bad);
  EXPECT_PWCLO_ERROR(loadWeights(dir.file("name.pwclo")), "a tensor name at byte");
  // A corrupt element type byte.
  bad = bytes;
  std::uint64_t name_len;
  std::memcpy(&name_len, bytes.data() + 20 + config_len + 8, 8);
  bad[20 + config_len + 8 + 8 + name_len] = 7;
  pcl_pwclo::test_util::writeText(dir.file("type.pwclo"), bad);
  EXPECT_PWCLO_ERROR(loadWeights(dir.file("type.pwclo")), "corrupt element type 7");
}

// Big files: a 1 GiB file that is not a model, a model with 1 GiB of trailing data (both sparse,
// so the test writes nothing), and /dev/zero. Each is refused after reading at most the header
// (64 KiB): peak memory grows by less than 32 MiB, and nothing takes a second.
TEST(WeightsHostile, LargeAndEndlessFilesAreRefusedWithoutReadingThem) {
  pcl_pwclo::test_util::TempDir dir;
  PwcloNet net(ModelConfig::reduced(256));
  saveWeights(net, dir.file("good.pwclo"));
  const auto big = dir.file("big.bin");
  { std::ofstream(big) << "just some bytes"; }
  std::filesystem::resize_file(big, std::uintmax_t{1} << 30);
  const auto trailing = dir.file("trailing.pwclo");
  std::filesystem::copy_file(dir.file("good.pwclo"), trailing);
  const auto model_size = std::filesystem::file_size(trailing);
  std::filesystem::resize_file(trailing, model_size + (std::uintmax_t{1} << 30));

  pcl_pwclo::test_util::resetPeakMemory();
  const double base = pcl_pwclo::test_util::peakMemoryMiB();
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_PWCLO_ERROR(loadWeights(big), "not a PWCLO-Net weight file");
  EXPECT_PWCLO_ERROR(loadWeights(trailing), "has trailing data");
  EXPECT_PWCLO_ERROR(loadWeights("/dev/zero"), "/dev/zero: not a PWCLO-Net weight file");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(pcl_pwclo::test_util::peakMemoryMiB() - base, 32) << "MiB more than before the three loads";
  EXPECT_LT(seconds, 5.0);
  // One byte of trailing data is refused as well (a file is one model, exactly).
  std::filesystem::resize_file(trailing, model_size + 1);
  EXPECT_PWCLO_ERROR(loadWeights(trailing), std::to_string(model_size + 1) + " bytes");
  // A folder.
  EXPECT_PWCLO_ERROR(loadWeights(dir.path()), "is a folder");
}
