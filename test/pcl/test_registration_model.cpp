// PWCLORegistration with the shipped model: it recovers known transforms of a generated scan and
// real consecutive pairs of a generated sequence, and the inverse problem gives the inverse.
//
// The tolerances are the shipped model's measured accuracy, not wishes: docs/model-card.md
// ("Per-pair accuracy and the tests' tolerances") gives the per-pair error percentiles on the
// held-out test sequences (scripts/model-card-eval.sh) from which they come. Retraining the model
// means re-measuring them there and updating both places.
#include <gtest/gtest.h>

#include <pcl/common/transforms.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <utility>

#include "pcl_pwclo/dataset/kitti.h"
#include "pcl_pwclo/io/scan_io.h"
#include "pcl_pwclo/registration.h"
#include "pcl_pwclo/registration_core.h"
#include "pcl_pwclo/util/file_io.h"
#include "pcl_pwclo/util/geometry.h"
#include "pcl_pwclo/util/model_path.h"
#include "synth/world.h"
#include "synth_world.h"
#include "test_util.h"

using namespace pcl_pwclo;
using pcl_pwclo::SE3;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {
// docs/model-card.md, "Per-pair accuracy and the tests' tolerances".
constexpr double kTranslationTolM = 0.10;  // p95 on 07-09: 0.022-0.025 m; measured here <= 0.020 m
constexpr double kRotationTolDeg = 0.5;    // p95 on 07-09: 0.144-0.203 deg; measured here <= 0.122 deg

struct PoseError {
  double t_m, r_deg;
};
PoseError poseError(const SE3& estimate, const SE3& truth) {
  const SE3 e = pcl_pwclo::inverse(truth) * estimate;
  const double c = std::clamp((e.topLeftCorner<3, 3>().trace() - 1.0) / 2.0, -1.0, 1.0);
  return {e.topRightCorner<3, 1>().norm(), std::acos(c) * 180.0 / M_PI};
}

/// Prints a measured error, so that the tolerances can be re-measured when the model changes
/// (docs/model-card.md, "Per-pair accuracy and the tests' tolerances").
void report(const std::string& what, const PoseError& e) {
  std::printf("[ measured ] %-28s %.3f m  %.3f deg\n", what.c_str(), e.t_m, e.r_deg);
}

class RegistrationModel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new pcl_pwclo::test_util::TempDir;
    const std::string cmd = std::string(PWCLO_TOOLS_DIR) + "/pwclo_synth --out " + dir_->file("synth") +
                            " --frames 4 --preset urban --seed 11 --quiet";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  static void TearDownTestSuite() { delete dir_; }
  static Cloud::Ptr scan(int i) {
    return loadCloudXYZ(pcl_pwclo::kittiScanPath(dir_->file("synth"), "00", std::size_t(i)));
  }
  /// The shipped model with the registration's defaults (the refinement after the network), or the
  /// network alone.
  static SE3 align(const Cloud::Ptr& source, const Cloud::Ptr& target, bool network_alone = false,
                   double mount_yaw_deg = 0.0) {
    PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
    reg.setNumThreads(2);
    if (network_alone) reg.setRefinement(Refinement::kNone);
    reg.setMountYaw(mount_yaw_deg);
    reg.setInputSource(source);
    reg.setInputTarget(target);
    Cloud out;
    reg.align(out);
    EXPECT_TRUE(reg.hasConverged());
    return reg.getFinalTransformation().cast<double>();
  }
  /// Scans j and j - 1 as a sensor turned by `turn` on its mount sees them.
  static std::pair<Cloud::Ptr, Cloud::Ptr> turnedPair(int j, const SE3& turn) {
    Cloud::Ptr source(new Cloud), target(new Cloud);
    pcl::transformPointCloud(*scan(j), *source, Eigen::Matrix4f(turn.cast<float>()));
    pcl::transformPointCloud(*scan(j - 1), *target, Eigen::Matrix4f(turn.cast<float>()));
    return {source, target};
  }
  static pcl_pwclo::test_util::TempDir* dir_;
};
pcl_pwclo::test_util::TempDir* RegistrationModel::dir_ = nullptr;

Cloud::Ptr toCloud(const pcl_pwclo::Scan& scan, std::size_t keep_every = 1) {
  Cloud::Ptr c(new Cloud);
  for (Eigen::Index i = 0; i < scan.rows(); i += Eigen::Index(keep_every)) {
    c->push_back(pcl::PointXYZ(scan(i, 0), scan(i, 1), scan(i, 2)));
  }
  return c;
}

SE3 yawStep(double step_m, double yaw_deg) {
  return pcl_pwclo::makeSE3(pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3::UnitZ(), yaw_deg * M_PI / 180),
                            pcl_pwclo::Vec3(step_m, 0.0, 0.0));
}

/// A generated sequence that drives the given motions, one a frame (forward step, yaw): a KITTI
/// pose file of them (the generator follows its path and heading; height, pitch and roll come from
/// the road), the world that follows it, and its true relative poses.
struct DrivenWorld {
  std::unique_ptr<pcl_pwclo::synth::World> world;
  std::vector<SE3> truth;  // truth[j]: scan j into scan j - 1 (truth[0] unused)

  DrivenWorld(const std::string& dir, const std::string& preset, std::uint64_t seed,
              const std::vector<std::pair<double, double>>& motions) {
    const SE3 Tr = pcl_pwclo::kittiSequence00Calibration().Tr;
    std::vector<SE3> cam{SE3::Identity()};
    SE3 P = SE3::Identity();
    for (const auto& [step, yaw] : motions) {
      P = P * yawStep(step, yaw);
      cam.push_back(pcl_pwclo::lidarToCamera(P, Tr));
    }
    const std::string file = dir + "/" + preset + std::to_string(seed) + "_trajectory.txt";
    pcl_pwclo::writePosesKitti(file, cam);
    pcl_pwclo::synth::WorldOptions o = pcl_pwclo::test_util::worldOptions(preset, cam.size(), seed);
    o.trajectory_file = file;
    world = std::make_unique<pcl_pwclo::synth::World>(o);
    const std::vector<SE3> poses = world->lidarPoses();
    truth.push_back(SE3::Identity());
    for (std::size_t j = 1; j < poses.size(); ++j) truth.push_back(pcl_pwclo::inverse(poses[j - 1]) * poses[j]);
  }
  Cloud::Ptr scan(std::size_t j, std::size_t keep_every = 1) const { return toCloud(world->scan(j).scan, keep_every); }
};
}  // namespace

TEST_F(RegistrationModel, TheShippedModelIsFound) {
  EXPECT_FALSE(pcl_pwclo::defaultModelPath().empty());
}

// A scan and the same scan moved by T^-1: the network must find T (inside the training range of
// the paper's augmentation: forward motion up to ~2 m, yaw up to 4.5 degrees).
TEST_F(RegistrationModel, RecoversKnownTransformsOfAScan) {
  const Cloud::Ptr target = scan(0);
  const std::vector<SE3> truths = {
      pcl_pwclo::makeSE3(pcl_pwclo::quatIdentity(), pcl_pwclo::Vec3(0.8, 0.0, 0.0)),
      pcl_pwclo::makeSE3(pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3::UnitZ(), 2.0 * M_PI / 180),
                         pcl_pwclo::Vec3(1.2, 0.1, 0.0)),
      pcl_pwclo::makeSE3(pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3::UnitZ(), -3.0 * M_PI / 180),
                         pcl_pwclo::Vec3(0.5, -0.2, 0.02)),
  };
  for (const SE3& T : truths) {
    Cloud::Ptr source(new Cloud);
    pcl::transformPointCloud(*target, *source, Eigen::Matrix4f(pcl_pwclo::inverse(T).cast<float>()));
    const PoseError e = poseError(align(source, target), T);
    report("known transform", e);
    EXPECT_LT(e.t_m, kTranslationTolM) << "truth\n" << T;
    EXPECT_LT(e.r_deg, kRotationTolDeg) << "truth\n" << T;
    // and far better than not moving at all
    const double moved = T.block<3, 1>(0, 3).norm();
    EXPECT_LT(e.t_m, 0.5 * moved) << "truth\n" << T;
  }
}

// Consecutive scans of a generated sequence (real LiDAR resampling and moving objects): the
// ground-truth relative pose is recovered.
TEST_F(RegistrationModel, RecoversTheMotionOfConsecutiveScans) {
  const pcl_pwclo::KittiSequence seq(dir_->file("synth"), "00");
  for (int j = 1; j < 4; ++j) {
    const SE3 truth = seq.relativeLidar(std::size_t(j));
    const PoseError e = poseError(align(scan(j), scan(j - 1)), truth);
    report("consecutive pair " + std::to_string(j), e);
    EXPECT_LT(e.t_m, kTranslationTolM) << "pair " << j << " truth\n" << truth;
    EXPECT_LT(e.r_deg, kRotationTolDeg) << "pair " << j;
  }
}

// A guess whose rotation is a little off orthonormal (here 2e-5, as float poses multiplied up
// give) pre-warps the network as its proper rotation would: the result is not refused as
// improper (the guess is made proper first) and is the proper guess's to the float precision.
TEST_F(RegistrationModel, AGuessSlightlyOffOrthonormalIsMadeProper) {
  const SE3 truth = pcl_pwclo::KittiSequence(dir_->file("synth"), "00").relativeLidar(1);
  Eigen::Matrix4f proper = truth.cast<float>(), improper = proper;
  improper.topLeftCorner<3, 3>() *= 1.00002f;
  ASSERT_GT(pcl_pwclo::orthonormalityError(improper.cast<double>().topLeftCorner<3, 3>()), 1e-5);
  SE3 result[2];
  for (int k = 0; k < 2; ++k) {
    PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
    reg.setNumThreads(2);
    reg.setRefinement(Refinement::kNone);  // the guess pre-warps the network's source
    reg.setInputSource(scan(1));
    reg.setInputTarget(scan(0));
    Cloud out;
    reg.align(out, k == 0 ? proper : improper);
    ASSERT_TRUE(reg.hasConverged()) << (k == 0 ? "proper" : "improper") << " guess";
    result[k] = reg.getFinalTransformation().cast<double>();
  }
  const PoseError d = poseError(result[1], result[0]);
  report("improper guess against proper", d);
  EXPECT_LT(d.t_m, 1e-3);
  EXPECT_LT(d.r_deg, 0.01);
}

// A -> B then B -> A composes to about the identity. The motion is small (0.3 m, 1 degree) so that
// both it and its inverse lie inside the training range (the paper's augmentation moves PC1 by
// up to 1 m along the direction of travel, either way).
TEST_F(RegistrationModel, TheInverseProblemGivesTheInverse) {
  const SE3 T = pcl_pwclo::makeSE3(pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3::UnitZ(), M_PI / 180),
                                   pcl_pwclo::Vec3(0.3, 0.05, 0.0));
  const Cloud::Ptr a = scan(0);
  Cloud::Ptr b(new Cloud);
  pcl::transformPointCloud(*a, *b, Eigen::Matrix4f(pcl_pwclo::inverse(T).cast<float>()));
  const SE3 forward = align(b, a);   // ~T
  const SE3 backward = align(a, b);  // ~T^-1
  const PoseError loop = poseError(forward * backward, SE3::Identity());
  report("forward * backward", loop);
  report("backward vs T^-1", poseError(backward, pcl_pwclo::inverse(T)));
  EXPECT_LT(loop.t_m, 2 * kTranslationTolM) << "forward\n" << forward << "\nbackward\n" << backward;
  EXPECT_LT(loop.r_deg, 2 * kRotationTolDeg);
  EXPECT_LT(poseError(backward, pcl_pwclo::inverse(T)).t_m, kTranslationTolM);
}

// Mirror averaging (setMirrorAveraging): the result is the midpoint of the direct estimate and
// the estimate on the clouds mirrored by hand (pcl::transformPointCloud with diag(1, -1, 1)),
// brought back; each scan of an odometry loop is encoded twice (direct and mirrored), once.
TEST_F(RegistrationModel, MirrorAveragingIsTheMidpointOfTheDirectAndTheMirroredEstimates) {
  const Cloud::Ptr source = scan(2), target = scan(1);
  Eigen::Matrix4f M = Eigen::Matrix4f::Identity();
  M(1, 1) = -1.0f;
  Cloud::Ptr source_m(new Cloud), target_m(new Cloud);
  pcl::transformPointCloud(*source, *source_m, M);
  pcl::transformPointCloud(*target, *target_m, M);
  const SE3 direct = align(source, target, true);
  const SE3 mirrored = align(source_m, target_m, true);
  SE3 Md = SE3::Identity();
  Md(1, 1) = -1.0;
  const SE3 back = Md * mirrored * Md;
  // The reference midpoint, by Eigen's slerp at 1/2 and the mean translation.
  const Eigen::Quaterniond qa(Eigen::Matrix3d(direct.topLeftCorner<3, 3>())),
      qb(Eigen::Matrix3d(back.topLeftCorner<3, 3>()));
  SE3 expected = SE3::Identity();
  expected.topLeftCorner<3, 3>() = qa.slerp(0.5, qb).toRotationMatrix();
  expected.topRightCorner<3, 1>() = 0.5 * (direct.topRightCorner<3, 1>() + back.topRightCorner<3, 1>());

  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  reg.setNumThreads(2);
  reg.setRefinement(pcl_pwclo::Refinement::kNone);  // the network's own midpoint
  reg.setMirrorAveraging(true);
  EXPECT_TRUE(reg.getMirrorAveraging());
  reg.setInputSource(source);
  reg.setInputTarget(target);
  Cloud out;
  reg.align(out);
  ASSERT_TRUE(reg.hasConverged());
  const SE3 averaged = reg.getFinalTransformation().cast<double>();
  EXPECT_LT((averaged.topRightCorner<3, 1>() - expected.topRightCorner<3, 1>()).norm(), 1e-4) << averaged;
  // Entry by entry (the float result's rotation is orthonormal to ~1e-7, too coarse for an angle
  // by acos near 0): 1e-5 in a rotation entry is ~6e-4 deg.
  EXPECT_LT((averaged.topLeftCorner<3, 3>() - expected.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), 1e-5)
      << averaged << "\nexpected\n"
      << expected;
  // The two estimates differ by far more than the tolerances above (else the test shows nothing),
  // and the midpoint is within the accuracy tolerances.
  const PoseError apart = poseError(direct, back);
  report("direct vs mirrored, pair 2", apart);
  EXPECT_TRUE(apart.t_m > 1e-3 || apart.r_deg > 1e-2);
  const pcl_pwclo::KittiSequence seq(dir_->file("synth"), "00");
  const PoseError e = poseError(averaged, seq.relativeLidar(2));
  report("mirror-averaged pair 2", e);
  EXPECT_LT(e.t_m, kTranslationTolM);
  EXPECT_LT(e.r_deg, kRotationTolDeg);
  // The odometry loop: the next scan is encoded twice (direct and mirrored), the old source none.
  const std::size_t before = reg.getEncodeCount();
  reg.swapSourceAndTarget();
  reg.setInputSource(scan(3));
  reg.align(out);
  EXPECT_EQ(reg.getEncodeCount() - before, 2u);

  // MirrorPart::kRotation: the same rotation midpoint, the direct run's translation.
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> rot;
  rot.setNumThreads(2);
  rot.setRefinement(Refinement::kNone);
  rot.setMirrorAveraging(true, MirrorPart::kRotation);
  EXPECT_EQ(rot.getMirrorPart(), MirrorPart::kRotation);
  rot.setInputSource(source);
  rot.setInputTarget(target);
  rot.align(out);
  ASSERT_TRUE(rot.hasConverged());
  const SE3 rotation_only = rot.getFinalTransformation().cast<double>();
  EXPECT_LT((rotation_only.topRightCorner<3, 1>() - direct.topRightCorner<3, 1>()).norm(), 1e-5) << rotation_only;
  EXPECT_LT((rotation_only.topLeftCorner<3, 3>() - expected.topLeftCorner<3, 3>()).cwiseAbs().maxCoeff(), 1e-5)
      << rotation_only;
  EXPECT_GT((direct.topRightCorner<3, 1>() - expected.topRightCorner<3, 1>()).norm(), 1e-4);  // else it shows nothing
}

// A model that records the level ground cut (pwclo_swa --level-ground-cut stamps it) is run with
// it without being asked: on a road pitched by 2 deg the samples all lie 0.55 m or more above the
// road, while the shipped model (the paper's cut, level in the sensor frame) keeps the far road.
TEST_F(RegistrationModel, AModelTrainedWithTheLevelGroundCutIsRunWithIt) {
  const std::string level = dir_->file("level.pwclo");
  const std::string cmd = std::string(PWCLO_TOOLS_DIR) + "/pwclo_swa --model '" + pcl_pwclo::defaultModelPath() +
                          "' --bn-batches 0 --level-ground-cut --out '" + level + "' > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const double slope = std::tan(2.0 * M_PI / 180.0), road_z = -1.73;
  pcl_pwclo::Scan scan(2500 + 5000, 4);
  Eigen::Index row = 0;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 50; ++j) {  // the road, 1 m apart
      const double x = -24.5 + i, y = -24.5 + j;
      scan.row(row++) << float(x), float(y), float(slope * x + road_z), 0.5f;
    }
  for (int k = 0; k < 5000; ++k) {  // scenery 1-3 m above it
    const double x = -24.9 + 0.00996 * k, y = 20.0 * std::sin(0.37 * k);
    scan.row(row++) << float(x), float(y), float(slope * x + road_z + 1.0 + 2.0 * ((k * 7) % 100) / 100.0), 0.5f;
  }
  auto lowest = [&](const std::string& model) {  // the lowest sample's height above the road
    RegistrationCore core;
    core.options().model_path = model;
    core.options().preprocess.num_points = 0;  // the model's N
    core.setSource(scan);
    const pcl_pwclo::Points& s = core.sourceSamples();
    double h = 1e9;
    for (Eigen::Index i = 0; i < s.rows(); ++i) h = std::min(h, s(i, 2) - (slope * s(i, 0) + road_z));
    return h;
  };
  EXPECT_GE(lowest(level), 0.55 - 1e-4);
  EXPECT_LT(lowest(pcl_pwclo::defaultModelPath()), 0.01);
  // The getter says what is in effect: the model's cut although it was not asked for.
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> with_level, shipped;
  with_level.setModelPath(level);
  EXPECT_TRUE(with_level.getLevelGroundCut());
  EXPECT_FALSE(shipped.getLevelGroundCut());
  shipped.setLevelGroundCut(true);
  EXPECT_TRUE(shipped.getLevelGroundCut());
}

// Pitch, roll and height from the road (setGroundAlignment): on a shaken sequence (pwclo_synth
// --vibration 0.3: each frame's pitch and roll offset by N(0, 0.3 deg)) the tilt error of each pair
// falls to the road fit's precision (0.015-0.018 deg sd a pair on validation 06,
// docs/model-card.md), the height error to a few millimetres, while the translation along the road
// stays the network's and the yaw moves by less than the tilt correction's second order.
TEST_F(RegistrationModel, GroundAlignmentTakesPitchRollAndHeightFromTheRoad) {
  const std::string root = dir_->file("shaken");
  const std::string cmd = std::string(PWCLO_TOOLS_DIR) + "/pwclo_synth --out " + root +
                          " --frames 3 --preset urban --seed 12 --vibration 0.3 --quiet";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const pcl_pwclo::KittiSequence seq(root, "00");
  for (int j = 1; j < 3; ++j) {
    const Cloud::Ptr source = loadCloudXYZ(pcl_pwclo::kittiScanPath(root, "00", std::size_t(j)));
    const Cloud::Ptr target = loadCloudXYZ(pcl_pwclo::kittiScanPath(root, "00", std::size_t(j - 1)));
    SE3 estimate[2];
    for (int ground = 0; ground < 2; ++ground) {
      PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
      reg.setNumThreads(2);
      reg.setGroundAlignment(ground == 1);
      EXPECT_EQ(reg.getGroundAlignment(), ground == 1);
      reg.setInputSource(source);
      reg.setInputTarget(target);
      Cloud out;
      reg.align(out);
      ASSERT_TRUE(reg.hasConverged());
      EXPECT_EQ(reg.getGroundAligned(), ground == 1);
      estimate[ground] = reg.getFinalTransformation().cast<double>();
    }
    const SE3 truth = seq.relativeLidar(std::size_t(j));
    auto tiltErrorDeg = [&](const SE3& e) {  // the error's rotation about the sensor's x and y axes
      const pcl_pwclo::Vec3 r =
          pcl_pwclo::rotationVector(truth.topLeftCorner<3, 3>().transpose() * e.topLeftCorner<3, 3>());
      return std::hypot(r.x(), r.y()) * 180.0 / M_PI;
    };
    const pcl_pwclo::Vec3 true_tilt = pcl_pwclo::rotationVector(truth.topLeftCorner<3, 3>()) * 180.0 / M_PI;
    std::printf("[ measured ] pair %d: true tilt %.3f deg; tilt error network %.3f deg, with the road %.3f deg\n", j,
                std::hypot(true_tilt.x(), true_tilt.y()), tiltErrorDeg(estimate[0]), tiltErrorDeg(estimate[1]));
    EXPECT_LT(tiltErrorDeg(estimate[1]), 0.06) << "pair " << j;
    const pcl_pwclo::Vec3 dt = estimate[1].topRightCorner<3, 1>() - estimate[0].topRightCorner<3, 1>();
    EXPECT_LT(std::hypot(dt.x(), dt.y()), 0.005) << "pair " << j;  // the road is within 1 deg of level
    const double height_error = std::abs(estimate[1](2, 3) - truth(2, 3));
    std::printf("[ measured ] pair %d: height error network %.4f m, with the road %.4f m\n", j,
                std::abs(estimate[0](2, 3) - truth(2, 3)), height_error);
    EXPECT_LT(height_error, 0.003) << "pair " << j;  // the network alone: 0.0036 and 0.0058 m here
    const pcl_pwclo::Vec3 yaw0 = pcl_pwclo::rotationVector(estimate[0].topLeftCorner<3, 3>());
    const pcl_pwclo::Vec3 yaw1 = pcl_pwclo::rotationVector(estimate[1].topLeftCorner<3, 3>());
    EXPECT_LT(std::abs(yaw1.z() - yaw0.z()) * 180.0 / M_PI, 0.01) << "pair " << j;
  }
}

// pwclo_odometry --ground-alignment counts the pairs it aligned in NN_summary.txt, and warns when
// a road fit was refused: with the ground cut of a sensor 9 m up (--sensor-height 9: z < -8.45 m)
// no point lies under the cut, so no pair is aligned. The summary keeps every line however long
// the parameters line is (a model path of 300 characters, mirror averaging, a refinement).
// --mirror-average-rotation is named in the parameters and excludes --mirror-average. PWCLO-Net's
// guess is constant velocity (the refinement's second start), the identity with --refine none
// (pcl_pwclo::tools::defaultGuess).
TEST_F(RegistrationModel, TheOdometryToolCountsThePairsTheGroundAlignmentAligned) {
  const std::string long_dir = dir_->file(std::string(150, 'm') + "/" + std::string(150, 'n'));
  std::filesystem::create_directories(long_dir);
  const std::string model = long_dir + "/model.pwclo";
  std::filesystem::copy_file(pcl_pwclo::defaultModelPath(), model);
  auto run = [&](const std::string& args, std::string& summary, std::string& err) {
    const std::string out = dir_->file("odometry_out");
    std::filesystem::remove_all(out);
    const std::string cmd = std::string(PWCLO_TOOLS_DIR) + "/pwclo_odometry --method pwclo --model '" + model +
                            "' --dataset " + dir_->file("synth") + " --sequence 00 --threads 2 --quiet --out " + out +
                            " " + args + " > /dev/null 2> " + dir_->file("odometry_err.txt");
    const int rc = std::system(cmd.c_str());
    const std::string summary_path = out + "/00_summary.txt";
    summary = std::filesystem::exists(summary_path) ? pcl_pwclo::readFileBytes(summary_path) : "";
    err = pcl_pwclo::readFileBytes(dir_->file("odometry_err.txt"));
    return rc;
  };
  std::string summary, err;
  ASSERT_EQ(run("--ground-alignment --mirror-average --refine gicp", summary, err), 0) << err;
  EXPECT_NE(summary.find("pairs 3\n"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\npeak_rss_mib "), std::string::npos) << summary;
  EXPECT_NE(summary.find("\nguess constant-velocity\n"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\nground_aligned_pairs 3\nground_not_aligned_pairs 0\n"), std::string::npos) << summary;
  EXPECT_EQ(err.find("warning"), std::string::npos) << err;
  ASSERT_EQ(run("--refine none", summary, err), 0) << err;
  EXPECT_NE(summary.find("\nguess identity\n"), std::string::npos) << summary;

  ASSERT_EQ(run("--ground-alignment --sensor-height 9", summary, err), 0) << err;
  EXPECT_NE(summary.find("\nground_aligned_pairs 0\nground_not_aligned_pairs 3\n"), std::string::npos) << summary;
  EXPECT_NE(err.find("pwclo_odometry: warning: the ground alignment found no road plane in 3 of 3 pairs"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("no road plane in the"), std::string::npos) << err;  // the registration's PCL_WARN

  ASSERT_EQ(run("--mirror-average-rotation --guess constant-velocity", summary, err), 0) << err;
  EXPECT_NE(summary.find("\nguess constant-velocity\n"), std::string::npos) << summary;
  EXPECT_EQ(summary.find("ground_aligned_pairs"), std::string::npos) << summary;
  EXPECT_NE(summary.find("mirror averaging (the pair and its mirror image, midpoint of the rotation; the direct "
                         "translation)"),
            std::string::npos)
      << summary;
  EXPECT_NE(run("--mirror-average --mirror-average-rotation", summary, err), 0);
  EXPECT_NE(err.find("excludes"), std::string::npos) << err;
}

// Pairs that turn and move (consecutive scans of a generated urban street driven at 1.6-2.0 m and
// 2.5-3.5 deg a frame, both inside the training augmentation's range), the network alone
// (Refinement::kNone): the tolerances are about 2x the errors measured here (pair 1: 0.007 m /
// 0.146 deg, pair 2: 0.018 m / 0.124 deg, pair 3: 0.013 m / 0.052 deg), not the 4-5x of the
// model card's p95 over mostly straight driving above.
TEST_F(RegistrationModel, TheNetworkAloneRecoversPairsThatTurnAndMove) {
  const DrivenWorld w(dir_->path(), "urban", 21, {{1.6, 2.5}, {1.8, -3.0}, {2.0, 3.5}});
  for (std::size_t j = 1; j < 4; ++j) {
    const SE3& truth = w.truth[j];
    const PoseError moved = poseError(SE3::Identity(), truth);
    ASSERT_GT(moved.t_m, 1.5) << j;
    ASSERT_GT(moved.r_deg, 2.0) << j;
    const PoseError e = poseError(align(w.scan(j), w.scan(j - 1), true), truth);
    report("turning pair " + std::to_string(j), e);
    EXPECT_LT(e.t_m, 0.04) << "pair " << j << " truth\n" << truth;
    EXPECT_LT(e.r_deg, 0.3) << "pair " << j << " truth\n" << truth;
  }
}

// Sparse clouds: every k-th point of a pair of the urban sequence, 3k-16k points in all, so that
// after the ground cut and the crop fewer than the model's 4096 valid points are left in the
// sparsest and the samples are topped up with replacement (a warning). The network alone (pair 2:
// 1.07 m, 0.16 deg). Measured today: 3,018 points (topped up) 0.022 m / 0.060 deg, 8,191 (topped
// up) 0.009 m / 0.048 deg, 16,381 0.020 m / 0.096 deg, as good as the full cloud (0.02 m): the
// tolerances are about 2x the worst.
TEST_F(RegistrationModel, SparseCloudsAreRegisteredThroughTheWithReplacementPath) {
  const pcl_pwclo::KittiSequence seq(dir_->file("synth"), "00");
  const SE3 truth = seq.relativeLidar(2);
  const Cloud::Ptr full_source = scan(2), full_target = scan(1);
  for (const std::size_t total : {3000u, 8000u, 16000u}) {
    const std::size_t every = full_source->size() / total;
    Cloud::Ptr source(new Cloud), target(new Cloud);
    for (std::size_t i = 0; i < full_source->size(); i += every) source->push_back((*full_source)[i]);
    for (std::size_t i = 0; i < full_target->size(); i += every) target->push_back((*full_target)[i]);
    pcl_pwclo::test_util::WarningCapture warnings;
    const PoseError e = poseError(align(source, target, true), truth);
    bool topped_up = false;
    for (const std::string& m : warnings.messages) topped_up |= m.find("with replacement") != std::string::npos;
    report("sparse " + std::to_string(source->size()) + (topped_up ? " (with replacement)" : ""), e);
    if (total == 3000) EXPECT_TRUE(topped_up) << "the sparsest pair must take the with-replacement path";
    EXPECT_LT(e.t_m, 0.05) << source->size() << " points";
    EXPECT_LT(e.r_deg, 0.2) << source->size() << " points";
  }
}

// A sensor mounted with its x axis backwards: both clouds turned 180 deg about z, the truth
// accordingly (R T R^-1), so that the car drives along -x. The network alone and the default
// (the refinement after it). Measured today, pairs 1-3: the network 0.016-0.018 m / 0.09-0.12 deg
// (as on the forward-mounted clouds: the model does not depend on the heading), the default
// 0.000-0.002 m / 0.010-0.022 deg. The tolerances are about 2x the network's worst, for both: the
// refinement is being tuned (0.006-0.019 m on the fast pairs below between two of its versions),
// and must never end farther off than the network's tolerance.
TEST_F(RegistrationModel, ASensorMountedBackwards) {
  const pcl_pwclo::KittiSequence seq(dir_->file("synth"), "00");
  const SE3 flip =
      pcl_pwclo::makeSE3(pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3::UnitZ(), M_PI), pcl_pwclo::Vec3::Zero());
  for (int j = 1; j < 4; ++j) {
    const SE3 truth = flip * seq.relativeLidar(std::size_t(j)) * pcl_pwclo::inverse(flip);
    const auto [source, target] = turnedPair(j, flip);
    const PoseError net = poseError(align(source, target, true), truth);
    const PoseError refined = poseError(align(source, target), truth);
    report("backwards pair " + std::to_string(j) + ", network", net);
    report("backwards pair " + std::to_string(j) + ", default", refined);
    EXPECT_LT(net.t_m, 0.04) << "pair " << j;
    EXPECT_LT(net.r_deg, 0.25) << "pair " << j;
    EXPECT_LT(refined.t_m, 0.04) << "pair " << j;
    EXPECT_LT(refined.r_deg, 0.25) << "pair " << j;
  }
}

// A sensor mounted sideways (x to the left: the scans turned by -90 deg about z): the network
// alone, trained with x forward, misjudges the motion; told the mount (setMountYaw(90)) it sees
// the scans in the travel frame and its estimate, in the sensor frame, is as good as on the
// forward scans (RecoversTheMotionOfConsecutiveScans' tolerances, measured below).
TEST_F(RegistrationModel, ASensorMountedSidewaysIsToldItsMountYaw) {
  const pcl_pwclo::KittiSequence seq(dir_->file("synth"), "00");
  const SE3 sideways =
      pcl_pwclo::makeSE3(pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3::UnitZ(), -M_PI / 2), pcl_pwclo::Vec3::Zero());
  double untold_worst = 0.0;
  for (int j = 1; j < 4; ++j) {
    const SE3 truth = sideways * seq.relativeLidar(std::size_t(j)) * pcl_pwclo::inverse(sideways);
    const auto [source, target] = turnedPair(j, sideways);
    const PoseError untold = poseError(align(source, target, true), truth);
    const PoseError told = poseError(align(source, target, true, 90.0), truth);
    const PoseError forward = poseError(align(scan(j), scan(j - 1), true), seq.relativeLidar(std::size_t(j)));
    report("sideways pair " + std::to_string(j) + ", no mount", untold);
    report("sideways pair " + std::to_string(j) + ", mount 90", told);
    report("forward pair " + std::to_string(j), forward);
    EXPECT_LT(told.t_m, kTranslationTolM) << "pair " << j;
    EXPECT_LT(told.r_deg, kRotationTolDeg) << "pair " << j;
    // The turn into the travel frame and back is exact up to the sampling of the turned cloud.
    EXPECT_NEAR(told.t_m, forward.t_m, 0.01) << "pair " << j;
    untold_worst = std::max(untold_worst, untold.t_m);
  }
  EXPECT_GT(untold_worst, 0.05) << "without the mount the sideways pairs are worse (else this test shows nothing)";
  PWCLORegistration<pcl::PointXYZ, pcl::PointXYZ> reg;
  EXPECT_THROW(reg.setMountYaw(400.0), pcl_pwclo::Error);
  EXPECT_THROW(reg.setMountYaw(std::nan("")), pcl_pwclo::Error);
  EXPECT_EQ(reg.getMountYaw(), 0.0);
}

// Fast motion: a highway driven at 2.5 and 3.0 m a frame (90 and 108 km/h), beyond the training
// augmentation's ~2 m. The network alone and the default. Measured today: the network 0.018 and
// 0.028 m / 0.038 and 0.034 deg, the default 0.005-0.019 m / 0.000-0.015 deg (two versions of the
// refinement). The tolerances are about 2x the network's worst, for both (as above).
TEST_F(RegistrationModel, FastMotion) {
  const DrivenWorld w(dir_->path(), "highway", 22, {{2.5, 0.3}, {3.0, -0.5}});
  for (std::size_t j = 1; j < 3; ++j) {
    const SE3& truth = w.truth[j];
    ASSERT_GT(poseError(SE3::Identity(), truth).t_m, 1.2) << j;
    const PoseError net = poseError(align(w.scan(j), w.scan(j - 1), true), truth);
    const PoseError refined = poseError(align(w.scan(j), w.scan(j - 1)), truth);
    report("fast pair " + std::to_string(j) + ", network", net);
    report("fast pair " + std::to_string(j) + ", default", refined);
    EXPECT_LT(net.t_m, 0.06) << "pair " << j;
    EXPECT_LT(net.r_deg, 0.08) << "pair " << j;
    EXPECT_LT(refined.t_m, 0.06) << "pair " << j;
    EXPECT_LT(refined.r_deg, 0.08) << "pair " << j;
  }
}
