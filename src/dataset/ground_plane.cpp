#include "pcl_pwclo/dataset/ground_plane.h"

#include <cmath>

#include "pcl_pwclo/dataset/preprocess.h"
#include "pcl_pwclo/util/geometry.h"

namespace pcl_pwclo {

namespace {
/// One least-squares plane z = a x + b y + c over the candidates (those within kGroundInlierM of
/// `previous` when given).
GroundPlane fitOnce(const Scan& scan, const std::vector<Eigen::Index>& candidates, const GroundPlane* previous) {
  Mat3 A = Mat3::Zero();
  Vec3 rhs = Vec3::Zero();
  std::size_t n = 0;
  for (const Eigen::Index i : candidates) {
    const double x = scan(i, 0), y = scan(i, 1), z = scan(i, 2);
    if (previous && std::abs(z - (previous->slope_x * x + previous->slope_y * y + previous->height)) >= kGroundInlierM)
      continue;
    const Vec3 u(x, y, 1.0);
    A += u * u.transpose();
    rhs += u * z;
    ++n;
  }
  GroundPlane p;
  p.inliers = n;
  if (n < kGroundMinInliers) return p;
  const Vec3 s = A.ldlt().solve(rhs);
  if (!s.allFinite()) return p;
  p.slope_x = s.x();
  p.slope_y = s.y();
  p.height = s.z();
  p.fitted = true;
  return p;
}
}  // namespace

SE3 alignToGround(const SE3& T, const GroundPlane& source, const GroundPlane& target) {
  if (!source.fitted || !target.fitted) return T;
  const Vec3 n = target.normal();
  // Pitch and roll: the smallest rotation taking T's image of the source normal onto the target's.
  const Vec3 moved = T.topLeftCorner<3, 3>() * source.normal();
  SE3 out = T;
  out.topLeftCorner<3, 3>() = Eigen::Quaterniond::FromTwoVectors(moved, n).toRotationMatrix() * T.topLeftCorner<3, 3>();
  // Height: with R n_s = n_t, a source road point p (n_s . p = d_s) lands on the target road
  // (n_t . (R p + t) = d_t) exactly when n_t . t = d_t - d_s, where d = height x n_z.
  const Vec3 t = T.topRightCorner<3, 1>();
  const double d_source = source.height * source.normal().z(), d_target = target.height * n.z();
  out.topRightCorner<3, 1>() = t + (d_target - d_source - n.dot(t)) * n;
  return out;
}

GroundPlane fitGroundPlane(const Scan& scan, const PreprocessOptions& o) {
  constexpr double kBelowCutM = 1.5;
  std::vector<Eigen::Index> candidates;
  for (Eigen::Index i = 0; i < scan.rows(); ++i) {
    const float x = scan(i, 0), y = scan(i, 1), z = scan(i, 2);
    if (finiteInsideCrop(x, y, z, o) && z < o.ground_z_m && z > o.ground_z_m - kBelowCutM) candidates.push_back(i);
  }
  GroundPlane p = fitOnce(scan, candidates, nullptr);
  for (int it = 0; it < 3 && p.fitted; ++it) p = fitOnce(scan, candidates, &p);
  const double tilt_deg = std::atan(std::hypot(p.slope_x, p.slope_y)) * 180.0 / M_PI;
  if (p.fitted && tilt_deg > kGroundMaxTiltDeg) {  // refused: slopes 0 (an unfitted fit has them 0)
    p.slope_x = p.slope_y = p.height = 0.0;
    p.fitted = false;
  }
  return p;
}

}  // namespace pcl_pwclo
