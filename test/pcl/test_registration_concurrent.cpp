// Concurrent use (issue 9): two PWCLORegistration objects aligning from two threads at once give
// the results of one at a time; a model file is loaded once and shared read-only between objects
// (also when several threads load it first at the same moment); libtorch's thread count changes
// only when the caller asks for it. Run under ThreadSanitizer too (docs/robustness.md).
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "pcl_pwclo/nn/pose_estimator.h"
#include "pcl_pwclo/registration.h"
#include "pcl_pwclo/util/random.h"
#include "test_util.h"

using namespace pcl_pwclo;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {
constexpr int kN = 256;

std::string makeModel(const std::string& name, std::uint64_t seed) {
  const std::string p = std::string(PWCLO_TEST_BINARY_DIR) + "/" + name;
  pcl_pwclo::EstimatorOptions o;
  o.seed = seed;
  pcl_pwclo::PoseEstimator::randomInit(pcl_pwclo::nn::ModelConfig::reduced(kN), o).save(p);
  return p;
}
const std::string& modelFile() {
  static const std::string path = makeModel("registration_concurrent_model.pwclo", 7);
  return path;
}

Cloud::Ptr street(std::uint64_t seed) {
  pcl_pwclo::Rng rng(seed);
  Cloud::Ptr c(new Cloud);
  for (int i = 0; i < 3000; ++i) {
    const int kind = int(rng.below(3));
    c->push_back(pcl::PointXYZ(float(rng.uniform(-25, 25)),
                               kind == 0 ? float(rng.uniform(-20, 20)) : (kind == 1 ? 8.0f : -7.0f),
                               kind == 0 ? -1.0f : float(rng.uniform(-1.0, 5.0))));
  }
  return c;
}

/// Registers the scan pairs (s_i, s_i+1) of a short sequence in one object, scan-to-scan.
std::vector<Eigen::Matrix4f> odometry(const std::vector<Cloud::Ptr>& scans) {
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  reg.setModelPath(modelFile());
  reg.setGroundRemoval(false);
  std::vector<Eigen::Matrix4f> out;
  Cloud aligned;
  reg.setInputTarget(scans[0]);
  for (std::size_t i = 1; i < scans.size(); ++i) {
    reg.setInputSource(scans[i]);
    reg.align(aligned);
    EXPECT_TRUE(reg.hasConverged());
    out.push_back(reg.getFinalTransformation());
    reg.swapSourceAndTarget();
  }
  return out;
}

double maxDiff(const std::vector<Eigen::Matrix4f>& a, const std::vector<Eigen::Matrix4f>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, double((a[i] - b[i]).cwiseAbs().maxCoeff()));
  return d;
}
}  // namespace

// Two objects, two threads, two different sequences at once = the same numbers as one after the
// other (bit for bit: the forward pass is deterministic for a fixed thread count).
TEST(RegistrationConcurrent, TwoThreadsGiveTheSequentialResults) {
  std::vector<Cloud::Ptr> seq_a, seq_b;
  for (std::uint64_t i = 0; i < 4; ++i) {
    seq_a.push_back(street(10 + i));
    seq_b.push_back(street(20 + i));
  }
  const auto ref_a = odometry(seq_a), ref_b = odometry(seq_b);
  ASSERT_EQ(ref_a.size(), 3u);
  EXPECT_GT(maxDiff(ref_a, ref_b), 1e-6) << "the two sequences must differ for the test to mean anything";
  for (int round = 0; round < 2; ++round) {
    std::vector<Eigen::Matrix4f> got_a, got_b;
    std::thread ta([&] { got_a = odometry(seq_a); });
    std::thread tb([&] { got_b = odometry(seq_b); });
    ta.join();
    tb.join();
    ASSERT_EQ(got_a.size(), ref_a.size());
    ASSERT_EQ(got_b.size(), ref_b.size());
    EXPECT_EQ(maxDiff(got_a, ref_a), 0.0) << "round " << round;
    EXPECT_EQ(maxDiff(got_b, ref_b), 0.0) << "round " << round;
  }
}

// Two threads register a sequence each with objects that share one model (the same file) while a
// third, on other objects, keeps setting model paths (that file and another): the registrations
// are bit for bit the sequential ones, and every object setting the shared file gets the one
// model. A lost lock in the model cache is a data race that this run shows only sometimes;
// ThreadSanitizer shows it every time (docs/robustness.md, "Sanitizer builds").
TEST(RegistrationConcurrent, AligningWhileAnotherThreadSetsModelPaths) {
  std::vector<Cloud::Ptr> seq_a, seq_b;
  for (std::uint64_t i = 0; i < 4; ++i) {
    seq_a.push_back(street(30 + i));
    seq_b.push_back(street(40 + i));
  }
  const auto ref_a = odometry(seq_a), ref_b = odometry(seq_b);
  const std::string other = makeModel("registration_concurrent_setter.pwclo", 10);
  RegistrationCore holder;  // the shared model, for comparison
  holder.options().model_path = modelFile();
  holder.loadModel();
  std::vector<Eigen::Matrix4f> got_a, got_b;
  std::atomic<int> running{2};
  int sets = 0, shared = 0;
  std::thread ta([&] {
    got_a = odometry(seq_a);
    --running;
  });
  std::thread tb([&] {
    got_b = odometry(seq_b);
    --running;
  });
  std::thread setter([&] {
    while (running.load() > 0 || sets < 8) {
      PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
      reg.setModelPath(sets % 2 ? other : modelFile());
      reg.setModelPath(modelFile());
      RegistrationCore core;
      core.options().model_path = modelFile();
      core.loadModel();
      shared += core.model().get() == holder.model().get();
      ++sets;
    }
  });
  ta.join();
  tb.join();
  setter.join();
  ASSERT_EQ(got_a.size(), ref_a.size());
  ASSERT_EQ(got_b.size(), ref_b.size());
  EXPECT_EQ(maxDiff(got_a, ref_a), 0.0);
  EXPECT_EQ(maxDiff(got_b, ref_b), 0.0);
  EXPECT_EQ(shared, sets);
  EXPECT_GE(sets, 8);
}

// One load per model file: cores with the same file (another spelling of the path included)
// share one PoseEstimator; another file is another object; 4 threads loading a fresh file at the
// same moment all get one object.
TEST(RegistrationConcurrent, ModelIsLoadedOnceAndShared) {
  RegistrationCore a, b, c, other;
  a.options().model_path = modelFile();
  b.options().model_path = modelFile();
  const std::filesystem::path p(modelFile());
  c.options().model_path = (p.parent_path() / "." / p.filename()).string();  // another spelling
  other.options().model_path = makeModel("registration_concurrent_other.pwclo", 8);
  for (auto* core : {&a, &b, &c, &other}) core->loadModel();
  ASSERT_TRUE(a.model());
  EXPECT_EQ(a.model().get(), b.model().get());
  EXPECT_EQ(a.model().get(), c.model().get());
  EXPECT_NE(a.model().get(), other.model().get());
  EXPECT_EQ(a.model().use_count(), 3);  // the cache holds a weak reference only

  const std::string fresh = makeModel("registration_concurrent_fresh.pwclo", 9);
  std::vector<RegistrationCore> cores(4);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (auto& core : cores) {
    core.options().model_path = fresh;
    threads.emplace_back([&ready, &c = core] {
      ++ready;
      while (ready.load() < 4) std::this_thread::yield();  // start together
      c.loadModel();
    });
  }
  for (auto& t : threads) t.join();
  for (auto& core : cores) EXPECT_EQ(core.model().get(), cores[0].model().get());
  EXPECT_EQ(cores[0].model().use_count(), 4);
}

// The libtorch thread count is the caller's: constructing, loading and aligning leave it alone;
// setNumThreads(n) sets it (process-wide, as documented) also when the model was already cached.
TEST(RegistrationConcurrent, TorchThreadsChangeOnlyWhenAsked) {
  const int before = pcl_pwclo::inferenceThreads();
  ASSERT_GE(before, 1);
  {
    PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
    reg.setModelPath(modelFile());
    reg.setGroundRemoval(false);
    reg.setInputSource(street(1));
    reg.setInputTarget(street(2));
    Cloud out;
    reg.align(out);
    EXPECT_EQ(pcl_pwclo::inferenceThreads(), before);
  }
  const int wanted = before == 1 ? 2 : 1;
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> holder, cached;
  holder.setModelPath(modelFile());  // keeps the model alive in the cache
  cached.setNumThreads(wanted);
  cached.setModelPath(modelFile());  // a cache hit: no new PoseEstimator, the setting still applies
  EXPECT_EQ(pcl_pwclo::inferenceThreads(), wanted);
  pcl_pwclo::setInferenceThreads(before);
  EXPECT_EQ(pcl_pwclo::inferenceThreads(), before);
  EXPECT_PWCLO_ERROR(pcl_pwclo::setInferenceThreads(0), "at least 1 thread");
}
