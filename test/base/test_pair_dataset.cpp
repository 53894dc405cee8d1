// Training pairs and the worker-thread loader: ground truth direction, determinism, resume, shards.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

#include "pcl_pwclo/dataset/labels.h"
#include "pcl_pwclo/dataset/pair_loader.h"
#include "pcl_pwclo/metrics/input.h"
#include "test_util.h"
#include "world_dataset.h"

using namespace pcl_pwclo;

namespace {
// 3,000 uniform random points in the box [x0, x1] x [y0, y1] x [z0, z1].
Points randomWorld(std::uint64_t seed, double x0, double x1, double y0, double y1, double z0, double z1) {
  Rng rng(seed);
  Points world(3000, 3);
  for (Eigen::Index i = 0; i < world.rows(); ++i)
    world.row(i) << float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)), float(rng.uniform(z0, z1));
  return world;
}

// The largest distance from a point of `points` to its nearest point of `cloud` (brute force).
double farthestFromCloud(const Points& points, const Points& cloud) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    worst = std::max(worst, double((cloud.rowwise() - points.row(i)).rowwise().norm().minCoeff()));
  return worst;
}

// A tiny KITTI-layout dataset: random points of a static world seen from a moving sensor.
void writeTinyDataset(const std::string& root, const std::string& seq, std::size_t frames, bool with_gt = true) {
  const Points world = randomWorld(4, -25, 40, -25, 25, -1.0, 4);
  std::vector<SE3> lidar{SE3::Identity()};
  for (std::size_t j = 1; j < frames; ++j)
    lidar.push_back(lidar.back() * makeSE3(quatFromAxisAngle(Vec3::UnitZ(), 0.02), Vec3(1.0, 0.0, 0.0)));
  pcl_pwclo::test_util::writeWorldDataset(root, seq, world, lidar, with_gt);
}

PreprocessOptions small() {
  PreprocessOptions o;
  o.num_points = 256;
  return o;
}

// An augmentation that neither tilts, turns nor shifts PC1 (what a test turns on comes on top).
AugmentationOptions stillAugmentation() {
  AugmentationOptions a;
  a.pitch_sigma = a.yaw_sigma = a.roll_sigma = 0.0;
  a.tx_sigma_m = a.ty_sigma_m = a.tz_sigma_m = 0.0;
  return a;
}

bool samePair(const PairSample& a, const PairSample& b) {
  return a.frame == b.frame && a.sequence == b.sequence && (a.pc1.array() == b.pc1.array()).all() &&
         (a.pc2.array() == b.pc2.array()).all() && a.T_gt == b.T_gt;
}
}  // namespace

TEST(SequenceList, Parses) {
  EXPECT_EQ(parseSequenceList("00-03,07"), (std::vector<std::string>{"00", "01", "02", "03", "07"}));
  EXPECT_EQ(parseSequenceList("08, 09"), (std::vector<std::string>{"08", "09"}));
  EXPECT_PWCLO_ERROR(parseSequenceList("05-02"), "runs backwards");
  EXPECT_PWCLO_ERROR(parseSequenceList("07,,08"), "empty item");
}

TEST(PairDatasetTest, PairsAndGroundTruthDirection) {
  pcl_pwclo::test_util::TempDir dir;
  writeTinyDataset(dir.path(), "00", 4);
  writeTinyDataset(dir.path(), "01", 3);
  PairDataset ds(dir.path(), {"00", "01"}, small());
  ASSERT_EQ(ds.size(), 7u);  // every frame, frame 0 as the identity pair
  EXPECT_EQ(ds.locate(5), (std::pair<std::size_t, std::size_t>(1, 1)));
  Rng rng(1);
  const PairSample p0 = ds.get(0, rng, false);
  EXPECT_NEAR((p0.T_gt - SE3::Identity()).norm(), 0.0, 1e-12);
  const PairSample p = ds.get(2, rng, false);
  EXPECT_EQ(p.pc1.rows(), 256);
  // T_gt maps scan j into scan j-1: the sensor moved 1 m forward and turned 0.02 rad left.
  EXPECT_NEAR(p.t_gt.x(), 1.0, 1e-6);
  EXPECT_NEAR(p.t_gt.y(), 0.0, 1e-6);
  EXPECT_NEAR(p.q_gt[3], std::sin(0.01), 1e-6);
  EXPECT_GE(p.q_gt[0], 0.0);
  EXPECT_NEAR((makeSE3(p.q_gt, p.t_gt) - p.T_gt).norm(), 0.0, 1e-9);
}

TEST(PairDatasetTest, AugmentationMovesPC1AndKeepsTheGroundTruthConsistent) {
  pcl_pwclo::test_util::TempDir dir;
  writeTinyDataset(dir.path(), "00", 3);
  PairDataset ds(dir.path(), {"00"}, small());
  Rng a(7), b(7);
  const PairSample plain = ds.get(1, a, false);
  const PairSample aug = ds.get(1, b, true);
  // Same sampling draws, then T_aug: aug.pc1 = T_aug plain.pc1 and T_gt' = T_gt T_aug^-1, so
  // T_gt' aug.pc1 == T_gt plain.pc1.
  Points x = plain.pc1, y = aug.pc1;
  transformPoints(x, plain.T_gt);
  transformPoints(y, aug.T_gt);
  EXPECT_LT((x - y).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_GT((plain.pc1 - aug.pc1).cwiseAbs().maxCoeff(), 1e-3);
}

// --augment-before-crop: T_aug moves the raw scan 1, then it is cropped and cut in its own frame,
// as in a real motion: every point of PC1 passes the crop and the ground cut (the paper's order
// moves PC1 after them, so its cut plane tilts and some points fall below it), and T_gt still
// carries each point of PC1 onto a point of scan j-1 (a static world: exactly).
TEST(PairDatasetTest, AugmentationBeforeTheCropCutsPC1InItsOwnFrame) {
  pcl_pwclo::test_util::TempDir dir;
  const Points world = randomWorld(9, -35, 45, -35, 35, -1.8, 4);
  std::vector<SE3> lidar{SE3::Identity()};
  for (int j = 1; j < 3; ++j) lidar.push_back(lidar.back() * makeSE3(Mat3(Mat3::Identity()), Vec3(1.0, 0.0, 0.0)));
  pcl_pwclo::test_util::writeWorldDataset(dir.path(), "00", world, lidar);
  const PreprocessOptions pre = small();
  // Large tilts so that the cut plane's tilt shows within a few hundred points.
  AugmentationOptions big;
  big.pitch_sigma = big.roll_sigma = 0.05;
  big.pitch_clip = big.roll_clip = 0.1;
  AugmentationOptions early = big;
  early.before_crop = true;
  const PairDataset paper(dir.path(), {"00"}, pre, big), ours(dir.path(), {"00"}, pre, early);
  const Points scan0 = KittiSequence(dir.path(), "00").scan(0).leftCols<3>();
  int paper_below = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Rng r1(seed), r2(seed);
    const PairSample p = paper.get(1, r1, true), q = ours.get(1, r2, true);
    EXPECT_GT((q.T_gt - p.T_gt).norm(), 1e-6);  // moved: not the identity augmentation
    for (Eigen::Index i = 0; i < p.pc1.rows(); ++i) paper_below += p.pc1(i, 2) < pre.ground_z_m;
    for (Eigen::Index i = 0; i < q.pc1.rows(); ++i) {
      EXPECT_GE(q.pc1(i, 2), pre.ground_z_m);
      EXPECT_LT(std::abs(q.pc1(i, 0)), pre.crop_x_m);
      EXPECT_LT(std::abs(q.pc1(i, 1)), pre.crop_y_m);
    }
    Points mapped = q.pc1;
    transformPoints(mapped, q.T_gt);
    EXPECT_LT(farthestFromCloud(mapped, scan0), 1e-4) << "seed " << seed;
  }
  EXPECT_GT(paper_below, 0);  // the paper's order leaves points of PC1 below its own cut
}

// --no-attitude-augmentation: T_aug turns about the vertical axis only (no pitch, no roll).
TEST(PairDatasetTest, NoAttitudeAugmentationKeepsTheVertical) {
  AugmentationOptions o;
  o.pitch_sigma = o.roll_sigma = 0.0;
  Rng rng(3);
  double yaw_sum = 0.0;
  for (int i = 0; i < 20; ++i) {
    const SE3 T = sampleAugmentation(o, rng);
    EXPECT_NEAR((T.topLeftCorner<3, 3>() * Vec3::UnitZ() - Vec3::UnitZ()).norm(), 0.0, 1e-12);
    yaw_sum += std::abs(std::atan2(T(1, 0), T(0, 0)));
  }
  EXPECT_GT(yaw_sum, 0.01);  // the yaw is still drawn
}

// --mirror-augmentation: a mirrored pair is the unmirrored one's clouds with y -> -y (the same
// sampling draws) and a ground truth that carries the mirrored PC1 onto the mirrored scan j-1 (a
// static world: exactly), turning right where the sensor turned left and moving to the other side;
// about half the pairs are mirrored.
TEST(PairDatasetTest, MirrorAugmentationMirrorsBothCloudsAndTheGroundTruth) {
  pcl_pwclo::test_util::TempDir dir;
  const Points world = randomWorld(11, -25, 40, -25, 25, -1.0, 4);
  const double yaw = 0.03;
  std::vector<SE3> lidar{SE3::Identity()};
  for (int j = 1; j < 3; ++j)
    lidar.push_back(lidar.back() * makeSE3(quatFromAxisAngle(Vec3::UnitZ(), yaw), Vec3(1.0, 0.4, 0.0)));
  pcl_pwclo::test_util::writeWorldDataset(dir.path(), "00", world, lidar);
  const AugmentationOptions still = stillAugmentation();  // only the mirror
  AugmentationOptions mirrored = still;
  mirrored.mirror = true;
  const PairDataset plain(dir.path(), {"00"}, small(), still), ours(dir.path(), {"00"}, small(), mirrored);
  const Points mirrored_scan0 = mirroredY(KittiSequence(dir.path(), "00").scan(0).leftCols<3>());
  int mirrored_count = 0;
  const int draws = 200;
  for (int seed = 1; seed <= draws; ++seed) {
    Rng r1(seed), r2(seed);
    const PairSample p = plain.get(1, r1, true), q = ours.get(1, r2, true);
    EXPECT_NEAR(p.q_gt[3], std::sin(yaw / 2), 1e-9);
    if (q.q_gt[3] > 0.0) {  // not mirrored: the same pair
      EXPECT_TRUE(samePair(p, q)) << "seed " << seed;
      continue;
    }
    ++mirrored_count;
    EXPECT_NEAR(q.q_gt[3], -std::sin(yaw / 2), 1e-9);  // turns right
    EXPECT_NEAR(q.t_gt.x(), p.t_gt.x(), 1e-9);
    EXPECT_NEAR(q.t_gt.y(), -p.t_gt.y(), 1e-9);  // moves to the other side
    EXPECT_NEAR(std::abs(q.T_gt.topLeftCorner<3, 3>().determinant() - 1.0), 0.0, 1e-12);
    EXPECT_TRUE((q.pc1.col(0).array() == p.pc1.col(0).array()).all());
    EXPECT_TRUE((q.pc1.col(1).array() == -p.pc1.col(1).array()).all());
    EXPECT_TRUE((q.pc2.col(1).array() == -p.pc2.col(1).array()).all());
    if (mirrored_count > 2) continue;  // the geometry below for a few pairs: O(N x scan)
    Points mapped = q.pc1;
    transformPoints(mapped, q.T_gt);
    EXPECT_LT(farthestFromCloud(mapped, mirrored_scan0), 1e-4) << "seed " << seed;
  }
  // Binomial(200, 1/2): 100 +- 7 (one sigma); 70..130 is over 4 sigma.
  EXPECT_GT(mirrored_count, 70);
  EXPECT_LT(mirrored_count, 130);
  // Not in validation (augment = false).
  Rng r(1);
  EXPECT_GT(ours.get(1, r, false).q_gt[3], 0.0);
}

// --mount-yaw-augmentation: a turned pair is the pair of a sensor turned about z by some psi: its
// ground truth keeps the rotation (a yaw commutes with the turn) and turns the translation by psi,
// and it carries the turned PC1 onto the turned scan j-1 (a static world: exactly); psi covers the
// circle; validation pairs are not turned.
TEST(PairDatasetTest, MountYawAugmentationTurnsBothCloudsAndTheGroundTruth) {
  pcl_pwclo::test_util::TempDir dir;
  const Points world = randomWorld(12, -25, 40, -25, 25, -1.0, 4);
  const double yaw = 0.03;
  const Vec3 step(1.0, 0.4, 0.0);
  std::vector<SE3> lidar{SE3::Identity()};
  for (int j = 1; j < 3; ++j) lidar.push_back(lidar.back() * makeSE3(quatFromAxisAngle(Vec3::UnitZ(), yaw), step));
  pcl_pwclo::test_util::writeWorldDataset(dir.path(), "00", world, lidar);
  AugmentationOptions turned = stillAugmentation();  // only the mount's yaw
  turned.mount_yaw = true;
  const PairDataset ours(dir.path(), {"00"}, small(), turned);
  const Points scan0 = KittiSequence(dir.path(), "00").scan(0).leftCols<3>();
  int quadrants[4] = {0, 0, 0, 0};
  for (int seed = 1; seed <= 60; ++seed) {
    Rng rng(seed);
    const PairSample q = ours.get(1, rng, true);
    EXPECT_NEAR(q.q_gt[0], std::cos(yaw / 2), 1e-9) << "seed " << seed;
    EXPECT_NEAR(q.q_gt[3], std::sin(yaw / 2), 1e-9) << "seed " << seed;
    EXPECT_NEAR(q.t_gt.head<2>().norm(), step.head<2>().norm(), 1e-9);
    EXPECT_NEAR(q.t_gt.z(), 0.0, 1e-9);
    const double psi = std::atan2(q.t_gt.y(), q.t_gt.x()) - std::atan2(step.y(), step.x());
    ++quadrants[int(std::floor((std::remainder(psi, 2 * M_PI) + M_PI) / (M_PI / 2))) % 4];
    if (seed > 3) continue;  // the geometry below for a few pairs: O(N x scan)
    Points mapped = q.pc1, turned_scan0 = scan0;
    transformPoints(mapped, q.T_gt);
    transformPoints(turned_scan0, makeSE3(quatFromAxisAngle(Vec3::UnitZ(), psi), Vec3::Zero()));
    EXPECT_LT(farthestFromCloud(mapped, turned_scan0), 1e-4) << "seed " << seed;
    EXPECT_GT(farthestFromCloud(mapped, scan0), 0.1) << "seed " << seed << ": the clouds are turned";
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(quadrants[k], 4) << "quadrant " << k;  // 15 each expected
  Rng r(1);
  EXPECT_NEAR(ours.get(1, r, false).t_gt.y(), step.y(), 1e-9);  // not in validation
}

// --max-frame-gap: a pair is scan j with scan j - g, g in 1..G, each about equally often; its ground
// truth is the motion over the g frames and carries PC1 onto scan j - g (a static world: exactly);
// frame 0 and validation pairs are unchanged.
TEST(PairDatasetTest, FrameGapsPairScansFartherApart) {
  pcl_pwclo::test_util::TempDir dir;
  const Points world = randomWorld(13, -25, 40, -25, 25, -1.0, 4);
  const Vec3 step(1.0, 0.0, 0.0);
  std::vector<SE3> lidar{SE3::Identity()};
  for (int j = 1; j < 8; ++j) lidar.push_back(lidar.back() * makeSE3(Quat(1, 0, 0, 0), step));
  pcl_pwclo::test_util::writeWorldDataset(dir.path(), "00", world, lidar);
  AugmentationOptions gaps = stillAugmentation();  // only the gap
  gaps.max_frame_gap = 4;
  const PairDataset ours(dir.path(), {"00"}, small(), gaps);
  const KittiSequence seq(dir.path(), "00");
  int count[5] = {0, 0, 0, 0, 0};
  for (int seed = 1; seed <= 80; ++seed) {
    Rng rng(seed);
    const PairSample q = ours.get(6, rng, true);
    const double g = q.t_gt.x() / step.x();
    ASSERT_NEAR(g, std::round(g), 1e-6) << "seed " << seed;
    const int gap = int(std::round(g));
    ASSERT_GE(gap, 1);
    ASSERT_LE(gap, 4);
    ++count[gap];
    EXPECT_NEAR(q.t_gt.tail<2>().norm(), 0.0, 1e-9);
    if (seed > 4) continue;  // the geometry below for a few pairs: O(N x scan)
    Points mapped = q.pc1;
    transformPoints(mapped, q.T_gt);
    EXPECT_LT(farthestFromCloud(mapped, seq.scan(6 - gap).leftCols<3>()), 1e-4) << "seed " << seed;
  }
  for (int gap = 1; gap <= 4; ++gap) EXPECT_GT(count[gap], 8) << "gap " << gap;  // 20 each expected
  Rng r0(1), r1(1);
  EXPECT_TRUE(ours.get(0, r0, true).T_gt.isApprox(SE3::Identity(), 1e-12));  // frame 0: the identity pair
  EXPECT_NEAR(ours.get(6, r1, false).t_gt.x(), step.x(), 1e-9);              // not in validation
}

TEST(PairDatasetTest, BadSplits) {
  pcl_pwclo::test_util::TempDir dir;
  writeTinyDataset(dir.path(), "00", 3);
  writeTinyDataset(dir.path(), "11", 3, /*with_gt=*/false);
  EXPECT_PWCLO_ERROR(PairDataset(dir.path(), {}, small()), "the split has no sequence");
  EXPECT_PWCLO_ERROR(PairDataset(dir.path(), {"00", "11"}, small()), "sequence 11 has no ground truth");
  EXPECT_PWCLO_ERROR(PairDataset(dir.path(), {"05"}, small()), "no such folder");
}

// Labels of a KITTI-layout sequence as pwclo_synth writes them: here every point with x > 10 m in
// the scan's own frame is "moving object 0", every other one static, so a test can tell the label
// of a sampled point from its coordinates alone.
void writeLabelsByX(const std::string& root, const std::string& seq, std::size_t frames) {
  const KittiSequence s(root, seq);
  for (std::size_t j = 0; j < frames; ++j) {
    const Scan scan = s.scan(j);
    std::vector<std::uint32_t> labels(std::size_t(scan.rows()));
    for (Eigen::Index i = 0; i < scan.rows(); ++i) labels[std::size_t(i)] = scan(i, 0) > 10.0f ? kLabelMovingFirst : 0u;
    writeLabels(labelPath(root, seq, j), labels);
  }
}

TEST(PairDatasetTest, MotionLabelsFollowTheSampledPoints) {
  pcl_pwclo::test_util::TempDir dir;
  writeTinyDataset(dir.path(), "00", 3);
  writeLabelsByX(dir.path(), "00", 3);
  PairDataset ds(dir.path(), {"00"}, small());
  Rng a(3), b(3);
  EXPECT_TRUE(ds.get(2, a, false).moving1.empty());  // off by default
  ds.loadMotionLabels(true);
  const PairSample p = ds.get(2, b, false);
  ASSERT_EQ(p.moving1.size(), 256u);
  std::size_t moving = 0;
  for (Eigen::Index i = 0; i < p.pc1.rows(); ++i) {
    EXPECT_EQ(p.moving1[std::size_t(i)], p.pc1(i, 0) > 10.0f ? 1.0f : 0.0f) << i;
    moving += p.moving1[std::size_t(i)] > 0.5f;
  }
  EXPECT_GT(moving, 50u);  // the world spans x in [-25, 40]: both classes are well represented
  EXPECT_LT(moving, 206u);
  // The labels change nothing else: the same draws give the same points.
  Rng c(3);
  ds.loadMotionLabels(false);
  EXPECT_TRUE((ds.get(2, c, false).pc1.array() == p.pc1.array()).all());
}

TEST(PairDatasetTest, MissingMotionLabelsNameTheFile) {
  pcl_pwclo::test_util::TempDir dir;
  writeTinyDataset(dir.path(), "00", 3);
  PairDataset ds(dir.path(), {"00"}, small());
  ds.loadMotionLabels(true);
  Rng rng(1);
  EXPECT_PWCLO_ERROR(ds.get(1, rng, false), "labels/000001.label");
}

TEST(PairLoaderTest, DeterministicWhateverTheWorkerCountAndResumesExactly) {
  pcl_pwclo::test_util::TempDir dir;
  writeTinyDataset(dir.path(), "00", 9);
  PairDataset ds(dir.path(), {"00"}, small());
  PairLoaderOptions o;
  o.batch_size = 2;
  o.seed = 5;
  o.workers = 1;
  std::vector<std::vector<PairSample>> ref;
  {
    PairLoader loader(ds, o);
    EXPECT_EQ(loader.batchesPerEpoch(), 4u);  // 9 pairs, last partial batch dropped
    for (int i = 0; i < 10; ++i) ref.push_back(loader.next());
    EXPECT_EQ(loader.epoch(), 2u);
    EXPECT_EQ(loader.batchInEpoch(), 2u);
  }
  o.workers = 3;
  PairLoader many(ds, o);
  for (int i = 0; i < 10; ++i) {
    const auto b = many.next();
    ASSERT_EQ(b.size(), 2u);
    for (int k = 0; k < 2; ++k) EXPECT_TRUE(samePair(b[k], ref[i][k])) << "batch " << i;
  }
  // Resume at epoch 1, batch 2 (the 7th batch).
  PairLoader resumed(ds, o, 1, 2);
  const auto b = resumed.next();
  for (int k = 0; k < 2; ++k) EXPECT_TRUE(samePair(b[k], ref[6][k]));
  // Epochs differ in order.
  std::vector<std::size_t> e0 = PairLoader::epochOrder(100, 5, 0, true), e1 = PairLoader::epochOrder(100, 5, 1, true);
  EXPECT_NE(e0, e1);
  EXPECT_EQ(std::set<std::size_t>(e0.begin(), e0.end()).size(), 100u);
}

TEST(PairLoaderTest, ShardsAreDisjoint) {
  pcl_pwclo::test_util::TempDir dir;
  writeTinyDataset(dir.path(), "00", 8);
  PairDataset ds(dir.path(), {"00"}, small());
  PairLoaderOptions o;
  o.batch_size = 2;
  o.world_size = 2;
  o.augment = false;
  std::set<std::size_t> seen;
  for (std::size_t r = 0; r < 2; ++r) {
    o.rank = r;
    PairLoader loader(ds, o);
    ASSERT_EQ(loader.batchesPerEpoch(), 2u);
    for (int i = 0; i < 2; ++i)
      for (const auto& s : loader.next())
        EXPECT_TRUE(seen.insert(s.frame).second) << "frame " << s.frame << " on two ranks";
  }
  EXPECT_EQ(seen.size(), 8u);
  o.batch_size = 8;
  EXPECT_PWCLO_ERROR(PairLoader(ds, o), "fewer than one batch");
}

// The ground removal follows the mount height written in pwclo_synth's synth.txt: the world's
// points lie at z in [-1, 4] in the scan frame, so the default cut (-1.18 m, KITTI's 1.73 m
// mount) keeps them all, and a sensor 0.6 m up (cut 0.55 - 0.6 = -0.05 m) loses those below.
TEST(PairDatasetTest, GroundCutFollowsTheSequencesMountHeight) {
  pcl_pwclo::test_util::TempDir dir;
  writeTinyDataset(dir.path(), "00", 3);
  writeTinyDataset(dir.path(), "01", 3);
  writeTinyDataset(dir.path(), "02", 3);
  const auto synthTxt = [&](const std::string& seq, const std::string& height) {
    std::ofstream(dir.path() + "/sequences/" + seq + "/synth.txt")
        << "generator = pwclo_synth 1\nsensor = vlp16\nsensor_height_m = " << height << "\nmount_pitch_deg = 0\n";
  };
  synthTxt("01", "0.6");
  synthTxt("02", "1.73");
  PairDataset ds(dir.path(), {"00", "01", "02"}, small());
  EXPECT_EQ(ds.preprocessOf(0).ground_z_m, -1.18);  // no synth.txt: as given
  EXPECT_NEAR(ds.preprocessOf(1).ground_z_m, -0.05, 1e-12);
  EXPECT_EQ(ds.preprocessOf(2).ground_z_m, -1.18);  // the KITTI mount: exactly the default
  Rng a(5), b(5);
  const PairSample low = ds.get(3 + 1, a, false);  // sequence 01, frame 1
  EXPECT_GT(low.pc1.col(2).minCoeff(), -0.05f);
  EXPECT_GT(low.pc2.col(2).minCoeff(), -0.05f);
  EXPECT_LT(ds.get(1, b, false).pc1.col(2).minCoeff(), -0.5f);  // sequence 00 keeps them
  synthTxt("01", "tall");
  EXPECT_PWCLO_ERROR(PairDataset(dir.path(), {"01"}, small()), "01/synth.txt: sensor_height_m 'tall'");
  synthTxt("01", "0");
  EXPECT_PWCLO_ERROR(PairDataset(dir.path(), {"01"}, small()), "is not a mount height");
}
