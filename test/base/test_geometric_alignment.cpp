// The geometric registration of this project (include/pcl_pwclo/geometric/): known motions
// recovered by each residual on analytic planes and on generated scans, a moving object's
// down-weighting, the weights reaching the residuals exactly as w (against a hand computation),
// the degeneracy-aware step, threads, bad options.
//
// Tolerances are the measured errors (printed as "[ measured ]") with the margin their comment gives.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <random>

#include "pcl_pwclo/dataset/preprocess.h"
#include "pcl_pwclo/geometric/covariances.h"
#include "pcl_pwclo/geometric/voxel_downsample.h"
#include "pcl_pwclo/geometric/weighted_alignment.h"
#include "pcl_pwclo/util/error.h"
#include "pcl_pwclo/util/geometry.h"
#include "pose_error.h"
#include "synth/world.h"
#include "synth_world.h"
#include "test_util.h"

namespace geo = pcl_pwclo::geometric;
using pcl_pwclo::Points;
using pcl_pwclo::SE3;

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

using pcl_pwclo::test_util::poseError;
using pcl_pwclo::test_util::PoseError;
using pcl_pwclo::test_util::report;

SE3 motion(double yaw_deg, double tx, double ty, double tz) {
  return pcl_pwclo::makeSE3(
      pcl_pwclo::quatFromAxisAngle(pcl_pwclo::Vec3(0.1, -0.2, 1.0).normalized(), yaw_deg / kRadToDeg),
      pcl_pwclo::Vec3(tx, ty, tz));
}

Points transformed(const Points& p, const SE3& T) {
  Points out = p;
  pcl_pwclo::transformPoints(out, T);
  return out;
}

/// Points on the floor z = 0 and on the walls x = 8 and y = -6 of a room, and a pillar, every 0.1 m,
/// with 5 mm of noise: every direction of motion is constrained.
Points room(std::uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, 0.005f);
  std::vector<Eigen::Vector3f> pts;
  for (float a = -6; a < 8; a += 0.1f) {
    for (float b = -6; b < 8; b += 0.1f) pts.emplace_back(a, b, noise(rng));
  }
  for (float a = -6; a < 8; a += 0.1f) {
    for (float z = 0; z < 3; z += 0.1f) {
      pts.emplace_back(8 + noise(rng), a, z);
      pts.emplace_back(a, -6 + noise(rng), z);
    }
  }
  for (float z = 0; z < 3; z += 0.05f) {
    for (float t = 0; t < 6.28f; t += 0.1f) pts.emplace_back(2 + 0.3f * std::cos(t), 1 + 0.3f * std::sin(t), z);
  }
  Points out(Eigen::Index(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) out.row(Eigen::Index(i)) = pts[i].transpose();
  return out;
}

/// A corridor along x: floor and two walls, nothing that fixes the position along x.
Points corridor() {
  std::vector<Eigen::Vector3f> pts;
  for (float x = -20; x < 20; x += 0.1f) {
    for (float y = -2; y <= 2; y += 0.1f) pts.emplace_back(x, y, 0.f);
    for (float z = 0; z < 3; z += 0.1f) {
      pts.emplace_back(x, -2.f, z);
      pts.emplace_back(x, 2.f, z);
    }
  }
  Points out(Eigen::Index(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) out.row(Eigen::Index(i)) = pts[i].transpose();
  return out;
}

const geo::GeometryOptions kGeometry{0.2, 10};

geo::AlignmentOptions optionsFor(geo::Residual r) {
  geo::AlignmentOptions o;
  o.residual = r;
  o.max_iterations = 50;
  o.max_correspondence_m = 1.0;
  return o;
}

const geo::Residual kResiduals[] = {geo::Residual::kGICP, geo::Residual::kVoxelGICP, geo::Residual::kPointToPlane};

}  // namespace

TEST(GeometricAlignment, NamesAndBadOptions) {
  for (geo::Residual r : kResiduals) EXPECT_EQ(geo::parseResidual(geo::residualName(r)), r);
  EXPECT_PWCLO_ERROR(geo::parseResidual("icp"), "unknown residual 'icp'; choose gicp, vgicp or point-to-plane");
  EXPECT_PWCLO_ERROR(geo::parseRobustKernel("huber"), "unknown robust kernel 'huber'");
  auto bad = [](auto change, const char* message) {
    geo::AlignmentOptions o;
    change(o);
    EXPECT_PWCLO_ERROR(geo::validate(o), message);
  };
  bad([](geo::AlignmentOptions& o) { o.max_iterations = 0; }, "iterations must be at least 1, got 0");
  bad([](geo::AlignmentOptions& o) { o.max_correspondence_m = 0; }, "maximum correspondence distance must be > 0 m");
  bad([](geo::AlignmentOptions& o) { o.voxel_m = NAN; }, "voxelised GICP voxel must be > 0 m");
  bad([](geo::AlignmentOptions& o) { o.kernel_scale_m = -1; }, "robust kernel's scale must be >= 0 m");
  bad([](geo::AlignmentOptions& o) { o.kernel_scale_floor_m = 0; }, "scale floor must be > 0 m");
  bad([](geo::AlignmentOptions& o) { o.degeneracy_ratio = 1; }, "degeneracy ratio must be in [0, 1)");
  bad([](geo::AlignmentOptions& o) { o.threads = 0; }, "threads must be at least 1, got 0");
  bad([](geo::AlignmentOptions& o) { o.source_stride = 0; }, "source stride must be at least 1, got 0");
  bad([](geo::AlignmentOptions& o) { o.reuse_motion_m = -0.01; }, "correspondence reuse motion must be >= 0 m");
  EXPECT_PWCLO_ERROR(geo::validate(geo::GeometryOptions{0.0, 10}), "voxel size must be > 0 m, got 0");
  EXPECT_PWCLO_ERROR(geo::validate(geo::GeometryOptions{0.2, 2}), "at least 3, got 2");
  EXPECT_PWCLO_ERROR(geo::voxelDownsample(room(), -1), "voxel size must be > 0 m");
  Points far(1, 3);
  far << 1e6f, 0.f, 0.f;
  EXPECT_PWCLO_ERROR(geo::voxelDownsample(far, 0.1), "more than 2^20 voxels of 0.1");
  const geo::ScanGeometry g(room(), kGeometry);
  EXPECT_PWCLO_ERROR(geo::alignScans(g, g, std::vector<float>(3, 1.f), SE3::Identity(), geo::AlignmentOptions{}),
                     "3 weights for " + std::to_string(g.size()) + " source points");
}

TEST(GeometricAlignment, VoxelDownsamplingTakesEachVoxelsCentroid) {
  Points p(5, 3);
  p << 0.1f, 0.1f, 0.1f, 0.3f, 0.3f, 0.3f, 1.5f, 0.f, 0.f, NAN, 0.f, 0.f, -0.2f, 0.f, 0.f;
  std::vector<std::uint32_t> voxel_of;
  const Points d = geo::voxelDownsample(p, 1.0, &voxel_of);
  ASSERT_EQ(d.rows(), 3);
  EXPECT_NEAR(d(0, 0), 0.2f, 1e-6f);  // the first two share [0, 1)^3
  EXPECT_NEAR(d(1, 0), 1.5f, 1e-6f);
  EXPECT_NEAR(d(2, 0), -0.2f, 1e-6f);  // floor(-0.2) = -1: its own voxel
  EXPECT_EQ(voxel_of, (std::vector<std::uint32_t>{0, 0, 1, geo::kNoVoxel, 2}));
}

TEST(GeometricAlignment, CovariancesArePlaneRegularised) {
  const geo::KdTree tree(room());
  geo::Covariances c;
  geo::Normals n;
  geo::estimateCovariances(tree, 10, c, n);
  ASSERT_EQ(c.size(), tree.size());
  // A floor point far from the walls: its normal is z and its covariance diag(1, 1, 1e-3) turned.
  const float q[3] = {1.f, 1.f, 0.f};
  float d2 = 0.f;
  const std::size_t i = std::size_t(tree.nearest(q, 0.1f, d2));
  EXPECT_GT(std::abs(n[i].z()), 0.99);
  EXPECT_LT(c[i](2, 2), 0.01) << "thin along the normal (measured 0.0028: the 5 mm noise tilts the patch)";
  EXPECT_NEAR(c[i].trace(), 2.0 + geo::kPlaneEpsilon, 1e-9) << "eigenvalues 1, 1, epsilon";
  EXPECT_NEAR(c[i].determinant(), geo::kPlaneEpsilon, 1e-9);
}

TEST(GeometricAlignment, SharedCovariancesAreTheNeighboursOfEachCellsCentroid) {
  const Points raw = room();
  const geo::KdTree tree(geo::voxelDownsample(raw, 0.2));
  geo::Covariances knn, shared;
  geo::Normals knn_n, shared_n;
  geo::estimateCovariances(tree, 10, knn, knn_n);
  geo::estimateSharedCovariances(tree, 0.6, 10, shared, shared_n);
  ASSERT_EQ(shared.size(), tree.size());
  // On the floor far from the walls both see the same plane: the same normal up to sign.
  const float q[3] = {1.f, 1.f, 0.f};
  float d2 = 0.f;
  const std::size_t i = std::size_t(tree.nearest(q, 0.2f, d2));
  EXPECT_GT(std::abs(shared_n[i].dot(knn_n[i])), 0.99);
  EXPECT_NEAR(shared[i].trace(), 2.0 + geo::kPlaneEpsilon, 1e-9);
  // Independently: i's cell's points by their indices, their centroid, its 10 nearest points, the
  // sample covariance of those regularised; every point of the cell has exactly that.
  const Points& pts = tree.points();
  auto cellOf = [](const Eigen::RowVector3f& p) { return (p / 0.6f).array().floor().cast<int>().eval(); };
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  std::vector<std::size_t> members;
  for (Eigen::Index j = 0; j < pts.rows(); ++j) {
    if ((cellOf(pts.row(j)) == cellOf(pts.row(Eigen::Index(i)))).all()) {
      members.push_back(std::size_t(j));
      centroid += pts.row(j).transpose().cast<double>();
    }
  }
  ASSERT_GE(members.size(), 2u) << "a 0.6 m cell of 0.2 m voxels on the floor";
  const Eigen::Vector3f c = (centroid / double(members.size())).cast<float>();
  std::vector<std::uint32_t> index;
  std::vector<float> dist;
  tree.knn(c.data(), 10, index, dist);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::uint32_t j : index) mean += pts.row(Eigen::Index(j)).transpose().cast<double>();
  mean /= double(index.size());
  Eigen::Matrix3d sample = Eigen::Matrix3d::Zero();
  for (std::uint32_t j : index) {
    const Eigen::Vector3d e = pts.row(Eigen::Index(j)).transpose().cast<double>() - mean;
    sample += e * e.transpose() / double(index.size());
  }
  const Eigen::Matrix3d expected = geo::regularisePlane(sample);
  for (std::size_t j : members) EXPECT_TRUE(shared[j].isApprox(expected, 1e-6)) << j << "\n" << shared[j];
  EXPECT_PWCLO_ERROR(geo::estimateSharedCovariances(tree, 0.0, 10, shared, shared_n), "cell must be > 0 m");
  EXPECT_PWCLO_ERROR(geo::estimateSharedCovariances(tree, 0.6, 2, shared, shared_n), "at least 3");
  EXPECT_PWCLO_ERROR(geo::validate(geo::GeometryOptions{0.2, 10, -1.0}), "covariance cell must be >= 0 m");
}

TEST(GeometricAlignment, EachResidualRecoversAKnownMotionOfARoom) {
  const Points target = room(1);
  const SE3 truth = motion(4.0, 0.4, -0.3, 0.05);  // source -> target
  const geo::ScanGeometry tgt(target, kGeometry);
  const geo::ScanGeometry src(transformed(room(2), pcl_pwclo::inverse(truth)), kGeometry);
  for (geo::Residual r : kResiduals) {
    const geo::AlignmentResult a = geo::alignScans(src, tgt, {}, SE3::Identity(), optionsFor(r));
    const PoseError e = poseError(a.transform, truth);
    report("room, " + geo::residualName(r), e);
    EXPECT_TRUE(a.valid);
    EXPECT_TRUE(a.converged) << geo::residualName(r) << " " << a.iterations;
    // measured (two independent noise draws): GICP 0.0003 m, 0.002 deg; point-to-plane 0.0001 m,
    // 0.002 deg; voxelised GICP 0.0058 m, 0.009 deg (1 m voxels: their means mix the planes at the
    // room's edges); about 2x the larger
    EXPECT_LT(e.t_m, r == geo::Residual::kVoxelGICP ? 0.012 : 0.001) << geo::residualName(r);
    EXPECT_LT(e.r_deg, r == geo::Residual::kVoxelGICP ? 0.02 : 0.005) << geo::residualName(r);
  }
}

// Reuse keeps the pairs only while the increments are small: near convergence the answer is the
// same as searching every iteration; with a bound so large that the first pairs are kept for
// good, the pairs found at a start 0.4 m off hold the estimate short of the truth.
TEST(GeometricAlignment, CorrespondenceReuseKeepsThePairsOnlyNearConvergence) {
  const SE3 truth = motion(4.0, 0.4, -0.3, 0.05);
  const geo::ScanGeometry tgt(room(1), kGeometry);
  const geo::ScanGeometry src(transformed(room(2), pcl_pwclo::inverse(truth)), kGeometry);
  for (geo::Residual r : {geo::Residual::kGICP, geo::Residual::kPointToPlane}) {
    geo::AlignmentOptions o = optionsFor(r);
    const geo::AlignmentResult search = geo::alignScans(src, tgt, {}, SE3::Identity(), o);
    o.reuse_motion_m = 0.01;
    const geo::AlignmentResult reuse = geo::alignScans(src, tgt, {}, SE3::Identity(), o);
    const PoseError same = poseError(reuse.transform, search.transform);
    // measured 0.0002 m, 0.001-0.002 deg apart: well inside the room test's precision (0.001 m, 0.005 deg)
    EXPECT_LT(same.t_m, 0.0005) << geo::residualName(r);
    EXPECT_LT(same.r_deg, 0.005) << geo::residualName(r);
    o.reuse_motion_m = 1e9;
    const PoseError kept = poseError(geo::alignScans(src, tgt, {}, SE3::Identity(), o).transform, truth);
    // measured 0.005-0.007 m off the truth, against 0.0003 m when searching
    EXPECT_GT(kept.t_m, 0.003) << geo::residualName(r) << ": the first pairs kept, the estimate stays short";
  }
}

TEST(GeometricAlignment, EachResidualRecoversConsecutiveGeneratedScans) {
  pcl_pwclo::synth::WorldOptions wo = pcl_pwclo::test_util::worldOptions("urban", 3, 41);
  wo.moving_objects = false;
  const pcl_pwclo::synth::World world(wo);
  const auto poses = world.lidarPoses();
  const geo::GeometryOptions g{0.25, 10};
  auto xyz = [](const pcl_pwclo::Scan& s) { return Points(s.leftCols<3>()); };
  const geo::ScanGeometry tgt(xyz(world.scan(0).scan), g);
  const geo::ScanGeometry src(xyz(world.scan(1).scan), g);
  const SE3 truth = pcl_pwclo::inverse(poses[0]) * poses[1];
  // From 0.15 m and 0.5 deg off (the network's error, roughly).
  const SE3 start = truth * motion(0.5, 0.12, -0.08, 0.03);
  for (geo::Residual r : kResiduals) {
    geo::AlignmentOptions o = optionsFor(r);
    o.max_correspondence_m = 0.5;
    const geo::AlignmentResult a = geo::alignScans(src, tgt, {}, start, o);
    const PoseError e = poseError(a.transform, truth);
    report("generated urban pair, " + geo::residualName(r), e);
    EXPECT_TRUE(a.valid);
    // measured (seed 41): GICP 0.0014 m, 0.012 deg; voxelised GICP 0.0029 m, 0.006 deg;
    // point-to-plane 0.0020 m, 0.013 deg (from 0.16 m, 0.5 deg off): 2x the largest
    EXPECT_LT(e.t_m, 0.006) << geo::residualName(r);
    EXPECT_LT(e.r_deg, 0.026) << geo::residualName(r);
  }
}

TEST(GeometricAlignment, ZeroWeightsOnAMovingObjectRemoveItsPull) {
  // The room stands still; a large box (a lorry) in the source has moved 0.8 m along y.
  const Points target_room = room(1);
  auto box = [](float dy) {
    std::vector<Eigen::Vector3f> pts;
    for (float a = 0; a < 4; a += 0.05f) {
      for (float z = 0; z < 2.5f; z += 0.05f) {
        pts.emplace_back(-2 + a, -1 + dy, z);
        pts.emplace_back(-2.f, -1 + dy + a * 0.5f, z);
      }
    }
    Points out(Eigen::Index(pts.size()), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) out.row(Eigen::Index(i)) = pts[i].transpose();
    return out;
  };
  const Points tb = box(0.f), sb = box(0.8f);
  Points target(target_room.rows() + tb.rows(), 3), source(target_room.rows() + sb.rows(), 3);
  target << target_room, tb;
  source << room(2), sb;
  const SE3 truth = SE3::Identity();
  const geo::ScanGeometry tgt(target, kGeometry);
  std::vector<std::uint32_t> voxel_of;
  const geo::ScanGeometry src(source, kGeometry, &voxel_of);
  std::vector<float> w(src.size(), 1.f);
  for (Eigen::Index i = target_room.rows(); i < source.rows(); ++i) w[voxel_of[std::size_t(i)]] = 0.f;
  for (geo::Residual r : kResiduals) {
    geo::AlignmentOptions o = optionsFor(r);
    o.kernel = geo::RobustKernel::kNone;  // the weights alone
    const PoseError equal = poseError(geo::alignScans(src, tgt, {}, truth, o).transform, truth);
    const PoseError masked = poseError(geo::alignScans(src, tgt, w, truth, o).transform, truth);
    report("moving box, weight 1, " + geo::residualName(r), equal);
    report("moving box, weight 0, " + geo::residualName(r), masked);
    // measured: weight 1 0.054-0.079 m, weight 0 0.0002-0.0011 m
    EXPECT_LT(masked.t_m, 0.003) << geo::residualName(r);
    EXPECT_GT(equal.t_m, 10 * masked.t_m) << geo::residualName(r) << ": the box pulls at weight 1";
  }
}

TEST(GeometricAlignment, FractionalWeightsMultiplyEachSquaredResidual) {
  // One iteration's cost against a hand computation of sum_i w_i e_i^T (C_q + R C_p R^T)^-1 e_i
  // over the nearest target points (GICP), and sum_i w_i (n_q . e_i)^2 (point-to-plane): w, not
  // sqrt(w) or w^2.
  const geo::ScanGeometry tgt(room(1), kGeometry);
  const geo::ScanGeometry src(room(2), kGeometry);
  std::vector<float> w(src.size());
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = 0.1f + 0.8f * float(i % 7) / 6.f;
  const SE3 T = motion(1.0, 0.1, 0.05, 0.0);
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  for (geo::Residual r : {geo::Residual::kGICP, geo::Residual::kPointToPlane}) {
    geo::AlignmentOptions o = optionsFor(r);
    o.max_iterations = 1;
    o.kernel = geo::RobustKernel::kNone;
    o.max_correspondence_m = 0.5;
    const geo::AlignmentResult a = geo::alignScans(src, tgt, w, T, o);
    double by_hand = 0.0;
    std::size_t pairs = 0;
    for (std::size_t i = 0; i < src.size(); ++i) {
      const Eigen::Vector3d q =
          R * src.points().row(Eigen::Index(i)).transpose().cast<double>() + T.topRightCorner<3, 1>();
      // The nearest target point by brute force (an independent search).
      double best = INFINITY;
      std::size_t j = 0;
      for (std::size_t k = 0; k < tgt.size(); ++k) {
        const double d = (tgt.points().row(Eigen::Index(k)).transpose().cast<double>() - q).squaredNorm();
        if (d < best) best = d, j = k;
      }
      if (best > 0.25) continue;
      const Eigen::Vector3d e = q - tgt.points().row(Eigen::Index(j)).transpose().cast<double>();
      ++pairs;
      if (r == geo::Residual::kGICP) {
        const Eigen::Matrix3d C = tgt.covariances()[j] + R * src.covariances()[i] * R.transpose();
        by_hand += w[i] * e.dot(C.inverse() * e);
      } else {
        const double d = tgt.normals()[j].dot(e);
        by_hand += w[i] * d * d;
      }
    }
    EXPECT_EQ(a.correspondences, pairs) << geo::residualName(r);
    EXPECT_NEAR(a.cost, by_hand, 1e-6 * by_hand) << geo::residualName(r);
  }
}

TEST(GeometricAlignment, FractionalWeightsGiveTheWeightedMeanOffset) {
  // The solved motion, not only the cost: a floor z = 0 in the target; in the source every floor
  // point twice, at z = +5 cm with weight 0.2 and at z = -3 cm with weight 0.8; two walls (x = 8,
  // y = -6, clear of the floor so that every normal is exact) equal in both, fixing x, y and yaw.
  // With point-to-plane and no robust kernel the cost is sum_i w_i (z_i + t_z)^2 (+ 0 on the
  // walls), least at t_z = -sum(w_i z_i) / sum(w_i) = +14 mm; sqrt(w) would give +3.3 mm and w^2
  // +25.3 mm (each measured with the defect put in). The exact planes leave only the solver's
  // convergence and float points: measured error below 1e-9 m, tolerance 1e-6 m.
  const float z_a = 0.05f, z_b = -0.03f, w_a = 0.2f, w_b = 0.8f;
  std::vector<Eigen::Vector3f> walls;
  for (int i = -30; i <= 30; ++i) {
    for (int k = 10; k <= 30; ++k) {
      walls.emplace_back(8.f, 0.1f * float(i), 0.1f * float(k));
      walls.emplace_back(0.1f * float(i), -6.f, 0.1f * float(k));
    }
  }
  std::vector<Eigen::Vector3f> tgt_pts = walls, src_pts = walls;
  std::vector<float> raw_w(walls.size(), 1.f);
  for (int i = -40; i <= 40; ++i) {
    for (int j = -40; j <= 40; ++j) {
      const float x = 0.1f * float(i), y = 0.1f * float(j);
      tgt_pts.emplace_back(x, y, 0.f);
      src_pts.emplace_back(x, y, z_a);
      raw_w.push_back(w_a);
      src_pts.emplace_back(x, y, z_b);
      raw_w.push_back(w_b);
    }
  }
  auto rows = [](const std::vector<Eigen::Vector3f>& pts) {
    Points out(Eigen::Index(pts.size()), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) out.row(Eigen::Index(i)) = pts[i].transpose();
    return out;
  };
  const geo::GeometryOptions fine{0.01, 10};  // every point its own voxel
  const geo::ScanGeometry tgt(rows(tgt_pts), fine);
  std::vector<std::uint32_t> voxel_of;
  const geo::ScanGeometry src(rows(src_pts), fine, &voxel_of);
  ASSERT_EQ(src.size(), src_pts.size());
  std::vector<float> w(src.size());
  for (std::size_t i = 0; i < raw_w.size(); ++i) w[voxel_of[i]] = raw_w[i];
  geo::AlignmentOptions o = optionsFor(geo::Residual::kPointToPlane);
  o.kernel = geo::RobustKernel::kNone;
  o.max_correspondence_m = 0.5;
  const geo::AlignmentResult a = geo::alignScans(src, tgt, w, SE3::Identity(), o);
  ASSERT_TRUE(a.valid);
  const double expected = -(double(w_a) * z_a + double(w_b) * z_b) / (double(w_a) + double(w_b));
  std::printf("[ measured ] t_z %.9f m, expected %.9f m, off by %.1e m\n", a.transform(2, 3), expected,
              a.transform(2, 3) - expected);
  EXPECT_NEAR(a.transform(2, 3), expected, 1e-6);
  EXPECT_LT((a.transform.topRightCorner<2, 1>().norm()), 1e-6);
  EXPECT_LT(pcl_pwclo::rotationAngle(a.transform), 1e-6);
}

TEST(GeometricAlignment, TheDegeneracyAwareStepKeepsTheStartAlongACorridor) {
  const geo::ScanGeometry tgt(corridor(), kGeometry);
  const SE3 truth = motion(0.0, 0.0, 0.15, 0.05);
  const geo::ScanGeometry src(transformed(corridor(), pcl_pwclo::inverse(truth)), kGeometry);
  const SE3 start = pcl_pwclo::makeSE3(pcl_pwclo::Mat3(pcl_pwclo::Mat3::Identity()),
                                       pcl_pwclo::Vec3(0.3, 0.0, 0.0));  // 0.3 m off along x
  for (geo::Residual r : {geo::Residual::kGICP, geo::Residual::kPointToPlane}) {
    geo::AlignmentOptions o = optionsFor(r);
    o.degeneracy_ratio = 0.01;
    const geo::AlignmentResult a = geo::alignScans(src, tgt, {}, start, o);
    EXPECT_GE(a.degenerate_directions, 1) << geo::residualName(r);
    EXPECT_NEAR(a.transform(0, 3), 0.3, 1e-3) << geo::residualName(r) << ": x is not observable, the start stands";
    // measured 2.7-3.5 mm off in y (the grid's pairs), 0.1 mm in z
    EXPECT_NEAR(a.transform(1, 3), 0.15, 7e-3) << geo::residualName(r);
    EXPECT_NEAR(a.transform(2, 3), 0.05, 2e-3) << geo::residualName(r);
  }
}

TEST(GeometricAlignment, ThreadsGiveTheSameResultAndOneThreadRepeatsToTheBit) {
  const geo::ScanGeometry tgt(room(1), kGeometry);
  const geo::ScanGeometry src(transformed(room(2), pcl_pwclo::inverse(motion(3.0, 0.3, 0.2, 0.0))), kGeometry);
  for (geo::Residual r : kResiduals) {
    geo::AlignmentOptions o = optionsFor(r);
    const SE3 a = geo::alignScans(src, tgt, {}, SE3::Identity(), o).transform;
    const SE3 b = geo::alignScans(src, tgt, {}, SE3::Identity(), o).transform;
    EXPECT_EQ(a, b) << geo::residualName(r);
    o.threads = 3;
    const SE3 c = geo::alignScans(src, tgt, {}, SE3::Identity(), o).transform;
    EXPECT_LT((a - c).cwiseAbs().maxCoeff(), 1e-6) << geo::residualName(r);
  }
}

TEST(GeometricAlignment, TruncatedFitnessCountsUnpairedPointsAtTheCap) {
  Points t(1, 3), s(2, 3);
  t << 0.f, 0.f, 0.f;
  s << 0.1f, 0.f, 0.f, 5.f, 0.f, 0.f;
  const geo::ScanGeometry tgt(t, geo::GeometryOptions{0.01, 3}), src(s, geo::GeometryOptions{0.01, 3});
  // (0.1^2 + 0.5^2) / 2 with equal weights; (3 * 0.01 + 1 * 0.25) / 4 with weights 3 and 1.
  EXPECT_NEAR(geo::truncatedFitness(src, tgt, {}, SE3::Identity(), 0.5), (0.01 + 0.25) / 2, 1e-7);
  EXPECT_NEAR(geo::truncatedFitness(src, tgt, {0.75f, 0.25f}, SE3::Identity(), 0.5), 0.75 * 0.01 + 0.25 * 0.25, 1e-7);
}
