// ATE after a rigid Umeyama alignment and per-frame relative errors (as KISS-ICP's Metrics.cpp and
// evo's APE/RPE with delta 1 frame report them).
#include "pcl_pwclo/metrics/trajectory.h"

#include <cmath>

#include <Eigen/Geometry>

#include "pcl_pwclo/metrics/kitti_metric.h"
#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo {

namespace {

void requireSameSize(const std::vector<SE3>& gt, const std::vector<SE3>& result) {
  if (gt.size() != result.size()) {
    throw Error("the result has " + std::to_string(result.size()) + " poses but the ground truth " +
                std::to_string(gt.size()) + "; trajectory errors need one result pose per frame");
  }
}

Eigen::Matrix3Xd positions(const std::vector<SE3>& poses) {
  Eigen::Matrix3Xd p(3, static_cast<Eigen::Index>(poses.size()));
  for (std::size_t i = 0; i < poses.size(); ++i) {
    p.col(static_cast<Eigen::Index>(i)) = poses[i].topRightCorner<3, 1>();
  }
  return p;
}

}  // namespace

SE3 alignRigid(const std::vector<SE3>& gt, const std::vector<SE3>& result) {
  requireSameSize(gt, result);
  const Eigen::Matrix3Xd src = positions(result), dst = positions(gt);
  if (src.cols() == 0) return SE3::Identity();
  if (src.cols() < 3) {  // no rotation is determined: align the centroids only
    SE3 T = SE3::Identity();
    T.topRightCorner<3, 1>() = dst.rowwise().mean() - src.rowwise().mean();
    return T;
  }
  return Eigen::umeyama(src, dst, /*with_scaling=*/false);
}

double absoluteTrajectoryError(const std::vector<SE3>& gt, const std::vector<SE3>& result) {
  const std::vector<FrameError> frames = frameErrors(gt, result);
  if (frames.empty()) return 0.0;
  double sum = 0.0;
  for (const FrameError& f : frames) sum += f.position_error_m * f.position_error_m;
  return std::sqrt(sum / static_cast<double>(frames.size()));
}

std::vector<FrameError> frameErrors(const std::vector<SE3>& gt, const std::vector<SE3>& result) {
  requireSameSize(gt, result);
  const std::vector<double> dist = trajectoryDistances(gt);
  // An identical trajectory needs no alignment: skip it so the error is exactly 0, not ~1e-13.
  const bool identical = gt == result;
  const SE3 align = identical ? SE3::Identity() : alignRigid(gt, result);
  std::vector<FrameError> out(gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i) {
    FrameError& e = out[i];
    e.frame = i;
    e.distance_m = dist[i];
    const Vec3 p = align.topLeftCorner<3, 3>() * result[i].topRightCorner<3, 1>() + align.topRightCorner<3, 1>();
    e.position_error_m = identical ? 0.0 : (p - gt[i].topRightCorner<3, 1>()).norm();
    if (i > 0) {
      const SegmentError s = segmentError(gt[i - 1], gt[i], result[i - 1], result[i]);
      e.relative_t_m = s.t_m;
      e.relative_r_deg = s.r_rad * 180.0 / M_PI;
      const Mat3 R_gt = relative(gt[i - 1], gt[i]).topLeftCorner<3, 3>();
      const Mat3 R_est = relative(result[i - 1], result[i]).topLeftCorner<3, 3>();
      constexpr double kDeg = 180.0 / M_PI;
      e.relative_r_axis_deg = rotationVector(R_gt.transpose() * R_est) * kDeg;
      e.true_r_axis_deg = rotationVector(R_gt) * kDeg;
      e.estimated_r_axis_deg = rotationVector(R_est) * kDeg;
    }
  }
  return out;
}

Vec3 rotationTrackingSlope(const std::vector<FrameError>& frames) {
  Vec3 slope = Vec3::Constant(std::nan(""));
  std::vector<const FrameError*> pairs;
  for (const FrameError& f : frames)
    if (f.frame > 0) pairs.push_back(&f);
  if (pairs.size() < 3) return slope;
  const double n = double(pairs.size());
  for (int a = 0; a < 3; ++a) {
    double mt = 0.0, me = 0.0;
    for (const FrameError* f : pairs) {
      mt += f->true_r_axis_deg[a] / n;
      me += f->estimated_r_axis_deg[a] / n;
    }
    double stt = 0.0, ste = 0.0;
    for (const FrameError* f : pairs) {
      const double dt = f->true_r_axis_deg[a] - mt;
      stt += dt * dt;
      ste += dt * (f->estimated_r_axis_deg[a] - me);
    }
    if (stt > 1e-18) slope[a] = ste / stt;
  }
  return slope;
}

}  // namespace pcl_pwclo
