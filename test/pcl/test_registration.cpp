// PWCLORegistration: the pcl::Registration contract (guess, output, Ptr use, aliasing), caching
// (swap, clear, encode counts), determinism and bad input. A small randomly initialised model is
// enough for the contract; accuracy with the trained model is tested in test_registration_model.
#include <gtest/gtest.h>

#include <pcl/common/transforms.h>

#include <cmath>
#include <fstream>

#include "pcl_pwclo/nn/device.h"
#include "pcl_pwclo/nn/pose_estimator.h"
#include "pcl_pwclo/registration.h"
#include "pcl_pwclo/util/random.h"
#include "test_util.h"

// PIMPL: this translation unit must not see a single torch header.
#if defined(TORCH_CHECK) || defined(AT_ASSERT) || defined(C10_API)
#error "a torch header reached a user's translation unit through pcl_pwclo/registration.h"
#endif

using namespace pcl_pwclo;
using pcl_pwclo::SE3;

namespace {
constexpr int kN = 256;

// A small model file shared by the tests (random weights: deterministic, not accurate).
const std::string& modelFile() {
  static const std::string path = [] {
    const std::string p = std::string(PWCLO_TEST_BINARY_DIR) + "/registration_test_model.pwclo";
    pcl_pwclo::EstimatorOptions o;
    o.seed = 3;
    pcl_pwclo::PoseEstimator::randomInit(pcl_pwclo::nn::ModelConfig::reduced(kN), o).save(p);
    return p;
  }();
  return path;
}

template <typename PointT>
typename pcl::PointCloud<PointT>::Ptr streetCloud(std::uint64_t seed, int n = 3000) {
  pcl_pwclo::Rng rng(seed);
  typename pcl::PointCloud<PointT>::Ptr c(new pcl::PointCloud<PointT>);
  for (int i = 0; i < n; ++i) {
    PointT p;
    const int kind = int(rng.below(3));
    p.x = float(rng.uniform(-25, 25));
    p.y = kind == 0 ? float(rng.uniform(-20, 20)) : (kind == 1 ? 8.0f : -7.0f);
    p.z = kind == 0 ? -1.0f : float(rng.uniform(-1.0, 5.0));
    if constexpr (pcl::traits::has_intensity_v<PointT>) p.intensity = float(i % 100) / 100.0f;
    c->push_back(p);
  }
  return c;
}

template <typename PointT>
void configure(PWCLORegistration<PointT, PointT>& reg) {
  reg.setModelPath(modelFile());
  reg.setGroundRemoval(false);           // the test clouds are inside the crop and above no ground
  reg.setRefinement(Refinement::kNone);  // these are the network's contracts (test_refinement: the default's)
}

SE3 smallMotion() {
  return pcl_pwclo::makeSE3(pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3::UnitZ(), 0.03),
                            pcl_pwclo::Vec3(0.8, 0.1, 0.02));
}

double maxDiff(const Eigen::Matrix4f& a, const Eigen::Matrix4f& b) {
  return (a - b).cwiseAbs().maxCoeff();
}
}  // namespace

TEST(Registration, DefaultsAndName) {
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  EXPECT_EQ(reg.getClassName(), "PWCLORegistration");
  EXPECT_EQ(reg.getMaximumIterations(), 1);
  EXPECT_EQ(reg.getOptions().preprocess.crop_x_m, 30.0);
  EXPECT_EQ(reg.getOptions().preprocess.ground_z_m, -1.18);
  EXPECT_EQ(reg.getDevice(), "cpu");
}

TEST(Registration, SensorHeightSetsTheGroundCut) {
  using Reg = PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ>;
  Reg reg;
  reg.setSensorHeight(1.73);  // KITTI's mount: the default cut
  EXPECT_NEAR(reg.getOptions().preprocess.ground_z_m, -1.18, 1e-12);
  reg.setGroundRemoval(false);
  reg.setSensorHeight(0.6);  // a small robot: 0.55 m above the road is 0.05 m below the sensor
  EXPECT_TRUE(reg.getOptions().preprocess.remove_ground);
  EXPECT_NEAR(reg.getOptions().preprocess.ground_z_m, -0.05, 1e-12);
  EXPECT_PWCLO_ERROR(reg.setSensorHeight(0.0), "sensor height 0.000000 m");
  EXPECT_PWCLO_ERROR(reg.setSensorHeight(-1.0), "more than 0 and at most 10");
  EXPECT_PWCLO_ERROR(reg.setSensorHeight(std::nan("")), "sensor height");
  EXPECT_NEAR(reg.getOptions().preprocess.ground_z_m, -0.05, 1e-12);  // a refused height changes nothing
}

TEST(Registration, GuessContractAligningWithGuessEqualsPretransformedSource) {
  auto source = streetCloud<pcl::PointXYZ>(1), target = streetCloud<pcl::PointXYZ>(2);
  const Eigen::Matrix4f G = smallMotion().cast<float>();
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> a, b;
  configure(a);
  configure(b);
  // b sees the source already moved by G, and the crop keeps every point either way.
  pcl::PointCloud<pcl::PointXYZ>::Ptr moved(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::transformPointCloud(*source, *moved, G);
  a.setInputSource(source);
  a.setInputTarget(target);
  b.setInputSource(moved);
  b.setInputTarget(target);
  pcl::PointCloud<pcl::PointXYZ> out_a, out_b;
  a.align(out_a, G);
  b.align(out_b);
  ASSERT_TRUE(a.hasConverged());
  EXPECT_LT(maxDiff(a.getFinalTransformation(), b.getFinalTransformation() * G), 2e-4);
  // transformation_ is the network's increment R, final = R * G.
  EXPECT_LT(maxDiff(a.getFinalTransformation(), a.getLastIncrementalTransformation() * G), 1e-5);
  EXPECT_EQ(out_a.size(), source->size());
  // output = final * source.
  const Eigen::Vector4f p = a.getFinalTransformation() * (*source)[10].getVector4fMap();
  EXPECT_LT((out_a[10].getVector3fMap() - p.head<3>()).norm(), 1e-4);
}

TEST(Registration, UsableThroughTheBasePointerAndKeepsFields) {
  auto source = streetCloud<pcl::PointXYZI>(3), target = streetCloud<pcl::PointXYZI>(4);
  auto concrete = pcl::make_shared<PWCLORegistration<pcl::PointXYZI, pcl::PointXYZI>>();
  configure(*concrete);
  pcl::Registration<pcl::PointXYZI, pcl::PointXYZI>::Ptr reg = concrete;
  reg->setInputSource(source);
  reg->setInputTarget(target);
  pcl::PointCloud<pcl::PointXYZI> out;
  reg->align(out);
  EXPECT_TRUE(reg->hasConverged());
  ASSERT_EQ(out.size(), source->size());
  for (std::size_t i = 0; i < out.size(); i += 97) EXPECT_EQ(out[i].intensity, (*source)[i].intensity);
  EXPECT_TRUE(reg->getFinalTransformation().allFinite());
  const double fitness = reg->getFitnessScore();
  EXPECT_TRUE(std::isfinite(fitness));
  // The mask: one weight per output-level point, a softmax over points (sums to ~1).
  const auto mask = concrete->getEmbeddingMask();
  ASSERT_GT(mask->size(), 0u);
  double sum = 0;
  for (const auto& p : *mask) sum += p.intensity;
  EXPECT_NEAR(sum, 1.0, 1e-3);
}

TEST(Registration, SameSeedSameResultAndSwapReuseEqualsFreshObjects) {
  auto c0 = streetCloud<pcl::PointXYZ>(5), c1 = streetCloud<pcl::PointXYZ>(6), c2 = streetCloud<pcl::PointXYZ>(7);
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> odo;
  configure(odo);
  pcl::PointCloud<pcl::PointXYZ> out;
  odo.setInputTarget(c0);
  odo.setInputSource(c1);
  odo.align(out);
  const Eigen::Matrix4f T1 = odo.getFinalTransformation();
  EXPECT_EQ(odo.getEncodeCount(), 2u);
  odo.swapSourceAndTarget();  // c1 becomes the target with its pyramid
  odo.setInputSource(c2);
  odo.align(out);
  const Eigen::Matrix4f T2 = odo.getFinalTransformation();
  EXPECT_EQ(odo.getEncodeCount(), 3u) << "after the swap only the new scan is encoded";
  // Fresh objects give the same numbers.
  for (auto [src, tgt, T] : {std::make_tuple(c1, c0, T1), std::make_tuple(c2, c1, T2)}) {
    PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> fresh;
    configure(fresh);
    fresh.setInputSource(src);
    fresh.setInputTarget(tgt);
    fresh.align(out);
    EXPECT_LT(maxDiff(fresh.getFinalTransformation(), T), 1e-6);
  }
  // The fitness score after a swap measures against the new target, as a fresh object's does.
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> fresh;
  configure(fresh);
  fresh.setInputSource(c2);
  fresh.setInputTarget(c1);
  fresh.align(out);
  EXPECT_NEAR(odo.getFitnessScore(), fresh.getFitnessScore(), 1e-6);
  // clearSource / clearTarget re-encode and give the same answer.
  odo.clearSource();
  odo.clearTarget();
  odo.align(out);
  EXPECT_EQ(odo.getEncodeCount(), 5u);
  EXPECT_LT(maxDiff(odo.getFinalTransformation(), T2), 1e-6);
  // Another seed samples other points, so the answer moves.
  odo.setSeed(99);
  odo.align(out);
  EXPECT_GT(maxDiff(odo.getFinalTransformation(), T2), 1e-7);
}

TEST(Registration, IterationsRerunOnTheRewarpedSource) {
  auto source = streetCloud<pcl::PointXYZ>(8), target = streetCloud<pcl::PointXYZ>(9);
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> one, three;
  configure(one);
  configure(three);
  three.setMaximumIterations(3);
  pcl::PointCloud<pcl::PointXYZ> out;
  for (auto* r : {&one, &three}) {
    r->setInputSource(source);
    r->setInputTarget(target);
    r->align(out);
  }
  EXPECT_EQ(three.getNumIterations(), 3);
  EXPECT_EQ(one.getNumIterations(), 1);
  // Three iterations = one, then two more aligned from its result as the guess.
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> chained;
  configure(chained);
  chained.setInputSource(source);
  chained.setInputTarget(target);
  chained.align(out, one.getFinalTransformation());
  chained.align(out, chained.getFinalTransformation());
  EXPECT_LT(maxDiff(chained.getFinalTransformation(), three.getFinalTransformation()), 1e-4);
}

TEST(Registration, OutputAliasingAnInputThrows) {
  auto source = streetCloud<pcl::PointXYZ>(10), target = streetCloud<pcl::PointXYZ>(11);
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  configure(reg);
  reg.setInputSource(source);
  reg.setInputTarget(target);
  pcl::PointCloud<pcl::PointXYZ>& alias = *source;
  EXPECT_THROW(reg.align(alias), std::invalid_argument);
}

TEST(Registration, BadInput) {
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  configure(reg);
  pcl::PointCloud<pcl::PointXYZ> out;
  // Empty clouds: PCL's own error (the base class rejects them), no crash, not converged.
  pcl::PointCloud<pcl::PointXYZ>::Ptr empty(new pcl::PointCloud<pcl::PointXYZ>);
  reg.setInputSource(empty);
  reg.setInputTarget(streetCloud<pcl::PointXYZ>(1));
  reg.align(out);
  EXPECT_FALSE(reg.hasConverged());
  // NaN points are dropped; fewer points than N are sampled with replacement (with a warning).
  auto few = streetCloud<pcl::PointXYZ>(2, 100);
  for (std::size_t i = 0; i < few->size(); i += 3) (*few)[i].x = NAN;
  few->is_dense = false;
  pcl_pwclo::test_util::WarningCapture warnings;
  reg.setInputSource(few);
  reg.align(out);
  EXPECT_TRUE(reg.hasConverged());
  EXPECT_TRUE(reg.getFinalTransformation().allFinite());
  ASSERT_FALSE(warnings.messages.empty());
  EXPECT_NE(warnings.messages[0].find("sampling with replacement"), std::string::npos);
  // All-NaN: a clear error naming the cloud.
  auto nan = streetCloud<pcl::PointXYZ>(3, 50);
  for (auto& p : *nan) p.x = NAN;
  reg.setInputSource(nan);
  EXPECT_PWCLO_ERROR(reg.align(out), "PWCLORegistration source: no usable point");
  // Missing and corrupt model files name the path.
  EXPECT_PWCLO_ERROR(reg.setModelPath("/nonexistent/model.pwclo"), "/nonexistent/model.pwclo");
  pcl_pwclo::test_util::TempDir dir;
  pcl_pwclo::test_util::writeText(dir.file("junk.pwclo"), "not a model at all");
  EXPECT_PWCLO_ERROR(reg.setModelPath(dir.file("junk.pwclo")), "junk.pwclo");
  // A CUDA request on a build (or machine) without CUDA.
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> gpu;
  gpu.setDevice("cuda");
  gpu.setInputSource(streetCloud<pcl::PointXYZ>(4));
  gpu.setInputTarget(streetCloud<pcl::PointXYZ>(5));
  if (!pcl_pwclo::cudaAvailable()) {
    EXPECT_PWCLO_ERROR(gpu.setModelPath(modelFile()), "cuda");
  }
  // A number of points the model was not trained for.
  reg.setModelPath(modelFile());
  reg.setNumPoints(1000);
  reg.setInputSource(streetCloud<pcl::PointXYZ>(6));
  EXPECT_PWCLO_ERROR(reg.align(out), "the model takes N = 256");
}
