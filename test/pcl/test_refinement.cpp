// Learned plus geometric (refinement.h): the mask-weighted point-to-plane / GICP refinement
// recovers known motions of synthetic pairs, leaves the network's result bit for bit alone when
// off, takes the registration's embedding mask, computes each cloud once across swaps, and a
// moving object's points with zero weight stop pulling the result away from the static truth.
//
// Every tolerance below is the measured error (printed as "[ measured ]", re-measure with
// `build/test/test_refinement | grep measured`) with the margin its comment gives.
#include <gtest/gtest.h>

#include <pcl/common/transforms.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <utility>

#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/nn/pose_estimator.h"
#include "pcl_pwclo/registration.h"
#include "pcl_pwclo/util/geometry.h"
#include "pcl_pwclo/util/random.h"
#include "pose_error.h"
#include "synth/world.h"
#include "test_util.h"

using namespace pcl_pwclo;
using pcl_pwclo::SE3;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Mask = pcl::PointCloud<pcl::PointXYZI>;
namespace synth = pcl_pwclo::synth;

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

using pcl_pwclo::test_util::poseError;
using pcl_pwclo::test_util::PoseError;
using pcl_pwclo::test_util::report;

/// What the network gets wrong, roughly: 0.15 m and 0.5 degrees (about 4x the shipped model's p95
/// per-pair error, docs/model-card.md), applied to the truth.
SE3 perturbed(const SE3& truth) {
  const SE3 d =
      pcl_pwclo::makeSE3(pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3(0.3, 0.2, 1.0).normalized(), 0.5 / kRadToDeg),
                         pcl_pwclo::Vec3(0.12, -0.08, 0.03));
  return truth * d;
}

/// The error allowed after refining consecutive scans of the generated sequence: about twice the
/// largest measured over this file's pairs (from the perturbed truth and after the shipped model,
/// with RefinementOptions' defaults: point-to-plane <= 0.0194 m, <= 0.0604 deg, GICP <= 0.0062 m,
/// <= 0.0216 deg; with the former 5 iterations, one pass and 20 neighbours 0.0233 m, 0.0717 deg
/// and 0.0070 m, 0.0253 deg).
PoseError consecutiveTolerance(Refinement method) {
  // Measured with this project's refinement (from the perturbed truth and after the shipped model):
  // point-to-plane <= 0.0026 m, <= 0.0301 deg; GICP <= 0.0027 m, <= 0.0236 deg; voxelised GICP
  // <= 0.0039 m, <= 0.0129 deg: about 2x.
  switch (method) {
    case Refinement::kPointToPlane:
      return {0.006, 0.06};
    case Refinement::kGICP:
      return {0.006, 0.05};
    default:
      return {0.008, 0.03};
  }
}

RefinementOptions optionsFor(Refinement method) {
  RefinementOptions o;
  o.method = method;
  return o;
}

/// One synthetic urban sequence (the generator's, with moving objects), made once.
const synth::World& urbanWorld() {
  static const synth::World world = [] {
    synth::WorldOptions o;
    o.preset = "urban";
    o.frames = 5;
    o.seed = 23;
    return synth::World(o);
  }();
  return world;
}

Cloud::Ptr urbanScan(std::size_t j) {
  return toCloudXYZ(urbanWorld().scan(j).scan);
}

// A small model file (random weights: deterministic, not accurate) for the contract tests.
constexpr int kN = 256;
const std::string& smallModel() {
  static const std::string path = [] {
    const std::string p = std::string(PWCLO_TEST_BINARY_DIR) + "/refinement_test_model.pwclo";
    pcl_pwclo::EstimatorOptions o;
    o.seed = 5;
    pcl_pwclo::PoseEstimator::randomInit(pcl_pwclo::nn::ModelConfig::reduced(kN), o).save(p);
    return p;
  }();
  return path;
}

}  // namespace

TEST(Refinement, NamesAndBadOptions) {
  for (Refinement r : {Refinement::kNone, Refinement::kPointToPlane, Refinement::kGICP, Refinement::kVoxelGICP}) {
    EXPECT_EQ(parseRefinement(refinementName(r)), r);
  }
  EXPECT_PWCLO_ERROR(parseRefinement("icp"),
                     "unknown refinement 'icp'; choose none, point-to-plane, gicp, vgicp or pcl-gicp");
  auto bad = [](auto change, const char* message) {
    RefinementOptions o;
    change(o);
    EXPECT_PWCLO_ERROR(validate(o), message);
  };
  bad([](RefinementOptions& o) { o.max_iterations = 0; }, "iterations must be at least 1, got 0");
  bad([](RefinementOptions& o) { o.voxel_m = 0; }, "voxel size must be > 0 m");
  bad([](RefinementOptions& o) { o.voxel_m = NAN; }, "voxel size must be > 0 m");
  bad([](RefinementOptions& o) { o.max_correspondence_m = -1; }, "maximum correspondence distance must be > 0 m");
  bad([](RefinementOptions& o) { o.neighbours = 2; }, "at least 3, got 2");
  bad([](RefinementOptions& o) { o.epsilon_rotation_rad = -1; }, "epsilons must be >= 0");
  bad([](RefinementOptions& o) { o.mask_radius_m = -0.5; }, "mask radius must be >= 0 m");
  bad([](RefinementOptions& o) { o.coarse_max_correspondence_m = -1; },
      "coarse maximum correspondence distance must be >= 0 m (0: off), got -1");
  bad([](RefinementOptions& o) { o.coarse_max_correspondence_m = INFINITY; },
      "coarse maximum correspondence distance must be >= 0 m");
  bad([](RefinementOptions& o) { o.degeneracy_ratio = 1.5; }, "degeneracy ratio must be in [0, 1)");
  bad([](RefinementOptions& o) { o.threads = 0; }, "threads must be at least 1, got 0");
  bad([](RefinementOptions& o) { o.covariance_cell_m = -1; }, "covariance cell must be >= 0 m");
  using S = RefinementOptions::Starts;
  for (S st : {S::kAll, S::kNetwork, S::kOthers}) EXPECT_EQ(parseStarts(startsName(st)), st);
  EXPECT_PWCLO_ERROR(parseStarts("both"), "unknown refinement starts 'both'; choose all, network or guess");
  bad([](RefinementOptions& o) { o.precise_stride = 0; }, "precise pass's stride must be at least 1, got 0");
  bad([](RefinementOptions& o) { o.reuse_motion_m = NAN; }, "correspondence reuse motion must be >= 0 m");
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  EXPECT_EQ(reg.getRefinementOptions().method, Refinement::kGICP) << "the default is the accurate mode";
  EXPECT_PWCLO_ERROR(reg.setRefinement(Refinement::kGICP, 0), "iterations must be at least 1");
  MaskWeightedRefinement alone;
  alone.setOptions(optionsFor(Refinement::kPointToPlane));
  EXPECT_PWCLO_ERROR(alone.refine(Eigen::Matrix4f::Identity(), Mask()), "no source cloud; set it before refining");
}

// pwclo_odometry refuses --refine for PCL's methods (it refines the network's estimate).
TEST(Refinement, TheToolRefusesARefinementWithoutTheNetwork) {
  pcl_pwclo::test_util::TempDir dir;
  const std::string cmd = std::string(PWCLO_TOOLS_DIR) + "/pwclo_odometry --method gicp --refine gicp --scans " +
                          dir.file("none") + " --out " + dir.file("out") + " 2> " + dir.file("err.txt");
  EXPECT_NE(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(dir.file("err.txt"));
  const std::string err((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(err.find("--refine gicp refines PWCLO-Net's estimate: use it with --method pwclo"), std::string::npos)
      << err;
}

// The rule of refinement.h: a source point takes M * w of its nearest mask point, capped at 1;
// with no mask point within mask_radius_m, 1.
TEST(Refinement, MaskWeightsFollowTheNearestMaskPoint) {
  Cloud::Ptr source(new Cloud);
  for (float x : {0.0f, 10.0f, 20.0f, 40.0f}) source->push_back(pcl::PointXYZ(x, 0, 0));
  Mask mask;  // M = 4 points: M * w = 0.4, 2.0 (capped to 1), 0.0, 1.6
  for (auto [x, w] : {std::pair{0.3f, 0.1f}, {10.2f, 0.5f}, {19.6f, 0.0f}, {25.0f, 0.4f}})
    mask.push_back(pcl::PointXYZI(x, 0, 0, w));
  MaskWeightedRefinement refine;
  RefinementOptions o;
  o.voxel_m = 0.1;  // the four points stay as they are
  refine.setOptions(o);
  refine.setSource(source);
  const std::vector<float> w = refine.maskWeights(mask);
  ASSERT_EQ(w.size(), 4u);
  ASSERT_EQ(refine.sourcePoints().size(), 4u);
  std::vector<std::pair<float, float>> by_x;  // the voxel grid may reorder the points
  for (std::size_t i = 0; i < 4; ++i) by_x.emplace_back(refine.sourcePoints()[i].x, w[i]);
  std::sort(by_x.begin(), by_x.end());
  EXPECT_FLOAT_EQ(by_x[0].second, 0.4f);
  EXPECT_FLOAT_EQ(by_x[1].second, 1.0f);
  EXPECT_FLOAT_EQ(by_x[2].second, 0.0f);
  EXPECT_FLOAT_EQ(by_x[3].second, 1.0f) << "15 m from every mask point: no evidence, full weight";
  EXPECT_EQ(refine.maskWeights(Mask()), std::vector<float>(4, 1.0f)) << "an empty mask weighs every point 1";
}

// Consecutive scans of a generated sequence (resampled surfaces, range noise, moving cars), from
// the truth moved by a network-sized error, and the same scan moved by a known transform.
TEST(Refinement, RecoversKnownTransformsOfSyntheticPairs) {
  const std::vector<SE3> poses = urbanWorld().lidarPoses();
  for (Refinement method : {Refinement::kPointToPlane, Refinement::kGICP, Refinement::kVoxelGICP}) {
    const std::string name = refinementName(method);
    for (std::size_t j = 1; j < 5; ++j) {
      const SE3 truth = pcl_pwclo::relative(poses[j - 1], poses[j]);  // maps scan j into scan j-1
      MaskWeightedRefinement refine;
      refine.setOptions(optionsFor(method));
      refine.setSource(urbanScan(j));
      refine.setTarget(urbanScan(j - 1));
      const auto r = refine.refine(perturbed(truth).cast<float>(), Mask());
      ASSERT_TRUE(r.valid) << name << " pair " << j;
      const PoseError e = poseError(r.transform.cast<double>(), truth);
      report(name + " consecutive pair " + std::to_string(j), e);
      EXPECT_LT(e.t_m, consecutiveTolerance(method).t_m) << name << " pair " << j;
      EXPECT_LT(e.r_deg, consecutiveTolerance(method).r_deg) << name << " pair " << j;
    }
    // The same scan moved by T^-1: the same points, so the refinement lands on T itself.
    const SE3 T = pcl_pwclo::makeSE3(pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3::UnitZ(), 2.0 / kRadToDeg),
                                     pcl_pwclo::Vec3(1.1, 0.1, 0.02));
    const Cloud::Ptr target = urbanScan(0);
    Cloud::Ptr source(new Cloud);
    pcl::transformPointCloud(*target, *source, Eigen::Matrix4f(pcl_pwclo::inverse(T).cast<float>()));
    MaskWeightedRefinement refine;
    refine.setOptions(optionsFor(method));
    refine.setSource(source);
    refine.setTarget(target);
    const auto r = refine.refine(perturbed(T).cast<float>(), Mask());
    ASSERT_TRUE(r.valid);
    const PoseError e = poseError(r.transform.cast<double>(), T);
    report(name + " known transform", e);
    // Measured: point-to-plane 0.0007 m, 0.0000 deg; GICP 0.0004 m, 0.0050 deg; voxelised GICP
    // 0.0009 m, 0.0146 deg (the voxel grids of the two copies differ, and the minima are not exactly
    // the truth there): ~2x.
    EXPECT_LT(e.t_m, 0.002) << name;
    EXPECT_LT(e.r_deg, method == Refinement::kPointToPlane ? 0.01 : 0.03) << name;
  }
}

// Coarse to fine (coarse_max_correspondence_m): from a start 3 m off along the street, far beyond
// the 0.5 m pairs, one pass stays off (measured 2.69 m point-to-plane, 2.88 m GICP; from 1.2 m off
// one pass still walks in); a first pass with 4 m pairs brings the estimate into the precise
// pass's basin, which lands on the truth as from a near start (measured 0.0006 / 0.0013 m, 0.0000 deg).
TEST(Refinement, CoarseToFineRecoversAStartBeyondTheFineDistance) {
  const SE3 T = pcl_pwclo::makeSE3(pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3::UnitZ(), 1.0 / kRadToDeg),
                                   pcl_pwclo::Vec3(1.5, 0.1, 0.0));
  const Cloud::Ptr target = urbanScan(0);
  Cloud::Ptr source(new Cloud);
  pcl::transformPointCloud(*target, *source, Eigen::Matrix4f(pcl_pwclo::inverse(T).cast<float>()));
  const SE3 far_start = T * pcl_pwclo::makeSE3(pcl_pwclo::quatIdentity(), pcl_pwclo::Vec3(-3.0, 0.0, 0.0));
  // Point-to-plane is left out: along the street its coarse pass slides (measured 1.81 m from 3 m).
  for (Refinement method : {Refinement::kGICP, Refinement::kVoxelGICP}) {
    const std::string name = refinementName(method);
    auto refineFrom = [&](double coarse_m) {
      RefinementOptions o = optionsFor(method);
      o.max_iterations = 20;
      o.coarse_max_correspondence_m = coarse_m;
      MaskWeightedRefinement refine;
      refine.setOptions(o);
      refine.setSource(source);
      refine.setTarget(target);
      const auto r = refine.refine(far_start.cast<float>(), Mask());
      return std::pair{r, poseError(r.transform.cast<double>(), T)};
    };
    const auto [one, one_error] = refineFrom(0.0);
    const auto [two, two_error] = refineFrom(4.0);
    report(name + " one pass (0.5 m), 3 m start", one_error);
    report(name + " coarse 4 m then 0.5 m", two_error);
    ASSERT_TRUE(two.valid) << name;
    EXPECT_GT(one_error.t_m, 0.1) << name << ": from 3 m off the 0.5 m pass alone should not reach the truth";
    // As the near start of RecoversKnownTransformsOfSyntheticPairs (0.002 m, 0.01 / 0.05 deg).
    EXPECT_LT(two_error.t_m, 0.002) << name;
    EXPECT_LT(two_error.r_deg, 0.01) << name;
    EXPECT_GE(two.iterations, 2) << name << ": both passes count their iterations";
  }
}

// A street (ground, two facades, two doorways) and a truck beside the car that drives 0.4 m
// further than the car between the scans: the front and back of the truck pull a plain ICP / GICP
// along the street, and with their mask weights zeroed they no longer do.
TEST(Refinement, ZeroingTheMovingPointsWeightsMovesTowardTheStaticTruth) {
  pcl_pwclo::Rng rng(41);
  using V = Eigen::Vector3f;
  std::vector<V> world, truck;
  auto plane = [&](std::vector<V>& out, const V& o, const V& u, const V& v, int n) {  // 2 cm noise
    for (int i = 0; i < n; ++i) {
      const V noise(float(rng.normal(0, 0.02)), float(rng.normal(0, 0.02)), float(rng.normal(0, 0.02)));
      out.push_back(o + float(rng.uniform(0, 1)) * u + float(rng.uniform(0, 1)) * v + noise);
    }
  };
  plane(world, V(-30, -12, -1.7f), V(60, 0, 0), V(0, 24, 0), 12000);  // road
  plane(world, V(-30, 9, -1.7f), V(60, 0, 0), V(0, 0, 8), 6000);      // facades
  plane(world, V(-30, -9, -1.7f), V(60, 0, 0), V(0, 0, 8), 6000);
  plane(world, V(12, 9, -1.7f), V(0, -1.5f, 0), V(0, 0, 4), 600);  // doorways: x is seen
  plane(world, V(-15, -9, -1.7f), V(0, 1.5f, 0), V(0, 0, 4), 600);
  // The truck, a 10 x 2.4 x 3.5 m box 3 m to the left of the car: front, back, side and roof.
  for (float x : {-5.f, 5.f}) plane(truck, V(x, 3, -1.2f), V(0, 2.4f, 0), V(0, 0, 3.5f), 2500);
  plane(truck, V(-5, 3, -1.2f), V(10, 0, 0), V(0, 0, 3.5f), 3000);
  plane(truck, V(-5, 3, 2.3f), V(10, 0, 0), V(0, 2.4f, 0), 2000);
  const SE3 ego =
      pcl_pwclo::makeSE3(pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3::UnitZ(), 0.01), pcl_pwclo::Vec3(1.0, 0.05, 0.0));
  const SE3 truck_motion = pcl_pwclo::makeSE3(pcl_pwclo::quatIdentity(), pcl_pwclo::Vec3(1.4, 0, 0));  // in the world
  // Scan j-1 at the origin, scan j at `ego`: the world's points and the truck's, the latter moved
  // by `truck_pose`, in the sensor's frame.
  auto scanAt = [&](const SE3& sensor, const SE3& truck_pose) {
    Cloud::Ptr out(new Cloud);
    const Eigen::Matrix4f world_to_local = pcl_pwclo::inverse(sensor).cast<float>();
    const Eigen::Matrix4f truck_to_local = (pcl_pwclo::inverse(sensor) * truck_pose).cast<float>();
    auto add = [&](const Eigen::Matrix4f& T, const V& p) {
      const Eigen::Vector4f q = T * p.homogeneous();
      out->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
    };
    for (const V& p : world) add(world_to_local, p);
    for (const V& p : truck) add(truck_to_local, p);
    return out;
  };
  const Cloud::Ptr target = scanAt(SE3::Identity(), SE3::Identity());
  const Cloud::Ptr source = scanAt(ego, truck_motion);
  const SE3 truth = ego;  // maps scan j into scan j-1
  // The masks: one point per source point, uniform weights, or the truck's zeroed.
  Mask uniform, zeroed;
  for (std::size_t i = 0; i < source->size(); ++i) {
    pcl::PointXYZI p;
    p.getVector3fMap() = (*source)[i].getVector3fMap();
    p.intensity = 1.0f / float(source->size());
    uniform.push_back(p);
    p.intensity = i < world.size() ? p.intensity : 0.0f;
    zeroed.push_back(p);
  }
  // Voxelised GICP is left out: on this sparse scene its 2 m voxels give 0.014-0.018 m either way
  // (test_geometric_alignment has the moving object for every residual).
  for (Refinement method : {Refinement::kPointToPlane, Refinement::kGICP}) {
    const std::string name = refinementName(method);
    RefinementOptions o = optionsFor(method);
    o.max_correspondence_m = 1.0;
    o.max_iterations = 30;
    // The weights alone: the robust kernel by itself already rejects most of the truck (measured
    // 0.0011 / 0.0004 m with uniform weights, point-to-plane / GICP).
    o.kernel = pcl_pwclo::geometric::RobustKernel::kNone;
    // This scene's planes are sampled sparsely (about 8 points per square metre, 2 cm noise): 10
    // neighbours (the default) make GICP's covariances noisy here (the truck zeroed: 0.0167 m), so
    // the test keeps the 20 it was measured with.
    o.neighbours = 20;
    PoseError e[2];
    int k = 0;
    for (const Mask* mask : {&uniform, &zeroed}) {
      MaskWeightedRefinement refine;
      refine.setOptions(o);
      refine.setSource(source);
      refine.setTarget(target);
      const std::vector<float> w = refine.maskWeights(*mask);
      std::size_t zero = 0;
      for (float x : w) zero += x == 0.0f ? 1 : 0;
      EXPECT_EQ(zero > 0, mask == &zeroed) << "the zeroed mask gives the truck's voxels weight 0";
      const auto r = refine.refine(perturbed(truth).cast<float>(), *mask);
      ASSERT_TRUE(r.valid);
      e[k] = poseError(r.transform.cast<double>(), truth);
      report(name + (mask == &zeroed ? " truck weighted 0" : " uniform weights"), e[k]);
      ++k;
    }
    // Measured (30 iterations, one 1 m pass, no robust kernel): uniform weights 0.178 m
    // (point-to-plane) and 0.0012 m (GICP, whose plane-to-plane terms the truck hardly pulls), the
    // truck zeroed 0.0041 and 0.0024 m: the half for point-to-plane, 0.01 m for both.
    if (method == Refinement::kPointToPlane)
      EXPECT_LT(e[1].t_m, 0.5 * e[0].t_m) << name << ": zeroing the truck must bring the result toward the truth";
    EXPECT_LT(e[1].t_m, 0.01) << name;
  }
}

// Several starts (refinement.h): a network that is far off (random weights) loses to a good guess,
// and a good network estimate wins against a guess far off; getRefinementStart() says which won.
TEST(Refinement, TheBetterStartWins) {
  const std::vector<SE3> poses = urbanWorld().lidarPoses();
  const SE3 truth = pcl_pwclo::relative(poses[1], poses[2]);
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  reg.setModelPath(smallModel());  // random weights: its estimate is not the motion
  reg.setInputSource(urbanScan(2));
  reg.setInputTarget(urbanScan(1));
  Cloud out;
  reg.align(out, perturbed(truth).cast<float>());  // the guess: 0.15 m and 0.5 deg off
  ASSERT_TRUE(reg.hasConverged());
  const PoseError from_guess = poseError(reg.getFinalTransformation().cast<double>(), truth);
  report("random network, good guess", from_guess);
  EXPECT_EQ(reg.getRefinementStart(), 1) << "the guess's start fits better";
  // The random network disagrees with the guess, so the guess-warped start (2) runs too.
  ASSERT_EQ(reg.getRefinementStartFitness().size(), 3u);
  EXPECT_LT(reg.getRefinementStartFitness()[1], reg.getRefinementStartFitness()[0]);
  EXPECT_LT(from_guess.t_m, consecutiveTolerance(Refinement::kGICP).t_m);
  // The network's start alone (RefinementOptions::Starts::kNetwork) stays off.
  RefinementOptions network_only = reg.getRefinementOptions();
  network_only.starts = RefinementOptions::Starts::kNetwork;
  reg.setRefinementOptions(network_only);
  reg.align(out, perturbed(truth).cast<float>());
  EXPECT_EQ(reg.getRefinementStart(), 0);
  EXPECT_GT(poseError(reg.getFinalTransformation().cast<double>(), truth).t_m, 10 * from_guess.t_m);
  // The shipped model against a guess 3 m off: the network's start wins.
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> shipped;
  shipped.setNumThreads(2);
  shipped.setInputSource(urbanScan(2));
  shipped.setInputTarget(urbanScan(1));
  shipped.align(out,
                (truth * pcl_pwclo::makeSE3(pcl_pwclo::quatIdentity(), pcl_pwclo::Vec3(3.0, 1.0, 0.0))).cast<float>());
  EXPECT_EQ(shipped.getRefinementStart(), 0);
  const PoseError from_network = poseError(shipped.getFinalTransformation().cast<double>(), truth);
  report("shipped network, guess 3 m off", from_network);
  EXPECT_LT(from_network.t_m, consecutiveTolerance(Refinement::kGICP).t_m);
}

// The guess-warped start (PWCLORegistration::setGuessWarpedStart): keyframes several metres apart,
// beyond the motions the network was trained on (5.46 m: its raw estimate is 4.65 m short), with a
// guess 2.6 m off (outside the refinement's 1 m coarse basin): without the third start neither
// start reaches the truth (measured 2.55 m off; a guess 1.6 m off still converges); with it, the
// network on the guess-warped source does (2.8 mm), in one more network run.
TEST(Refinement, TheGuessWarpedStartRecoversKeyframesBeyondTraining) {
  synth::WorldOptions wo;
  wo.preset = "urban";
  wo.frames = 8;
  wo.seed = 23;
  const synth::World world(wo);
  const std::vector<SE3> poses = world.lidarPoses();
  const SE3 truth = pcl_pwclo::relative(poses[0], poses[7]);
  std::printf("[ measured ] keyframe motion %.2f m\n", truth.topRightCorner<3, 1>().norm());
  const SE3 guess = truth * pcl_pwclo::makeSE3(pcl_pwclo::quatIdentity(), pcl_pwclo::Vec3(-2.5, 0.6, 0.0));
  PoseError e[2];
  for (int on = 0; on < 2; ++on) {
    PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
    reg.setNumThreads(2);
    reg.setGuessWarpedStart(on == 1);
    reg.setInputSource(toCloudXYZ(world.scan(7).scan));
    reg.setInputTarget(toCloudXYZ(world.scan(0).scan));
    Cloud out;
    reg.align(out, guess.cast<float>());
    ASSERT_TRUE(reg.hasConverged());
    e[on] = poseError(reg.getFinalTransformation().cast<double>(), truth);
    report(on ? "keyframes, guess-warped start" : "keyframes, two starts", e[on]);
    std::printf("[ measured ] start %d of %zu, network %.3f m off\n", reg.getRefinementStart(),
                reg.getRefinementStartFitness().size(),
                poseError(reg.getLevelTransformations()[0].cast<double>(), truth).t_m);
    EXPECT_EQ(reg.getNumIterations(), on ? 2 : 1) << "the second network run happens only with the option";
    EXPECT_EQ(reg.getRefinementStartFitness().size(), on ? 3u : 2u);
    if (on) EXPECT_EQ(reg.getRefinementStart(), 2) << "the guess-warped start fits best";
  }
  EXPECT_GT(e[0].t_m, 0.3) << "two starts: neither reaches the truth (else this test shows nothing)";
  EXPECT_LT(e[1].t_m, consecutiveTolerance(Refinement::kGICP).t_m);
  // Where the network and the guess agree there is no second run (consecutive scans, a close guess).
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  reg.setNumThreads(2);
  reg.setInputSource(urbanScan(2));
  reg.setInputTarget(urbanScan(1));
  Cloud out;
  reg.align(out,
            perturbed(pcl_pwclo::relative(urbanWorld().lidarPoses()[1], urbanWorld().lidarPoses()[2])).cast<float>());
  EXPECT_EQ(reg.getNumIterations(), 1);
  EXPECT_EQ(reg.getRefinementStartFitness().size(), 2u);
}

// With the refinement off the registration is the network alone, to the bit: the same numbers as
// the inference core itself gives, and as an object whose refinement was switched on and off.
TEST(Refinement, OffIsBitIdenticalToTheNetworkAlone) {
  const Cloud::Ptr source = urbanScan(2), target = urbanScan(1);
  RegistrationCore core;
  core.options().model_path = smallModel();
  core.options().preprocess.num_points = 0;
  core.setSource(pcl_pwclo::Scan(urbanWorld().scan(2).scan));
  core.setTarget(pcl_pwclo::Scan(urbanWorld().scan(1).scan));
  const Eigen::Matrix4f reference = core.align(SE3::Identity(), 1).final_transform.cast<float>();

  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> plain, toggled, refined;
  for (auto* reg : {&plain, &toggled, &refined}) {
    reg->setModelPath(smallModel());
    reg->setInputSource(source);
    reg->setInputTarget(target);
  }
  plain.setRefinement(Refinement::kNone);
  toggled.setRefinement(Refinement::kGICP, 5);
  toggled.setRefinement(Refinement::kNone, 5);
  refined.setRefinement(Refinement::kPointToPlane, 5);
  Cloud out;
  for (auto* reg : {&plain, &toggled, &refined}) reg->align(out);
  EXPECT_TRUE(plain.getFinalTransformation() == reference) << plain.getFinalTransformation() << "\n" << reference;
  EXPECT_TRUE(toggled.getFinalTransformation() == reference);
  EXPECT_EQ(plain.getRefinementIterations(), 0);
  // Refined: another final transform, the network's levels untouched.
  EXPECT_FALSE(refined.getFinalTransformation() == reference);
  EXPECT_GT(refined.getRefinementIterations(), 0);
  for (int l = 0; l < 4; ++l)
    EXPECT_TRUE(refined.getLevelTransformations()[l] == plain.getLevelTransformations()[l]) << l;
  EXPECT_TRUE(refined.getLevelTransformations()[0] == reference);
  // final = last increment * the network's estimate
  EXPECT_LT(
      (refined.getLastIncrementalTransformation() * reference - refined.getFinalTransformation()).cwiseAbs().maxCoeff(),
      1e-5);
}

// The registration refines with its own embedding mask: the same as the refinement run by hand on
// the network's estimate with getEmbeddingMask(), and not the same as with uniform weights. In
// odometry (swapSourceAndTarget) each cloud is downsampled once.
TEST(Refinement, TheRegistrationRefinesWithItsMaskAndPreparesEachCloudOnce) {
  for (Refinement method : {Refinement::kPointToPlane, Refinement::kGICP, Refinement::kVoxelGICP}) {
    const std::string name = refinementName(method);
    PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> network, odometry;
    network.setModelPath(smallModel());
    network.setRefinement(Refinement::kNone);
    odometry.setModelPath(smallModel());
    odometry.setRefinement(method, 10);
    MaskWeightedRefinement by_hand;
    by_hand.setOptions(odometry.getRefinementOptions());
    Cloud out;
    odometry.setInputTarget(urbanScan(0));
    EXPECT_EQ(odometry.getRefinementPrepareCount(), 0u) << "nothing is prepared before a refinement needs it";
    for (std::size_t j = 1; j < 3; ++j) {
      const Cloud::Ptr source = urbanScan(j), target = urbanScan(j - 1);
      odometry.setInputSource(source);
      odometry.align(out);
      network.setInputSource(source);
      network.setInputTarget(target);
      network.align(out);
      const Mask::Ptr mask = odometry.getEmbeddingMask();
      ASSERT_GT(mask->size(), 0u);
      by_hand.setSource(source);
      by_hand.setTarget(target);
      // The two starts: the network's estimate and align()'s guess (the identity here).
      const std::vector<Eigen::Matrix4f> guess{Eigen::Matrix4f::Identity()};
      const auto with_mask = by_hand.refine(network.getFinalTransformation(), *mask, guess);
      EXPECT_TRUE(with_mask.transform == odometry.getFinalTransformation()) << name << " pair " << j;
      EXPECT_EQ(with_mask.start, odometry.getRefinementStart()) << name << " pair " << j;
      const auto uniform = by_hand.refine(network.getFinalTransformation(), Mask(), guess);
      EXPECT_GT((uniform.transform - odometry.getFinalTransformation()).cwiseAbs().maxCoeff(), 1e-6)
          << name << " pair " << j << ": the mask's weights must change the answer";
      odometry.swapSourceAndTarget();
      EXPECT_EQ(odometry.getRefinementPrepareCount(), j + 1) << name << ": each scan downsampled once";
    }
  }
}

// The shipped model plus the refinement on consecutive generated scans: at least as close to the
// truth as the network alone.
TEST(Refinement, TheShippedModelPlusRefinementOnConsecutiveScans) {
  const std::vector<SE3> poses = urbanWorld().lidarPoses();
  for (std::size_t j = 1; j < 5; ++j) {
    const SE3 truth = pcl_pwclo::relative(poses[j - 1], poses[j]);
    PoseError e[4];
    int k = 0;
    for (Refinement method :
         {Refinement::kNone, Refinement::kPointToPlane, Refinement::kGICP, Refinement::kVoxelGICP}) {
      PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
      reg.setNumThreads(2);
      reg.setRefinement(method, 10);
      reg.setInputSource(urbanScan(j));
      reg.setInputTarget(urbanScan(j - 1));
      Cloud out;
      reg.align(out);
      ASSERT_TRUE(reg.hasConverged());
      e[k] = poseError(reg.getFinalTransformation().cast<double>(), truth);
      report("shipped model + " + refinementName(method) + " pair " + std::to_string(j), e[k]);
      ++k;
    }
    // The network alone measured 0.017-0.029 m, 0.060-0.191 deg; refined, the rotation error is
    // smaller on every pair (point-to-plane 0.014-0.070 deg, GICP 0.000-0.021 deg).
    const Refinement refined[] = {Refinement::kPointToPlane, Refinement::kGICP, Refinement::kVoxelGICP};
    for (int m = 1; m < 4; ++m) {
      EXPECT_LT(e[m].t_m, consecutiveTolerance(refined[m - 1]).t_m) << "pair " << j;
      EXPECT_LT(e[m].r_deg, consecutiveTolerance(refined[m - 1]).r_deg) << "pair " << j;
      EXPECT_LT(e[m].r_deg, e[0].r_deg) << "pair " << j;
    }
  }
}
