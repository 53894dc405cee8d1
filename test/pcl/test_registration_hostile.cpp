// Hostile and extreme scans through PWCLORegistration::align and the preprocessing (issue 9): 0, 1
// and 7 points, 2 million points, all points identical, on a line, on a plane, coordinates of
// 1e30, NaN and Inf mixed in. The contract (docs/robustness.md): a clear pcl_pwclo::Error or a
// well-defined result, never a crash or a hang; a result is either converged with a finite proper
// transform, or not converged with the guess returned.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>

#include "pcl_pwclo/dataset/preprocess.h"
#include "pcl_pwclo/nn/pose_estimator.h"
#include "pcl_pwclo/registration.h"
#include "pcl_pwclo/util/random.h"
#include "test_util.h"

using namespace pcl_pwclo;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {
constexpr int kN = 256;

// A small random model (the contract does not need accuracy); its own file name, so that suites
// running in parallel do not write the same file.
const std::string& modelFile() {
  static const std::string path = [] {
    const std::string p = std::string(PWCLO_TEST_BINARY_DIR) + "/registration_hostile_model.pwclo";
    pcl_pwclo::EstimatorOptions o;
    o.seed = 5;
    pcl_pwclo::PoseEstimator::randomInit(pcl_pwclo::nn::ModelConfig::reduced(kN), o).save(p);
    return p;
  }();
  return path;
}

Cloud::Ptr street(std::uint64_t seed, int n = 3000) {
  pcl_pwclo::Rng rng(seed);
  Cloud::Ptr c(new Cloud);
  c->reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const int kind = int(rng.below(3));
    c->push_back(pcl::PointXYZ(float(rng.uniform(-25, 25)),
                               kind == 0 ? float(rng.uniform(-20, 20)) : (kind == 1 ? 8.0f : -7.0f),
                               kind == 0 ? -1.0f : float(rng.uniform(-1.0, 5.0))));
  }
  return c;
}

Cloud::Ptr cloudOf(std::size_t n, const std::function<pcl::PointXYZ(std::size_t)>& point) {
  Cloud::Ptr c(new Cloud);
  c->resize(n);
  for (std::size_t i = 0; i < n; ++i) (*c)[i] = point(i);
  c->is_dense = false;
  return c;
}

struct Outcome {
  bool threw = false;
  std::string error;
  bool converged = false;
  Eigen::Matrix4f final_transform = Eigen::Matrix4f::Zero();
  std::size_t output_size = 0;
};

/// Aligns `source` to a normal street scan with the guess G, catching pcl_pwclo::Error.
Outcome alignToStreet(const Cloud::Ptr& source, const Eigen::Matrix4f& G = Eigen::Matrix4f::Identity(),
                      double crop_m = 30.0) {
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  reg.setModelPath(modelFile());
  reg.setGroundRemoval(false);
  reg.setCrop(crop_m, crop_m);
  reg.setInputSource(source);
  reg.setInputTarget(street(77));
  Cloud out;
  Outcome o;
  try {
    reg.align(out, G);
    o.converged = reg.hasConverged();
    o.final_transform = reg.getFinalTransformation();
    o.output_size = out.size();
  } catch (const pcl_pwclo::Error& e) {
    o.threw = true;
    o.error = e.what();
  }
  return o;
}

/// Converged with a finite proper rigid transform.
void expectProperResult(const Outcome& o, std::size_t source_size) {
  ASSERT_FALSE(o.threw) << o.error;
  EXPECT_TRUE(o.converged);
  EXPECT_TRUE(o.final_transform.allFinite());
  const Eigen::Matrix3f R = o.final_transform.topLeftCorner<3, 3>();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3f::Identity()).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_NEAR(R.determinant(), 1.0f, 1e-4);
  EXPECT_EQ(o.final_transform.row(3), Eigen::RowVector4f(0, 0, 0, 1));
  EXPECT_EQ(o.output_size, source_size);
}

const Eigen::Matrix4f kGuess = [] {
  Eigen::Matrix4f G = Eigen::Matrix4f::Identity();
  G(0, 3) = 0.5f;
  return G;
}();
}  // namespace

// 0 points: PCL's own checks (PCL_ERROR), no exception. An object that never had a cloud on that
// side does not converge; setInputSource / setInputTarget with an empty cloud are refused by
// pcl::Registration and the previous cloud stays (as for ICP): the align equals the one before.
TEST(RegistrationHostile, EmptySourceOrTargetIsNotConverged) {
  Cloud out;
  for (int empty_side = 0; empty_side < 2; ++empty_side) {
    PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> fresh;
    fresh.setModelPath(modelFile());
    fresh.setInputSource(empty_side == 0 ? Cloud::Ptr(new Cloud) : street(1));
    fresh.setInputTarget(empty_side == 1 ? Cloud::Ptr(new Cloud) : street(2));
    fresh.align(out);
    EXPECT_FALSE(fresh.hasConverged()) << (empty_side == 0 ? "empty source" : "empty target");
  }
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  reg.setModelPath(modelFile());
  reg.setGroundRemoval(false);
  reg.setInputSource(street(1));
  reg.setInputTarget(street(2));
  reg.align(out);
  ASSERT_TRUE(reg.hasConverged());
  const Eigen::Matrix4f before = reg.getFinalTransformation();
  reg.setInputTarget(Cloud::Ptr(new Cloud));  // refused: the target stays street(2)
  reg.setInputSource(Cloud::Ptr(new Cloud));  // refused: the source stays street(1)
  reg.align(out);
  EXPECT_TRUE(reg.hasConverged());
  EXPECT_EQ(reg.getFinalTransformation(), before);
  EXPECT_EQ(out.size(), 3000u);
}

// 1 and 7 points, and 3000 copies of one point: sampled with replacement to N (a warning), the
// network runs on a degenerate cloud and gives a finite proper transform.
TEST(RegistrationHostile, OneSevenAndIdenticalPointsGiveAFiniteResult) {
  for (std::size_t n : {std::size_t{1}, std::size_t{7}, std::size_t{3000}}) {
    SCOPED_TRACE(std::to_string(n) + " points");
    pcl_pwclo::test_util::WarningCapture warnings;
    const auto source = cloudOf(n, [n](std::size_t i) {
      return n == 3000 ? pcl::PointXYZ(3.0f, -2.0f, 0.5f) : pcl::PointXYZ(float(i), 1.0f, 0.25f * float(i));
    });
    const Outcome o = alignToStreet(source, kGuess);
    expectProperResult(o, n);
    if (n < kN) {
      ASSERT_FALSE(warnings.messages.empty());
      EXPECT_NE(warnings.messages[0].find("only " + std::to_string(n) + " points"), std::string::npos);
    }
  }
}

// Every point on a line, or on a plane: finite proper transforms (the network has no rank
// condition to fail; what it returns for a degenerate scene is not meaningful, only finite).
TEST(RegistrationHostile, LineAndPlaneGiveAFiniteResult) {
  pcl_pwclo::Rng rng(3);
  const auto line = cloudOf(5000, [&](std::size_t) {
    const float s = float(rng.uniform(-20, 20));
    return pcl::PointXYZ(s, 0.5f * s, 1.0f);
  });
  expectProperResult(alignToStreet(line, kGuess), 5000);
  const auto plane = cloudOf(5000, [&](std::size_t) {
    return pcl::PointXYZ(float(rng.uniform(-25, 25)), float(rng.uniform(-25, 25)), -1.0f);
  });
  expectProperResult(alignToStreet(plane, kGuess), 5000);
}

// NaN, +Inf and -Inf in any coordinate are dropped by the preprocessing; the rest registers.
TEST(RegistrationHostile, NanAndInfPointsAreDropped) {
  auto source = street(4);
  const float bad[3] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                        -std::numeric_limits<float>::infinity()};
  for (std::size_t i = 0; i < source->size(); i += 4) {
    auto& p = (*source)[i];
    (i / 4 % 3 == 0 ? p.x : i / 4 % 3 == 1 ? p.y : p.z) = bad[i % 3];
  }
  source->is_dense = false;
  expectProperResult(alignToStreet(source, kGuess), source->size());
  // The filter counts: exactly the 750 bad points are gone.
  pcl_pwclo::PreprocessOptions p;
  p.remove_ground = false;
  p.num_points = kN;
  pcl_pwclo::Scan scan(static_cast<Eigen::Index>(source->size()), 4);
  for (std::size_t i = 0; i < source->size(); ++i)
    scan.row(Eigen::Index(i)) << (*source)[i].x, (*source)[i].y, (*source)[i].z, 0.f;
  EXPECT_EQ(pcl_pwclo::validPointIndices(scan, p).size(), source->size() - 750);
}

// Coordinates of 1e30: outside the default 30 m crop, so a scan of only such points is a clear
// error naming the cloud. With the crop opened to 1e31 m the network gets them; its squared
// distances overflow float, and the result is one of the two defined outcomes: a finite proper
// transform (converged; not meaningful), or a non-finite network output reported as not
// converged with the guess returned. Which one depends on how NaN distances fall in the farthest
// point sampling (it varied between runs); before the fix a zero quaternion threw from
// quatNormalize.
TEST(RegistrationHostile, HugeCoordinates) {
  const auto far = cloudOf(500, [](std::size_t i) { return pcl::PointXYZ(1e30f, float(i) * 1e28f, -1e30f); });
  const Outcome cropped = alignToStreet(far, kGuess);
  ASSERT_TRUE(cropped.threw);
  EXPECT_NE(cropped.error.find("PWCLORegistration source: no usable point (500 points"), std::string::npos)
      << cropped.error;
  for (int run = 0; run < 3; ++run) {
    const Outcome open = alignToStreet(far, kGuess, 1e31);
    ASSERT_FALSE(open.threw) << open.error;
    if (open.converged) {
      expectProperResult(open, 500);
    } else {
      EXPECT_EQ(open.final_transform, kGuess);
    }
  }
  // A normal scan with a few 1e30 points in it and the default crop: they are cropped away.
  auto mixed = street(5);
  for (std::size_t i = 0; i < mixed->size(); i += 10) (*mixed)[i].x = 1e30f;
  expectProperResult(alignToStreet(mixed, kGuess), mixed->size());
}

// 2 million points (a 128-beam sensor at 10 Hz gives ~2.6 M): the preprocessing keeps one index
// per valid point (4 bytes) next to the scan copy (16 bytes a point), so 2 M points cost ~40 MB
// beyond the cloud itself, and the network sees N points whatever the scan size.
TEST(RegistrationHostile, TwoMillionPoints) {
  pcl_pwclo::Rng rng(6);
  const auto big = cloudOf(2'000'000, [&](std::size_t) {
    return pcl::PointXYZ(float(rng.uniform(-40, 40)), float(rng.uniform(-40, 40)), float(rng.uniform(-2, 3)));
  });
  const auto t0 = std::chrono::steady_clock::now();
  expectProperResult(alignToStreet(big, kGuess), big->size());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("seconds", std::to_string(seconds));
  EXPECT_LT(seconds, 60.0);  // 1.5 s under ASan + UBSan on the loaded 2-core machine
}

// The preprocessing alone on the degenerate scans: exactly N rows, all finite, every row one of
// the input points; a scan of only NaN/Inf is a clear error.
TEST(RegistrationHostile, PreprocessingOfDegenerateScans) {
  pcl_pwclo::PreprocessOptions p;
  p.remove_ground = false;
  p.num_points = kN;
  pcl_pwclo::Scan one(1, 4);
  one << 1.f, 2.f, 0.5f, 0.f;
  pcl_pwclo::Rng rng(1);
  pcl_pwclo::test_util::WarningCapture warnings;
  const auto r = pcl_pwclo::preprocess(one, p, rng, "one-point scan");
  ASSERT_EQ(r.points.rows(), kN);
  EXPECT_TRUE(r.with_replacement);
  EXPECT_EQ(r.valid_count, 1u);
  for (Eigen::Index i = 0; i < r.points.rows(); ++i) EXPECT_EQ(r.points.row(i), Eigen::RowVector3f(1.f, 2.f, 0.5f));
  pcl_pwclo::Scan bad(3, 4);
  bad << NAN, 0.f, 0.f, 0.f, 0.f, INFINITY, 0.f, 0.f, 0.f, 0.f, -INFINITY, 0.f;
  EXPECT_PWCLO_ERROR(pcl_pwclo::preprocess(bad, p, rng, "bad scan"), "bad scan: no usable point (3 points");
  pcl_pwclo::Scan empty(0, 4);
  EXPECT_PWCLO_ERROR(pcl_pwclo::preprocess(empty, p, rng, "empty scan"), "empty scan: no usable point (0 points");
  // The estimator itself refuses what the preprocessing would never give it.
  const pcl_pwclo::PoseEstimator model(modelFile());
  pcl_pwclo::Points seven(7, 3);
  seven.setZero();
  EXPECT_PWCLO_ERROR(model.encode(seven), "got 7 points, the model takes exactly 256");
  pcl_pwclo::Points with_inf = r.points;
  with_inf(3, 1) = INFINITY;
  EXPECT_PWCLO_ERROR(model.encode(with_inf), "NaN or Inf");
}
